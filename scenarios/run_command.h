// `vgdr run`: executes a scenario and writes its results folder (records, summary, plots).
#pragma once
#include <filesystem>

#include "dsp/recording.h"
#include "rig/types.h"
#include "scenarios/scenario.h"

namespace vgdr::scenarios {

struct RunOptions {
  bool quiet = false;  // no progress line on stderr
};

// Runs `scenario` and writes the results into `out_dir` atomically. Returns the exit code.
int run_scenario(const Scenario& scenario, const std::filesystem::path& out_dir, const RunOptions& options);

// The recording a real DAQ would give (the ADC reading in N) plus the channels only a simulation
// knows, from rig samples. `first` skips the conditioning samples.
dsp::Recording recording_from_rig_samples(const std::vector<rig::RigSample>& samples, std::size_t first,
                                          double sample_rate_hz, double speed_rpm, const std::string& source);

}  // namespace vgdr::scenarios
