// The results folder of one hopper run (`vgdr hopper`, and each run_<j> of `vgdr hopper-matrix`):
// discharge.csv (the samples and the flow rate between them), summary.json (geometry, material,
// fill, regime, rates against Beverloo / Rose-Tanaka, Jenike), the discharge plot and the
// mean-speed map (gnuplot; a warning on stderr unless quiet when gnuplot is missing).
#pragma once
#include <filesystem>

#include "scenarios/hopper/hopper.h"

namespace vgdr::scenarios {

void write_hopper_outputs(const HopperScenario& s, const HopperRunResult& r, const std::filesystem::path& folder,
                          bool quiet);

}  // namespace vgdr::scenarios
