// filter_evaluation.json: what `vgdr filter-study` keeps of a finished run in place of its record. The
// study's analysis of a run (dsp::evaluate_study_run: its description and every band's metrics;
// dsp::run_signal_extras: the drum-locked lines, the block RSDs and the RSD profile the speed rules are
// read from) is a pure function of the run's record and the study's options, a few hundred kB where the
// record is ~70 MB; written into the run's folder once, it lets the study (and --report-finished) report
// a run whose record is gone, e.g. restored from docs/study-state on a new machine.
//
// The file holds a key (the format, the analysis options, the run's spec: material, seed, control,
// truth channel and factor, structural lines) and the values, every double exact (JSON numbers round
// trip; NaN and +-infinity, which JSON lacks, as the strings "nan", "inf", "-inf"). A file whose key
// differs from the one asked for is stale. The RSD reference (bed weight) is not in the key: it is
// applied on reading (dsp::set_bed_weight), exactly as evaluating with it would give, for a run whose
// signal extras do not depend on it (a control); for another it must match.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "dsp/filter_study.h"
#include "dsp/filter_study_seeds.h"

namespace vgdr::scenarios {

inline constexpr const char* kFilterEvaluationFile = "filter_evaluation.json";
inline constexpr int kFilterEvaluationFormat = 1;  // raised when the file's layout or the analysis changes

struct StoredRunEvaluation {
  dsp::RunEvaluation evaluation;
  dsp::RunSignalExtras signals;
};

// The key of a run's evaluation: kFilterEvaluationFormat, the options and the run's spec (without its
// bed weight).
nlohmann::json filter_evaluation_key(const dsp::FilterStudyOptions& options, const dsp::SeedSummaryOptions& seeds,
                                     const dsp::StudyRunSpec& spec);

// The file's contents: {"key": key, "bed_weight_N", "info", "metrics", "signals"}.
nlohmann::json filter_evaluation_json(const nlohmann::json& key, const StoredRunEvaluation& stored);
// The inverse of filter_evaluation_json; throws std::invalid_argument naming the field that is missing
// or of the wrong kind.
StoredRunEvaluation stored_evaluation_from_json(const nlohmann::json& j);

// The evaluation kept in `run_dir`'s filter_evaluation.json when its key is `key`, with bed_weight_N
// applied (see above); nullopt when there is no file, its key differs, or the bed weight differs for a
// run with signal extras. Throws std::runtime_error naming the file when it is not readable JSON of this
// layout.
std::optional<StoredRunEvaluation> read_filter_evaluation(const std::filesystem::path& run_dir,
                                                          const nlohmann::json& key, double bed_weight_N);
// Writes it (atomically: write_file_atomically).
void write_filter_evaluation(const std::filesystem::path& run_dir, const nlohmann::json& key,
                             const StoredRunEvaluation& stored);

}  // namespace vgdr::scenarios
