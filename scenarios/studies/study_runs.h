// The seam between a study (sweep, bond-sweep, filter-study) and the run farm: each study run is a
// child `vgdr run SCENARIO --out DIR --quiet [overrides]`, estimated, handed to the RunFarm, and a
// failed run becomes one error naming it.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/schema/scenario.h"
#include "scenarios/schema/scenario_overrides.h"
#include "scenarios/studies/farm/run_farm.h"

namespace vgdr::scenarios {

// How a study command was asked to use the farm (its --jobs, --threads-per-run, --quiet).
struct StudyFarmFlags {
  int jobs = 0;             // runs at once per machine or rank; 0: cores / threads per run
  int threads_per_run = 0;  // DEM threads of each run; 0: the scenario's dem.threads (see threads_per_run)
  bool quiet = false;
};

// Refuses negative --jobs and --threads-per-run (std::invalid_argument naming the flag).
void check_study_farm_flags(const StudyFarmFlags& f);

// The --set item a study adds to every run for an explicit --threads-per-run ("dem.threads=N"), so the
// runs' records (which depend on their thread count) are the same on any farm; nothing when 0.
std::vector<std::string> threads_set_items(const StudyFarmFlags& f);

// The farm settings of a study whose runs read `base` (the scenario with the study's --set items).
FarmSettings study_farm_settings(const StudyFarmFlags& f, const Scenario& base, const std::filesystem::path& scenario_file,
                                 const std::filesystem::path& staging_dir);

// A run's estimated cost: its particles (drum volume x fill fraction / grain volume) x simulated
// seconds (conditioning revolutions at its speed + the record); rig-only kinds count the simulated
// seconds alone. Only ratios matter: the farm starts the costliest runs first.
double run_cost_estimate(const Scenario& s);

// The argument list (without the executable) of one child `vgdr run SCENARIO --out DIR [--quiet]` with
// the flags of `o` (override_args). Without --quiet the child writes a progress line a minute to its log.
std::vector<std::string> child_run_args(const std::filesystem::path& scenario_file, const std::filesystem::path& out_dir,
                                        const ScenarioOverrides& o, bool quiet = true);

// The farm run of a study run in folder `dir` (its log: "<dir>.log"), costed from `resolved` (the
// scenario as that run reads it).
FarmRun study_run(std::string name, std::vector<std::string> args, const std::filesystem::path& dir,
                  const Scenario& resolved);

// Runs `runs` on `farm`; throws RunFailure (scenarios/run/run_failure.h: the command exits with 1)
// "<study>: N of M runs failed (a, b, ...); logs in <staging>" when any failed. Returns the outcome
// (with the stopped runs).
FarmOutcome run_study_runs(RunFarm& farm, const std::vector<FarmRun>& runs, const FarmSettings& settings,
                           const std::string& study, const std::string& after_fixing = "");

}  // namespace vgdr::scenarios
