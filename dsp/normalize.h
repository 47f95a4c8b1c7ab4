// Normalisation of a load signal before analysis.
#pragma once
#include "dsp/units.h"
#include <span>
#include <vector>

namespace vgdr::dsp {

// Arithmetic mean; precondition: x not empty (throws std::invalid_argument). Compensated summation;
// finite samples whose plain sum would overflow are summed as x_i / n, so the mean of finite samples
// is finite.
double mean(std::span<const double> x);

// x - mean(x).
std::vector<double> remove_mean(std::span<const double> x);
void remove_mean_in_place(std::span<double> x);

// Density normalisation of Faqih et al. (2006): the weight signal divided by the bulk density gives
// a "volume" signal comparable between powders. volume_m3 = weight_N / (bulk_density_kg_m3 * g).
// Preconditions: bulk_density_kg_m3 > 0 and gravity_m_s2 > 0 (throws std::invalid_argument naming
// `density_kg_m3` / `gravity_m_s2`).
std::vector<double> weight_to_volume_m3(std::span<const double> weight_N, double bulk_density_kg_m3,
                                        double gravity_m_s2 = kStandardGravity_m_s2);

}  // namespace vgdr::dsp
