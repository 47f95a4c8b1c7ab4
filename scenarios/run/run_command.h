// `vgdr run`: executes a scenario and writes its results folder (records, summary, plots).
#pragma once
#include <atomic>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "dsp/recording.h"
#include "particles/particle_state.h"
#include "rig/types.h"
#include "scenarios/run/run_failure.h"
#include "scenarios/schema/scenario.h"
#include "scenarios/schema/scenario_overrides.h"

namespace vgdr::scenarios {

struct RunOptions {
  bool quiet = false;  // no progress line on stderr
  // Checkpoint/restart (kind gdr): `resume` continues from <out>.checkpoint/ bit-identically;
  // `stop_at_s` writes a checkpoint at that simulated time and returns exit code 3 (for tests and
  // for splitting long runs). Checkpoints are also written every output.checkpoint_interval_s.
  bool resume = false;
  std::optional<double> stop_at_s;
  nlohmann::json checkpoint_identity;  // scenario path, overrides and values, stored with the checkpoint
  // For a caller in the same process (the Python module), kind gdr. `stop_requested`: read where the
  // time loop can stop at `stop_at_s`; when true the run stops there, writes a checkpoint if it
  // checkpoints (output.checkpoint_interval_s > 0, stop_at_s or resume) and returns
  // kRunInterruptedExitCode (no results folder). `progress`: called after every pass of the time loop
  // (at most 0.05 s of simulated time) with the simulated time and the run's end [s], from the
  // thread running it. `final_particles`: receives a copy of the bed's particles at the end of a
  // completed run. `final_record` (also kind empty_cylinder): receives the record written as
  // record.csv.
  const std::atomic<bool>* stop_requested = nullptr;
  std::function<void(double time_s, double end_s)> progress;
  particles::ParticleState* final_particles = nullptr;
  dsp::Recording* final_record = nullptr;
};

// run_scenario's exit code when a run stopped at RunOptions::stop_at_s with a checkpoint.
inline constexpr int kRunStoppedExitCode = 3;
// run_scenario's exit code when a run stopped at RunOptions::stop_requested (128 + SIGINT, as a shell
// reports a command stopped by Ctrl-C).
inline constexpr int kRunInterruptedExitCode = 130;

// What a run's checkpoint stores to resume it with the same scenario (RunOptions::checkpoint_identity):
// the scenario file (absolute), the overrides `o` and `scenario_values` (scenario_values_text of the
// scenario as read with them).
nlohmann::json run_checkpoint_identity(const std::string& scenario_file, const ScenarioOverrides& o,
                                       const std::string& scenario_values);

// The checkpoint folder of a run: <out_dir>.checkpoint beside the results folder.
std::filesystem::path checkpoint_folder(const std::filesystem::path& out_dir);

// The name of the rig a run simulates, as its record.csv gives it ("# rig = ..."): "fnv1a-" and the
// 16 hex digits of the FNV-1a hash of the scenario's rig.* settings (scenario_values_text) without the
// drive speed, so records of one rig at different speeds share it and `vgdr calibrate` can refuse
// records of different rigs.
std::string rig_fingerprint(const Scenario& s);

// The "# key = value" lines of a run's record.csv (dsp::Recording::metadata): rig (rig_fingerprint),
// bed_mass_kg (the RSD's reference mass: the full-drum equivalent, kg), material, grain_diameter_m
// (nominal_diameter_m), drum_diameter_m, drum_length_m.
std::vector<std::pair<std::string, std::string>> record_metadata(const Scenario& s, double bed_mass_kg);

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

// Runs `scenario` and writes the results into `out_dir` atomically. Returns the exit code; throws
// RunFailure when the run fails, ScenarioError or std::invalid_argument for bad input.
int run_scenario(const Scenario& scenario, const std::filesystem::path& out_dir, const RunOptions& options);

// The recording a real DAQ would give (the ADC reading in N) plus the channels only a simulation
// knows, from rig samples. `first` skips the conditioning samples.
dsp::Recording recording_from_rig_samples(const std::vector<rig::RigSample>& samples, std::size_t first,
                                          double sample_rate_hz, double speed_rpm, const std::string& source);

}  // namespace vgdr::scenarios
