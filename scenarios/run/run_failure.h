// The exception of a failed run, for which the `vgdr` command exits with 1 (bad input: 2).
#pragma once
#include <stdexcept>

namespace vgdr::scenarios {

// A run that started and could not finish: the bed's state became invalid (particles::DemRunError),
// the rig's integrator failed, a checkpoint could not be read back, or the results could not be written
// (a full disk); a study whose runs failed (run_study_runs); a failed hopper run (HopperRunFailure).
// The `vgdr` command exits with 1 for it; bad input (ScenarioError, std::invalid_argument, an
// unwritable output folder refused before any work) exits with 2. A failed `vgdr run` or `vgdr hopper`
// commits nothing (an existing results folder stays as it was); a study keeps its staging folder, and a
// hopper-matrix writes its folder with the failed cells as ERR.
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace vgdr::scenarios
