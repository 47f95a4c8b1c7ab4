#include "scenarios/hopper/hopper.h"

#include <iostream>
#include <stdexcept>

#include "scenarios/hopper/hopper_output.h"
#include "scenarios/report/results_dir.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;

void run_hopper(const fs::path& scenario_file, const fs::path& out_dir, bool quiet, const HopperOverrides& overrides) {
  const HopperScenario s = load_hopper_scenario(scenario_file, overrides);
  ResultsDir out(out_dir);  // an unwritable folder is refused here, before any work: bad input, as in `vgdr run`
  try {
    const HopperRunResult r = simulate_hopper(s, s.hopper.vtk_interval_s > 0 ? out.path("vtk") : fs::path{}, quiet);
    try {
      write_hopper_outputs(s, r, out.staging_dir(), quiet);
      out.commit();
    } catch (const std::exception& e) {  // e.g. a full disk: the staging folder goes, an existing folder stays
      throw std::runtime_error(results_not_written_message(out_dir, e.what()));
    }
    if (!quiet)
      std::cerr << "hopper: " << particles::hopper::regime_name(r.stats.regime) << ", steady rate " << r.stats.steady_rate_kg_s
                << " kg/s (Beverloo/Rose-Tanaka " << r.beverloo_rate_kg_s << " kg/s)\n";
  } catch (const std::exception& e) {
    throw HopperRunFailure(e.what());
  }
}

}  // namespace vgdr::scenarios
