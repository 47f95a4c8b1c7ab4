// `vgdr sweep`: a scenario at several drum speeds (and seeds, and materials) -> RSD per speed with
// its spread over seeds, the flow index with its uncertainty, and the SD-vs-rpm plot (paper Fig. 8).
// Each run is a child `vgdr run` process (runs in parallel up to `jobs`), so runs never share state.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/scenario.h"

namespace vgdr::scenarios {

// Overrides applied to a scenario by `vgdr run --rpm/--seed/--material` (and so by sweep's children).
struct ScenarioOverrides {
  std::optional<double> speed_rpm;
  std::optional<std::int64_t> seed;
  std::optional<std::string> material;  // a preset name from scenarios/materials/
  std::optional<std::string> kind;      // "gdr" | "empty_cylinder"
};
// Applies and re-validates; errors name the flag.
void apply_overrides(Scenario& s, const ScenarioOverrides& o);

struct SweepOptions {
  std::vector<double> speeds_rpm{5, 10, 15, 20};
  int seeds = 1;                       // seeds scenario.seed, +1, ... per speed
  std::vector<std::string> materials;  // empty: the scenario's own material
  int jobs = 0;                        // parallel runs; 0: cores / 2, at least 1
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
