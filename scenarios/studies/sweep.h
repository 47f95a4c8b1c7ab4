// `vgdr sweep`: a scenario at several drum speeds (and seeds, and materials) -> RSD per speed with
// its spread over seeds, the flow index with its uncertainty, and the SD-vs-rpm plot (paper Fig. 8).
// Each run is a child `vgdr run` process executed by the run farm (scenarios/studies/study_runs.h), on
// this machine or over MPI ranks, so runs never share state.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/schema/scenario.h"
#include "scenarios/studies/study_runs.h"
#include "scenarios/schema/scenario_overrides.h"

namespace vgdr::scenarios {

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
  StudyFarmFlags farm;                 // --jobs, --threads-per-run, --quiet
  std::vector<std::string> set;        // --set items passed to every run
  // Continue the interrupted sweep of the same request in "<out>.partial" (see run_sweep).
  bool resume = false;
  // Stop every unfinished run at this simulated time [s] with a checkpoint (`vgdr run --stop-at-s`);
  // the sweep then exits with 3 and continues later with `resume`.
  std::optional<double> stop_at_s;
};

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
// The runs go to `farm`: --threads-per-run adds dem.threads to the runs' --set items (so it is part of the
// request a --resume must repeat), and the request does not depend on the farm (resume on any P, with or
// without MPI).
int run_sweep(const std::filesystem::path& scenario_file, const SweepOptions& options,
              const std::filesystem::path& out_dir, RunFarm& farm);

}  // namespace vgdr::scenarios
