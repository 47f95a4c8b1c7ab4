// The lattice and random fills: every sphere inside the vessel clear of the walls, no overlaps, the
// max_particles cap keeps the lowest, deterministic in the seed.
#include "particles/hopper/fill.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vgdr::particles::hopper {
namespace {

HopperGeometry small_cone() {
  VesselInDiameters v;
  v.wall_angle_from_horizontal_deg = 60.0;
  v.particle_diameter_m = 3e-3;
  v.orifice_over_d = 6.0;
  v.top_diameter_over_d = 11.0;
  v.bin_height_over_d = 4.0;
  return HopperGeometry(v);
}

void expect_inside_without_overlaps(const HopperGeometry& g, const ParticleState& p, double margin_m) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d c(p.x[i], p.y[i], p.z[i]);
    EXPECT_GE(c.z(), p.radius[i]) << i;
    EXPECT_LE(c.z(), g.vessel_top_m() - p.radius[i]) << i;
    EXPECT_TRUE(clear_of_side_walls(g, std::hypot(c.x(), c.y()), c.z(), p.radius[i] + margin_m)) << i;
    for (std::size_t j = i + 1; j < p.size(); ++j)
      EXPECT_GE((c - Eigen::Vector3d(p.x[j], p.y[j], p.z[j])).norm(), p.radius[i] + p.radius[j]) << i << " " << j;
  }
}

TEST(HopperFill, LatticeFillsTheVesselFromTheGateUp) {
  const HopperGeometry g = small_cone();
  const ParticleState all = lattice_fill(g, 2500.0, 1);
  ASSERT_GT(all.size(), 200u);
  expect_inside_without_overlaps(g, all, 0.05 * g.particle_diameter_m());
  const ParticleState capped = lattice_fill(g, 2500.0, 1, 100);
  ASSERT_EQ(capped.size(), 100u);
  for (std::size_t i = 0; i < capped.size(); ++i) EXPECT_EQ(capped.z[i], all.z[i]);  // the first (lowest) sites
  EXPECT_EQ(lattice_fill(g, 2500.0, 1).x, all.x);
  EXPECT_NE(lattice_fill(g, 2500.0, 2).x, all.x);
  EXPECT_NEAR(all.mass[0], 2500.0 * 4.0 / 3.0 * 3.14159265358979323846 * std::pow(1.5e-3, 3), 1e-15);
}

TEST(HopperFill, RandomInsertionReachesItsSolidFractionBottomUp) {
  const HopperGeometry g = small_cone();
  const ParticleState p = random_fill(g, 2500.0, 0.3, 7);
  const double vp = 3.14159265358979323846 / 6.0 * std::pow(3e-3, 3);
  // At most the target; in a vessel this small the 0.05 d wall margin stops it near 0.24 (the tries run out).
  const double solid = static_cast<double>(p.size()) * vp / vessel_volume_m3(g);
  EXPECT_LE(solid, 0.3);
  EXPECT_GT(solid, 0.2);
  expect_inside_without_overlaps(g, p, 0.05 * g.particle_diameter_m());
  for (std::size_t i = 1; i < p.size(); ++i) EXPECT_LE(p.z[i - 1], p.z[i]);
  const ParticleState capped = random_fill(g, 2500.0, 0.3, 7, 50);
  ASSERT_EQ(capped.size(), 50u);
  EXPECT_EQ(capped.z[49], p.z[49]);
}

}  // namespace
}  // namespace vgdr::particles::hopper
