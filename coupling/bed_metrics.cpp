#include "coupling/bed_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace vgdr::coupling {

double occupied_area_m2(std::span<const double> x_m, std::span<const double> z_m, double cell_m) {
  if (!(cell_m > 0.0)) throw std::invalid_argument("occupied_area_m2: cell_m must be > 0");
  if (x_m.size() != z_m.size()) throw std::invalid_argument("occupied_area_m2: x and z differ in length");
  if (x_m.empty()) return 0.0;
  const auto [xmin, xmax] = std::minmax_element(x_m.begin(), x_m.end());
  const auto [zmin, zmax] = std::minmax_element(z_m.begin(), z_m.end());
  const auto nx = static_cast<std::size_t>(std::floor((*xmax - *xmin) / cell_m)) + 1;
  const auto nz = static_cast<std::size_t>(std::floor((*zmax - *zmin) / cell_m)) + 1;
  std::vector<std::uint8_t> occupied(nx * nz, 0);
  for (std::size_t i = 0; i < x_m.size(); ++i) {
    const auto ix = static_cast<std::size_t>((x_m[i] - *xmin) / cell_m);
    const auto iz = static_cast<std::size_t>((z_m[i] - *zmin) / cell_m);
    occupied[std::min(iz, nz - 1) * nx + std::min(ix, nx - 1)] = 1;
  }
  std::size_t count = 0;
  for (const auto o : occupied) count += o;
  return static_cast<double>(count) * cell_m * cell_m;
}

}  // namespace vgdr::coupling
