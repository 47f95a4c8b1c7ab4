#include "dsp/normalize.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vgdr::dsp {

double mean(std::span<const double> x) {
  if (x.empty()) throw std::invalid_argument("mean: empty signal");
  // Pairwise-free but compensated (Neumaier) summation: 200k samples with a large DC offset.
  double sum = 0.0, comp = 0.0;
  for (double v : x) {
    const double t = sum + v;
    comp += std::abs(sum) >= std::abs(v) ? (sum - t) + v : (v - t) + sum;
    sum = t;
  }
  const double n = static_cast<double>(x.size());
  if (std::isfinite(sum + comp)) return (sum + comp) / n;
  // Finite samples whose sum overflows (e.g. 1e308 twice): sum x_i / n instead, which cannot.
  sum = 0.0;
  comp = 0.0;
  for (double v : x) {
    const double w = v / n;
    const double t = sum + w;
    comp += std::abs(sum) >= std::abs(w) ? (sum - t) + w : (w - t) + sum;
    sum = t;
  }
  return sum + comp;
}

std::vector<double> remove_mean(std::span<const double> x) {
  std::vector<double> out(x.begin(), x.end());
  remove_mean_in_place(out);
  return out;
}

void remove_mean_in_place(std::span<double> x) {
  const double m = mean(x);
  for (double& v : x) v -= m;
}

std::vector<double> weight_to_volume_m3(std::span<const double> weight_N, double bulk_density_kg_m3,
                                        double gravity_m_s2) {
  if (!std::isfinite(bulk_density_kg_m3) || bulk_density_kg_m3 <= 0)
    throw std::invalid_argument("density_kg_m3 = " + std::to_string(bulk_density_kg_m3) +
                                " must be finite and > 0");
  if (!std::isfinite(gravity_m_s2) || gravity_m_s2 <= 0)
    throw std::invalid_argument("gravity_m_s2 = " + std::to_string(gravity_m_s2) + " must be > 0");
  const double scale = 1.0 / (bulk_density_kg_m3 * gravity_m_s2);
  std::vector<double> out(weight_N.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = weight_N[i] * scale;
  return out;
}

}  // namespace vgdr::dsp
