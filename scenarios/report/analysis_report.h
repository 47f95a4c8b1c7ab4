// Turns dsp analysis results into a results folder: summary.json, spectrum.csv, filtered.csv and
// the PNG plots (power spectrum with the band shaded and peaks labelled, raw vs filtered signal,
// SD vs rpm for a flow index).
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dsp/analysis.h"
#include "dsp/recording.h"
#include "dsp/spectrum.h"
#include "dsp/statistics.h"

namespace vgdr::scenarios {

// A measured value or JSON null when it was not measured (an SD over one seed, a record too short for
// its standard error).
nlohmann::json json_or_null(const std::optional<double>& value);
// " +- se" (2 significant digits) for a printed result, or "" without a standard error.
std::string plus_minus_text(const std::optional<double>& se);

// The summary of one analysed record as JSON (every number in SI or the stated unit).
nlohmann::json analysis_summary_json(const dsp::AnalysisResult& result, const dsp::AnalysisOptions& options);

// Writes <prefix>summary.json, <prefix>spectrum.csv, <prefix>filtered.csv and the plots
// <prefix>spectrum.png and <prefix>signal.png into `folder`. `raw_signal` is the analysed signal
// before filtering (same unit as result.signal_unit). Plot warnings are appended to `warnings`.
// `expected_lines` (a simulated rig's frame mode, vibration and wobble) are searched for and labelled
// by name, and reported as summary "expected_lines"; without them the strongest peaks are labelled.
void write_analysis_outputs(const std::filesystem::path& folder, const std::string& prefix,
                            const dsp::AnalysisResult& result, const std::vector<double>& raw_signal, nlohmann::json summary,
                            std::vector<std::string>& warnings, std::span<const dsp::ExpectedLine> expected_lines = {});

// The analysed signal before filtering: the load in N (or the density-normalised "volume" in m^3).
std::vector<double> analysed_raw_signal(const dsp::Recording& recording, const dsp::AnalysisOptions& options);

// One point of an SD-vs-rpm curve: the RSD and filtered-signal SD at one speed, mean over seeds.
struct SpeedResult {
  double speed_rpm = 0.0;
  double rsd_percent = 0.0;                        // mean over seeds
  std::optional<double> rsd_spread_percent;        // SD over seeds; empty for one seed (not measured)
  double sd = 0.0;                                 // mean SD of the filtered signal, signal unit
  std::optional<double> sd_spread;                 // SD over seeds, signal unit; empty for one seed
  std::string signal_unit;
};

// SD-vs-rpm plot (paper Fig. 8 style), one curve per material/label; error bars where a spread is
// measured.
std::string write_sd_vs_rpm_plot(const std::filesystem::path& folder, const std::string& stem,
                                 const std::vector<std::pair<std::string, std::vector<SpeedResult>>>& curves,
                                 bool plot_rsd);

// Writes a CSV atomically-enough for inside a staging folder: header line + rows. A NaN is written as an
// empty field (a value not measured).
void write_csv(const std::filesystem::path& file, const std::vector<std::string>& header,
               const std::vector<std::vector<double>>& columns);

// Min/max envelope decimation of a uniformly sampled signal to about `max_points` points
// (keeps the extremes of each bucket so spikes stay visible in plots).
void decimate_envelope(const std::vector<double>& t, const std::vector<double>& y, std::size_t max_points,
                       std::vector<double>& t_out, std::vector<double>& y_out);

}  // namespace vgdr::scenarios
