// Hopper vessel geometry: cone height, radius at height z, wall distance, the inside test, the
// discharged test and the volumes, for a cone (with bin) and a flat-bottomed silo.
#include "particles/hopper/vessel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace vgdr::particles::hopper {
namespace {

HopperGeometry cone(double angle_deg, double d, double orifice_over_d, double top_over_d, double bin_over_d = 0.0) {
  VesselInDiameters v;
  v.wall_angle_from_horizontal_deg = angle_deg;
  v.particle_diameter_m = d;
  v.orifice_over_d = orifice_over_d;
  v.top_diameter_over_d = top_over_d;
  v.bin_height_over_d = bin_over_d;
  return HopperGeometry(v);
}

TEST(HopperGeometry, ConeHeightAndWallDistance) {
  const HopperGeometry g = cone(60.0, 2e-3, 5.0, 15.0);
  // (D_top - D)/2 tan 60 = 5 d sqrt(3).
  EXPECT_NEAR(g.cone_height_m(), 5.0 * 2e-3 * std::sqrt(3.0), 1e-15);
  EXPECT_DOUBLE_EQ(g.orifice_diameter_m(), 0.01);
  EXPECT_DOUBLE_EQ(g.top_radius_m(), 0.015);
  EXPECT_DOUBLE_EQ(g.wall_width_m(), 0.01);
  // On the axis at height z the perpendicular distance is (R(z) - 0) sin a, R(z) = R0 + z / tan a.
  const double a = 60.0 * std::numbers::pi / 180.0, z = 4e-3, R0 = 5e-3;
  EXPECT_NEAR(wall_distance_m(g, 0.0, z), (R0 + z / std::tan(a)) * std::sin(a), 1e-15);
  EXPECT_NEAR(radius_at_m(g, z), R0 + z / std::tan(a), 1e-15);
  EXPECT_NEAR(cone_radius_at_m(g, g.cone_height_m()), g.top_radius_m(), 1e-15);
  // On the wall: zero; outside: negative.
  EXPECT_NEAR(wall_distance_m(g, R0 + z / std::tan(a), z), 0.0, 1e-15);
  EXPECT_LT(wall_distance_m(g, R0 + z / std::tan(a) + 1e-3, z), 0.0);
  // Above the cone (bin): R_top - rho.
  EXPECT_NEAR(wall_distance_m(g, 0.01, g.cone_height_m() + 1e-3), 0.015 - 0.01, 1e-15);
  EXPECT_EQ(radius_at_m(g, g.cone_height_m() + 1e-3), g.top_radius_m());
  EXPECT_NEAR(half_angle_from_vertical_deg(g), 30.0, 1e-12);
  EXPECT_EQ(measurement_section_top_m(g), g.cone_height_m());
}

TEST(HopperGeometry, DischargedBelowTheRemovalPlaneOrBesideTheVessel) {
  VesselInDiameters v;
  v.wall_angle_from_horizontal_deg = 45.0;
  v.particle_diameter_m = 3e-3;
  v.orifice_over_d = 6.0;
  v.top_diameter_over_d = 14.0;
  v.removal_depth_over_d = 4.0;
  const HopperGeometry g(v);
  const double d = 3e-3, R_top = 7.0 * d, hc = g.cone_height_m();  // hc = 4 d tan 45 = 12 mm
  EXPECT_DOUBLE_EQ(g.removal_plane_z_m(), -4.0 * d);
  // Below the removal plane (-4 d): discharged anywhere.
  EXPECT_TRUE(particle_discharged(g, 0.0, 0.0, -4.0 * d - 1e-6));
  EXPECT_FALSE(particle_discharged(g, 0.0, 0.0, -4.0 * d + 1e-6));  // still falling
  // Inside the vessel: never.
  EXPECT_FALSE(particle_discharged(g, 0.0, 0.0, 0.5 * hc));
  EXPECT_FALSE(particle_discharged(g, R_top - 0.5 * d, 0.0, hc + d));
  // Beside the vessel below the cone top (flung sideways under the cone): discharged.
  EXPECT_TRUE(particle_discharged(g, 0.0, R_top + 1e-4, 0.5 * hc));
  EXPECT_TRUE(particle_discharged(g, R_top, R_top, -d));
  // Beside the bin above the cone top is not a discharge (that would be a wall failure, left to the
  // engine's escape check).
  EXPECT_FALSE(particle_discharged(g, R_top + 1e-4, 0.0, hc + d));
  // Flat bottom: the vessel's widest section starts at z = 0.
  v.vessel = VesselKind::flat_bottom;
  v.bin_height_over_d = 10.0;
  const HopperGeometry f(v);
  EXPECT_TRUE(particle_discharged(f, R_top + 1e-4, 0.0, -1e-4));
  EXPECT_FALSE(particle_discharged(f, R_top + 1e-4, 0.0, 1e-4));
}

TEST(HopperGeometry, FlatBottomHasNoConeAndACornerSection) {
  VesselInDiameters v;
  v.vessel = VesselKind::flat_bottom;
  v.particle_diameter_m = 3e-3;
  v.orifice_over_d = 6.0;
  v.top_diameter_over_d = 17.0;
  v.bin_height_over_d = 20.0;
  const HopperGeometry g(v);
  EXPECT_TRUE(g.flat_bottom());
  EXPECT_EQ(g.cone_height_m(), 0.0);
  EXPECT_EQ(half_angle_from_vertical_deg(g), 90.0);
  EXPECT_DOUBLE_EQ(g.vessel_top_m(), 0.06);
  // Corner section: (R_top - R0) = 5.5 d.
  EXPECT_NEAR(measurement_section_top_m(g), 5.5 * 3e-3, 1e-15);
  // Side-wall distance is R_top - rho at every height above the bottom; the radius is R_top.
  EXPECT_NEAR(wall_distance_m(g, 0.01, 1e-3), 0.0255 - 0.01, 1e-15);
  EXPECT_EQ(radius_at_m(g, 1e-3), g.top_radius_m());
  // A flat bottom needs a bin.
  v.bin_height_over_d = 0.0;
  EXPECT_THROW(HopperGeometry{v}, std::invalid_argument);
}

TEST(HopperGeometry, InsideTestKeepsTheMarginToWallsGateAndLid) {
  const HopperGeometry g = cone(60.0, 3e-3, 6.0, 11.0, 4.0);
  const double r = 1.5e-3, m = 0.15e-3, hc = g.cone_height_m(), top = g.vessel_top_m();
  // On the axis: inside between z = r + m and top - r - m.
  EXPECT_TRUE(sphere_inside_vessel(g, {0, 0, r + m}, r, m));
  EXPECT_FALSE(sphere_inside_vessel(g, {0, 0, r + m - 1e-9}, r, m));
  EXPECT_TRUE(sphere_inside_vessel(g, {0, 0, top - r - m}, r, m));
  EXPECT_FALSE(sphere_inside_vessel(g, {0, 0, top - r - m + 1e-9}, r, m));
  // In the bin: r + m from the cylinder.
  const double rho_max = g.top_radius_m() - r - m;
  EXPECT_TRUE(clear_of_side_walls(g, rho_max - 1e-9, hc + 3e-3, r + m));
  EXPECT_FALSE(clear_of_side_walls(g, rho_max + 1e-9, hc + 3e-3, r + m));
  // In the cone: the perpendicular distance to the generator.
  const double z = 0.5 * hc;
  const double rho_wall = (z * g.cos_wall_angle() - (r + m)) / g.sin_wall_angle() + g.orifice_radius_m();
  EXPECT_TRUE(clear_of_side_walls(g, rho_wall - 1e-9, z, r + m));
  EXPECT_FALSE(clear_of_side_walls(g, rho_wall + 1e-9, z, r + m));
}

TEST(HopperGeometry, VolumesOfFrustumAndBin) {
  const HopperGeometry g = cone(45.0, 1e-3, 2.0, 6.0, 3.0);  // R0 = 1 mm, R_top = 3 mm, hc = 2 mm, bin 3 mm
  const double pi = std::numbers::pi;
  const double frustum = pi * 2e-3 / 3.0 * (1e-6 + 3e-6 + 9e-6);
  EXPECT_NEAR(vessel_volume_m3(g), frustum + pi * 9e-6 * 3e-3, 1e-18);
  EXPECT_NEAR(volume_below_m3(g, g.vessel_top_m()), vessel_volume_m3(g), 1e-18);
  // Half the cone height: radius 2 mm.
  EXPECT_NEAR(volume_below_m3(g, 1e-3), pi * 1e-3 / 3.0 * (1e-6 + 2e-6 + 4e-6), 1e-18);
  EXPECT_EQ(volume_below_m3(g, 0.0), 0.0);
}

}  // namespace
}  // namespace vgdr::particles::hopper
