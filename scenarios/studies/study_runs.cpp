#include "scenarios/studies/study_runs.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "dsp/format.h"
#include "scenarios/run/run_failure.h"
#include "scenarios/studies/farm/child_slots.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;

void check_study_farm_flags(const StudyFarmFlags& f) {
  if (f.jobs < 0) throw_invalid_value("--jobs", f.jobs, ">= 0 (0: cores / threads per run)");
  if (f.threads_per_run < 0) throw_invalid_value("--threads-per-run", f.threads_per_run, ">= 0 (0: the scenario's dem.threads)");
}

std::vector<std::string> threads_set_items(const StudyFarmFlags& f) {
  if (f.threads_per_run <= 0) return {};
  return {"dem.threads=" + std::to_string(f.threads_per_run)};
}

FarmSettings study_farm_settings(const StudyFarmFlags& f, const Scenario& base, const fs::path& scenario_file,
                                 const fs::path& staging_dir) {
  check_study_farm_flags(f);
  FarmSettings s;
  s.jobs = f.jobs;
  s.threads_per_run = threads_per_run(f.threads_per_run, base.dem.threads, cores_owned());
  s.quiet = f.quiet;
  s.results_dir = staging_dir;
  s.scenario_file = fs::absolute(scenario_file);
  return s;
}

double run_cost_estimate(const Scenario& s) {
  const double simulated_s = s.run.conditioning_revolutions * 60.0 / s.run.speed_rpm + s.run.record_duration_s;
  if (s.run.kind != "gdr") return simulated_s;
  const double drum_volume_m3 = std::numbers::pi / 4.0 * s.drum.diameter_m * s.drum.diameter_m * s.drum.length_m;
  const double grain_volume_m3 = std::numbers::pi / 6.0 * std::pow(s.bed.diameter_m, 3);
  return drum_volume_m3 * s.bed.fill_fraction / grain_volume_m3 * simulated_s;
}

std::vector<std::string> child_run_args(const fs::path& scenario_file, const fs::path& out_dir,
                                        const ScenarioOverrides& o, bool quiet) {
  std::vector<std::string> a{"run", fs::absolute(scenario_file).string(), "--out", out_dir.string()};
  if (quiet) a.push_back("--quiet");
  const std::vector<std::string> flags = override_args(o);
  a.insert(a.end(), flags.begin(), flags.end());
  return a;
}

FarmRun study_run(std::string name, std::vector<std::string> args, const fs::path& dir, const Scenario& resolved) {
  return {std::move(name), std::move(args), dir.string() + ".log", run_cost_estimate(resolved)};
}

FarmOutcome run_study_runs(RunFarm& farm, const std::vector<FarmRun>& runs, const FarmSettings& settings,
                           const std::string& study, const std::string& after_fixing) {
  const FarmOutcome out = farm.run(runs, settings);
  if (const int failed = out.failed(); failed > 0) {
    throw RunFailure(study + ": " + std::to_string(failed) + " of " + std::to_string(runs.size()) +
                     " runs failed (" + out.failed_names(runs) + "; logs in " + settings.results_dir.string() + ")" +
                     after_fixing);
  }
  return out;
}

}  // namespace vgdr::scenarios
