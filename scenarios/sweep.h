// `vgdr sweep`: a scenario at several drum speeds (and seeds, and materials) -> RSD per speed with
// its spread over seeds, the flow index with its uncertainty, and the SD-vs-rpm plot (paper Fig. 8).
// Each run is a child `vgdr run` process (runs in parallel up to `jobs`), so runs never share state.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/scenario.h"

namespace vgdr::scenarios {

// Overrides applied to a scenario by `vgdr run --rpm/--seed/--material/--kind/--set` (and so by the
// child runs of sweep and filter-study).
struct ScenarioOverrides {
  std::optional<double> speed_rpm;
  std::optional<std::int64_t> seed;
  std::optional<std::string> material;  // a preset name from scenarios/materials/
  std::optional<std::string> kind;      // "gdr" | "empty_cylinder"
  // "section.key=value" items applied to the file's TOML tree before binding (apply_set_overrides);
  // read_scenario(file, set) / read_scenario_with_overrides apply them, apply_overrides does not.
  std::vector<std::string> set;
};
// Applies --rpm/--seed/--material/--kind to a scenario that was read with o.set, and re-validates;
// errors name the flag. Throws std::invalid_argument when --material meets a --set material.* item (the
// preset replaces the whole [material] section, which would silently drop the --set).
void apply_overrides(Scenario& s, const ScenarioOverrides& o);

// read_scenario(file, o.set), then apply_overrides(s, o): what `vgdr run FILE <flags>` runs.
Scenario read_scenario_with_overrides(const std::filesystem::path& file, const ScenarioOverrides& o);

// The `vgdr run` flags that reproduce `o` in a child process: --rpm, --seed, --material, --kind and one
// --set per item, in that order (absent overrides give no flag).
std::vector<std::string> override_args(const ScenarioOverrides& o);

// The argument list (without the executable) of one child `vgdr run SCENARIO --out DIR --quiet` with
// the flags of `o` (override_args).
std::vector<std::string> child_run_args(const std::filesystem::path& scenario_file, const std::filesystem::path& out_dir,
                                        const ScenarioOverrides& o);

// Parallel child runs for a --jobs value: `jobs` when > 0, else half the cores (at least 1).
int parallel_runs(int jobs);

struct SweepOptions {
  std::vector<double> speeds_rpm{5, 10, 15, 20};
  int seeds = 1;                       // seeds scenario.seed, +1, ... per speed
  std::vector<std::string> materials;  // empty: the scenario's own material
  int jobs = 0;                        // parallel runs; 0: cores / 2, at least 1
  std::vector<std::string> set;        // --set items passed to every run
  bool quiet = false;
};

// Runs `vgdr` child processes (one argument list each, without the executable), up to `parallel` at
// a time, each with OMP_NUM_THREADS = cores / parallel and its output in the matching log file.
// Returns the number of children that failed.
int run_vgdr_children(const std::filesystem::path& vgdr_executable, const std::vector<std::vector<std::string>>& args,
                      const std::vector<std::filesystem::path>& logs, int parallel, bool quiet);

int run_sweep(const std::filesystem::path& scenario_file, const SweepOptions& options,
              const std::filesystem::path& out_dir, const std::filesystem::path& vgdr_executable);

}  // namespace vgdr::scenarios
