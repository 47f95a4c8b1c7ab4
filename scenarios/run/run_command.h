// `vgdr run`: executes a scenario and writes its results folder (records, summary, plots).
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "dsp/recording.h"
#include "rig/types.h"
#include "scenarios/schema/scenario.h"

namespace vgdr::scenarios {

struct RunOptions {
  bool quiet = false;  // no progress line on stderr
  // Checkpoint/restart (kind gdr): `resume` continues from <out>.checkpoint/ bit-identically;
  // `stop_at_s` writes a checkpoint at that simulated time and returns exit code 3 (for tests and
  // for splitting long runs). Checkpoints are also written every output.checkpoint_interval_s.
  bool resume = false;
  std::optional<double> stop_at_s;
  nlohmann::json checkpoint_identity;  // scenario path, overrides and values, stored with the checkpoint
};

// The checkpoint folder of a run: <out_dir>.checkpoint beside the results folder.
std::filesystem::path checkpoint_folder(const std::filesystem::path& out_dir);

// Whether the run whose results folder is `out_dir` has a checkpoint to resume from. A kill while a
// checkpoint was being replaced can leave the previous one only as "<checkpoint folder>.old": it is
// moved back into place first.
bool recover_checkpoint(const std::filesystem::path& out_dir);

// Refuses (std::runtime_error naming the scenario file, the first changed key, its value at the start
// and now) to resume the run of `out_dir` when `values_now` (scenario_values_text of the scenario as
// it reads now, with the run's overrides) differs from the values stored in its checkpoint. A
// checkpoint of a vgdr older than this check stores none: a warning on stderr, no check.
void check_resumed_scenario(const std::filesystem::path& out_dir, const std::string& scenario_file,
                            const std::string& values_now);

// Runs `scenario` and writes the results into `out_dir` atomically. Returns the exit code.
int run_scenario(const Scenario& scenario, const std::filesystem::path& out_dir, const RunOptions& options);

// The recording a real DAQ would give (the ADC reading in N) plus the channels only a simulation
// knows, from rig samples. `first` skips the conditioning samples.
dsp::Recording recording_from_rig_samples(const std::vector<rig::RigSample>& samples, std::size_t first,
                                          double sample_rate_hz, double speed_rpm, const std::string& source);

}  // namespace vgdr::scenarios
