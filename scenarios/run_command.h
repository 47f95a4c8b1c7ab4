// `vgdr run`: executes a scenario and writes its results folder (records, summary, plots).
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "dsp/recording.h"
#include "rig/types.h"
#include "scenarios/scenario.h"

namespace vgdr::scenarios {

struct RunOptions {
  bool quiet = false;  // no progress line on stderr
  // Checkpoint/restart (kind gdr): `resume` continues from <out>.checkpoint/ bit-identically;
  // `stop_at_s` writes a checkpoint at that simulated time and returns exit code 3 (for tests and
  // for splitting long runs). Checkpoints are also written every output.checkpoint_interval_s.
  bool resume = false;
  std::optional<double> stop_at_s;
  nlohmann::json checkpoint_identity;  // scenario path and overrides, stored with the checkpoint
};

// The checkpoint folder of a run: <out_dir>.checkpoint beside the results folder.
std::filesystem::path checkpoint_folder(const std::filesystem::path& out_dir);

// Whether the run whose results folder is `out_dir` has a checkpoint to resume from. A kill while a
// checkpoint was being replaced can leave the previous one only as "<checkpoint folder>.old": it is
// moved back into place first.
bool recover_checkpoint(const std::filesystem::path& out_dir);

// Runs `scenario` and writes the results into `out_dir` atomically. Returns the exit code.
int run_scenario(const Scenario& scenario, const std::filesystem::path& out_dir, const RunOptions& options);

// The recording a real DAQ would give (the ADC reading in N) plus the channels only a simulation
// knows, from rig samples. `first` skips the conditioning samples.
dsp::Recording recording_from_rig_samples(const std::vector<rig::RigSample>& samples, std::size_t first,
                                          double sample_rate_hz, double speed_rpm, const std::string& source);

}  // namespace vgdr::scenarios
