// rig/rsd_references.h: the candidate RSD references of a rig, against hand-derived statics.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "rig/rsd_references.h"
#include "rig/statics.h"

namespace vgdr::rig {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(FillBedMass, IsFillTimesInnerVolumeTimesBulkDensity) {
  const DrumParams d;  // the paper's 8 x 10 in. drum, 1/4 in. walls and plates
  const double r = 0.5 * d.outer_diameter_m - d.wall_thickness_m;
  const double depth = d.depth_m - 2.0 * d.end_plate_thickness_m;
  EXPECT_NEAR(fill_bed_mass_kg(d, 0.4, 936.0), 0.4 * kPi * r * r * depth * 936.0, 1e-12);
  EXPECT_NEAR(fill_bed_mass_kg(d, 0.2, 500.0) * 2.0, fill_bed_mass_kg(d, 0.4, 500.0), 1e-12);
  EXPECT_THROW(fill_bed_mass_kg(d, 0.0, 936.0), std::invalid_argument);
  EXPECT_THROW(fill_bed_mass_kg(d, 1.0, 936.0), std::invalid_argument);
  EXPECT_THROW(fill_bed_mass_kg(d, 0.4, 0.0), std::invalid_argument);
}

TEST(SettledBedCom, HalfFullIsTheSemicircleCentroidAndTheFractionIsKept) {
  const Eigen::Vector3d half = settled_bed_com_m(0.1, 0.5);
  EXPECT_NEAR(half.x(), 0.0, 0.0);
  EXPECT_NEAR(half.z(), -4.0 * 0.1 / (3.0 * kPi), 1e-12);
  // A lower fill sits deeper; the centroid of a thin segment tends to the wall (z -> -R).
  EXPECT_LT(settled_bed_com_m(0.1, 0.4).z(), half.z());
  EXPECT_NEAR(settled_bed_com_m(0.1, 1e-6).z(), -0.1, 1e-4);
  EXPECT_THROW(settled_bed_com_m(0.0, 0.4), std::invalid_argument);
  EXPECT_THROW(settled_bed_com_m(0.1, 1.0), std::invalid_argument);
}

TEST(RsdReferenceLoads, MatchTheMomentBalanceAboutThePivot) {
  const RigParams p;  // the paper rig: load cell contact and pivot at the same height (z = -0.14 m)
  const double m = 2.5;
  const Eigen::Vector3d com(-0.024, 0.0, -0.041);
  const RsdReferenceLoads l = rsd_reference_loads(p, m, com, 0.5);
  const double g = p.gravity_m_s2;
  const double arm_lc = p.load_cell.contact_position_m.x() - p.frame.pivot_position_m.x();
  EXPECT_DOUBLE_EQ(l.bed_weight_N, m * g);
  EXPECT_DOUBLE_EQ(l.load_cell_full_scale_N, p.load_cell.range_N);
  EXPECT_NEAR(l.load_cell_mean_N, 0.5 * p.load_cell.range_N, 1e-9);
  EXPECT_NEAR(l.drum_and_bed_weight_N, (drum_mass_properties(p.drum).mass_kg + m) * g, 1e-12);
  // The bed's share: its weight times its arm over the load cell's arm (the frame tilts by ~1e-4 rad).
  EXPECT_NEAR(l.bed_share_N, m * g * (com.x() - p.frame.pivot_position_m.x()) / arm_lc, 1e-3 * l.bed_share_N);
  // Taking the counterweight off adds its moment back at the load cell.
  const double cw_arm = p.frame.pivot_position_m.x() - p.counterweight.body.position_m.x();
  EXPECT_NEAR(l.load_cell_no_counterweight_N - l.load_cell_mean_N, l.counterweight_mass_kg * g * cw_arm / arm_lc,
              1e-3 * l.load_cell_no_counterweight_N);
  EXPECT_GT(l.counterweight_mass_kg, 0.0);
  // Without a preload the rig's own counterweight is kept.
  RigParams fixed = p;
  fixed.counterweight.body.mass_kg = l.counterweight_mass_kg;
  const RsdReferenceLoads kept = rsd_reference_loads(fixed, m, com, std::nullopt);
  EXPECT_DOUBLE_EQ(kept.counterweight_mass_kg, l.counterweight_mass_kg);
  EXPECT_NEAR(kept.load_cell_mean_N, l.load_cell_mean_N, 1e-9);
  const Eigen::Vector3d moved(com.x() - 0.01, 0.0, com.z());  // the bed 1 cm towards the pivot
  EXPECT_NEAR(rsd_reference_loads(fixed, m, moved, std::nullopt).load_cell_mean_N,
              l.load_cell_mean_N - m * g * 0.01 / arm_lc, 1e-3 * l.load_cell_mean_N);
  EXPECT_THROW(rsd_reference_loads(p, 0.0, com, 0.5), std::invalid_argument);
  EXPECT_THROW(rsd_reference_loads(p, m, com, 1.0), std::invalid_argument);
}

TEST(RsdFactorFromBedWeight, IsTheRatioOfTheReferences) {
  EXPECT_DOUBLE_EQ(rsd_factor_from_bed_weight(25.0, 2.5), 10.0);
  EXPECT_THROW(rsd_factor_from_bed_weight(25.0, 0.0), std::invalid_argument);
  EXPECT_THROW(rsd_factor_from_bed_weight(-1.0, 2.5), std::invalid_argument);
}

}  // namespace
}  // namespace vgdr::rig
