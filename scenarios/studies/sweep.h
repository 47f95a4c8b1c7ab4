// `vgdr sweep`: a scenario at several drum speeds (and seeds, and materials) -> RSD per speed with
// its spread over seeds, the flow index with its uncertainty, and the SD-vs-rpm plot (paper Fig. 8).
// Each run is a child `vgdr run` process (runs in parallel up to `jobs`), so runs never share state.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/schema/scenario.h"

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

// The argument list (without the executable) of one child `vgdr run SCENARIO --out DIR [--quiet]` with
// the flags of `o` (override_args). Without --quiet the child writes a progress line a minute to its log.
std::vector<std::string> child_run_args(const std::filesystem::path& scenario_file, const std::filesystem::path& out_dir,
                                        const ScenarioOverrides& o, bool quiet = true);

// Parallel child runs for a --jobs value: `jobs` when > 0, else half the cores (at least 1).
int parallel_runs(int jobs);

// Refuses (std::invalid_argument naming `flag` and the values) a list in which a value is given twice or
// two values give the same run folder tag `tag(value)`, so that two runs would share one folder.
void refuse_colliding_values(const std::string& flag, const std::vector<double>& values,
                             std::string (*tag)(double));

// The run folder tag of a sweep speed: "rpm%04.1f" (0.1 rpm resolution), e.g. "rpm05.0".
std::string sweep_rpm_tag(double speed_rpm);

struct SweepOptions {
  std::vector<double> speeds_rpm{5, 10, 15, 20};
  int seeds = 1;                       // seeds scenario.seed, +1, ... per speed
  std::vector<std::string> materials;  // empty: the scenario's own material
  int jobs = 0;                        // parallel runs (>= 0); 0: cores / 2, at least 1
  std::vector<std::string> set;        // --set items passed to every run
  bool quiet = false;
  // Continue the interrupted sweep of the same request in "<out>.partial" (see run_sweep).
  bool resume = false;
  // Stop every unfinished run at this simulated time [s] with a checkpoint (`vgdr run --stop-at-s`);
  // the sweep then exits with 3 and continues later with `resume`.
  std::optional<double> stop_at_s;
};

// Runs `vgdr` child processes (one argument list each, without the executable), up to `parallel` at
// a time, each with OMP_NUM_THREADS = cores / parallel and its output in the matching log file.
// Returns the number of children that failed. With `stopped` given, a child that exits with 3 (`vgdr run
// --stop-at-s`: stopped with a checkpoint) is counted there instead of as a failure.
int run_vgdr_children(const std::filesystem::path& vgdr_executable, const std::vector<std::vector<std::string>>& args,
                      const std::vector<std::filesystem::path>& logs, int parallel, bool quiet,
                      int* stopped = nullptr);

// Runs the sweep. Speeds that repeat or share a folder tag (sweep_rpm_tag) and repeated materials are
// refused before anything is written. The runs live in the fixed staging folder ".<out name>.partial" beside `out_dir`,
// which survives an interruption (Ctrl-C, a killed process, a power cut) and a failed run; the
// request (scenario file and its text, speeds, seeds, materials, --set items) is stored there as
// sweep_request.json. With `resume`, a request that differs from the stored one is refused (the
// error names the field), finished runs (summary.json present) are kept, runs with a checkpoint
// continue from it bit-identically (`vgdr run --resume`), the others start again. Without
// `resume`, an existing staging folder is refused. A lock file held by the sweep and its child runs
// refuses a second sweep on the same folder while any of them is alive. Returns 0 when every run
// finished and the results were committed, 3 when runs stopped at `stop_at_s`. sweep.json gives per
// speed the mean and SD over seeds, and per material the flow index with its SD over seeds; with one
// seed the SDs are null (not measured), as are the SD columns of sweep.csv (empty fields).
int run_sweep(const std::filesystem::path& scenario_file, const SweepOptions& options,
              const std::filesystem::path& out_dir, const std::filesystem::path& vgdr_executable);

}  // namespace vgdr::scenarios
