#include "particles/hopper/fill.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "particles/size_distribution.h"

namespace vgdr::particles::hopper {

ParticleState lattice_fill(const HopperGeometry& g, double density_kg_m3, std::uint64_t seed, std::size_t max_particles) {
  const double d = g.particle_diameter_m(), r = g.particle_radius_m();
  const double s = 1.1 * d, jitter = 0.04 * d, margin = 0.05 * d;
  Rng rng(seed);
  ParticleState p;
  const int nxy = static_cast<int>(std::ceil(g.top_radius_m() / s)) + 1;
  for (double z = r + margin + jitter; z + r + jitter <= g.vessel_top_m(); z += s) {
    for (int ix = -nxy; ix <= nxy; ++ix) {
      for (int iy = -nxy; iy <= nxy; ++iy) {
        // Odd layers offset by half a spacing (denser than simple cubic, no overlaps).
        const double off = (static_cast<int>(std::lround(z / s)) % 2) ? 0.5 * s : 0.0;
        const double x = ix * s + off + rng.uniform(-jitter, jitter);
        const double y = iy * s + off + rng.uniform(-jitter, jitter);
        const double zz = z + rng.uniform(-jitter, jitter);
        if (!clear_of_side_walls(g, std::hypot(x, y), zz, r + margin)) continue;
        p.add(Eigen::Vector3d(x, y, zz), r, density_kg_m3);
        if (max_particles > 0 && p.size() >= max_particles) return p;
      }
    }
  }
  return p;
}

namespace {

// Grid of cells of edge d over the vessel's bounding cylinder holding the kept centres, for the
// overlap test of the random insertion.
class InsertionGrid {
 public:
  explicit InsertionGrid(const HopperGeometry& g)
      : d_(g.particle_diameter_m()), lo_xy_(-g.top_radius_m()),
        nc_(static_cast<int>(std::ceil(2.0 * g.top_radius_m() / d_)) + 1),
        nzc_(static_cast<int>(std::ceil(g.vessel_top_m() / d_)) + 1),
        cells_(static_cast<std::size_t>(nc_ * nc_ * nzc_)) {}

  // Whether a centre c comes closer than min_distance_m (<= d) to a kept one.
  bool overlaps(const Eigen::Vector3d& c, double min_distance_m) const {
    const int ix = cell(c.x(), nc_, lo_xy_), iy = cell(c.y(), nc_, lo_xy_), iz = cell(c.z(), nzc_, 0.0);
    for (int a = std::max(0, ix - 1); a <= std::min(nc_ - 1, ix + 1); ++a)
      for (int b = std::max(0, iy - 1); b <= std::min(nc_ - 1, iy + 1); ++b)
        for (int e = std::max(0, iz - 1); e <= std::min(nzc_ - 1, iz + 1); ++e)
          for (std::uint32_t k : cells_[static_cast<std::size_t>((e * nc_ + b) * nc_ + a)])
            if ((kept_[k] - c).squaredNorm() < min_distance_m * min_distance_m) return true;
    return false;
  }
  void add(const Eigen::Vector3d& c) {
    const int ix = cell(c.x(), nc_, lo_xy_), iy = cell(c.y(), nc_, lo_xy_), iz = cell(c.z(), nzc_, 0.0);
    cells_[static_cast<std::size_t>((iz * nc_ + iy) * nc_ + ix)].push_back(static_cast<std::uint32_t>(kept_.size()));
    kept_.push_back(c);
  }
  std::size_t size() const { return kept_.size(); }
  std::vector<Eigen::Vector3d> take() { return std::move(kept_); }

 private:
  int cell(double c, int n, double lo) const { return std::clamp(static_cast<int>((c - lo) / d_), 0, n - 1); }
  double d_, lo_xy_;
  int nc_, nzc_;
  std::vector<std::vector<std::uint32_t>> cells_;
  std::vector<Eigen::Vector3d> kept_;
};

}  // namespace

ParticleState random_fill(const HopperGeometry& g, double density_kg_m3, double solid_fraction, std::uint64_t seed,
                          std::size_t max_particles) {
  const double d = g.particle_diameter_m(), r = g.particle_radius_m(), R_top = g.top_radius_m();
  const double margin = 0.05 * d;
  Rng rng(seed);
  const double vp = std::numbers::pi / 6.0 * d * d * d;
  const auto target = static_cast<std::size_t>(solid_fraction * vessel_volume_m3(g) / vp);
  InsertionGrid grid(g);
  const std::size_t max_tries = 200 * std::max<std::size_t>(target, 1);
  for (std::size_t tries = 0; tries < max_tries && grid.size() < target; ++tries) {
    // One draw per statement: the order of a call's arguments is unspecified (GCC takes them right to
    // left, Clang left to right), so three draws inside one constructor call gave each compiler its own
    // fill. z, y, x is the order of every fill made so far (GCC).
    const double cz = rng.uniform(0.0, g.vessel_top_m());
    const double cy = rng.uniform(-R_top, R_top);
    const double cx = rng.uniform(-R_top, R_top);
    const Eigen::Vector3d c(cx, cy, cz);
    if (!sphere_inside_vessel(g, c, r, margin)) continue;
    if (grid.overlaps(c, d + margin)) continue;
    grid.add(c);
  }
  std::vector<Eigen::Vector3d> kept = grid.take();
  std::sort(kept.begin(), kept.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.z() < b.z(); });
  ParticleState p;
  for (const auto& c : kept) {
    p.add(c, r, density_kg_m3);
    if (max_particles > 0 && p.size() >= max_particles) break;
  }
  return p;
}

}  // namespace vgdr::particles::hopper
