// The child-process runner of the studies (sweep, bond-sweep, filter-study): each run is a child
// `vgdr run` process with its own log, up to a number of them in parallel, so runs never share
// state. (A run farm over MPI would replace this file.)
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/schema/scenario_overrides.h"

namespace vgdr::scenarios {

// The argument list (without the executable) of one child `vgdr run SCENARIO --out DIR [--quiet]` with
// the flags of `o` (override_args). Without --quiet the child writes a progress line a minute to its log.
std::vector<std::string> child_run_args(const std::filesystem::path& scenario_file, const std::filesystem::path& out_dir,
                                        const ScenarioOverrides& o, bool quiet = true);

// Parallel child runs for a --jobs value: `jobs` when > 0, else half the cores (at least 1).
int parallel_runs(int jobs);

// Runs `vgdr` child processes (one argument list each, without the executable), up to `parallel` at
// a time, each with OMP_NUM_THREADS = cores / parallel and its output in the matching log file.
// Returns the number of children that failed. With `stopped` given, a child that exits with 3 (`vgdr run
// --stop-at-s`: stopped with a checkpoint) is counted there instead of as a failure.
int run_vgdr_children(const std::filesystem::path& vgdr_executable, const std::vector<std::vector<std::string>>& args,
                      const std::vector<std::filesystem::path>& logs, int parallel, bool quiet,
                      int* stopped = nullptr);

}  // namespace vgdr::scenarios
