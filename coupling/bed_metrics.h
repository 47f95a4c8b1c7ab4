// Bed measures computed from particle positions (pure functions).
#pragma once
#include <span>

namespace vgdr::coupling {

// Bulk cross-section area of the bed [m^2] by pixel counting, as the paper's image analysis does:
// particle centres are projected onto the x-z plane (the drum cross-section) and binned on a square
// grid of `cell_m` (use the mean particle diameter); the area is (occupied cells) * cell_m^2.
// Dilation (the paper's Table 3) = area / area_settled - 1. Preconditions: cell_m > 0, equal spans.
double occupied_area_m2(std::span<const double> x_m, std::span<const double> z_m, double cell_m);

}  // namespace vgdr::coupling
