// load_cell_stiffness_for_mode_hz: the load-cell stiffness that puts the loaded frame mode at a target
// frequency, against the analytic linearisation and the round trip through mode_frequency_hz.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "rig/statics.h"

namespace vgdr::rig {
namespace {

constexpr double kPi = std::numbers::pi;

RigParams with_stiffness(RigParams p, double k) {
  p.load_cell.target_mode_frequency_hz.reset();
  p.load_cell.stiffness_N_m = k;
  return p;
}

TEST(LoadCellStiffnessForMode, MatchesTheLinearisedMomentBalanceOfTheEmptyRig) {
  // Contact at pivot height (c_z = 0): K = k c_x^2 - g S_z at theta ~ 0, so
  // k = ((2 pi f)^2 I + g S_z) / c_x^2. theta is ~1e-4 rad, so 1e-6 relative covers cos(theta) - 1.
  const RigParams p;
  const FrameMassProperties mp = frame_mass_properties(p);
  const double cx = p.load_cell.contact_position_m.x() - p.frame.pivot_position_m.x();
  for (double f : {10.0, 20.0, 40.0}) {
    const double w = 2 * kPi * f;
    const double expected = (w * w * mp.locked_inertia_kg_m2 + p.gravity_m_s2 * mp.first_moment_kg_m.y()) / (cx * cx);
    EXPECT_NEAR(load_cell_stiffness_for_mode_hz(p, f), expected, 1e-6 * expected) << f << " Hz";
  }
}

TEST(LoadCellStiffnessForMode, RoundTripsThroughModeFrequencyWithABedLoad) {
  const RigParams p;
  const BedLoad bed = static_bed_load(p, 2.0, {0.02, 0.0, -0.04});
  for (double f : {5.0, 10.0, 20.0, 40.0}) {
    const double k = load_cell_stiffness_for_mode_hz(p, f, bed);
    EXPECT_NEAR(mode_frequency_hz(with_stiffness(p, k), bed), f, 1e-9 * f) << f << " Hz";
  }
  // The bed load shifts the equilibrium only a little: the stiffness differs from the empty rig's by < 1 %.
  const double k0 = load_cell_stiffness_for_mode_hz(p, 20.0);
  EXPECT_NEAR(load_cell_stiffness_for_mode_hz(p, 20.0, bed), k0, 0.01 * k0);
  // Doubling the target frequency needs about 4x the stiffness (less the gravitational term).
  EXPECT_GT(load_cell_stiffness_for_mode_hz(p, 40.0) / k0, 3.9);
  EXPECT_LT(load_cell_stiffness_for_mode_hz(p, 40.0) / k0, 4.1);
}

TEST(LoadCellStiffnessForMode, AddedInertiaLowersTheModeByTheSquareRootOfTheInertiaRatio) {
  // mode_frequency_hz uses I_locked only; with the stiffness chosen for I_locked + I_b it reports
  // f sqrt((I + I_b) / I) exactly (same K, smaller inertia).
  const RigParams p;
  const BedLoad bed = static_bed_load(p, 1.0, {0.0, 0.0, -0.05});
  const double inertia = frame_inertia_about_pivot(p);
  const double added = 0.25 * inertia;
  const double k = load_cell_stiffness_for_mode_hz(p, 20.0, bed, added);
  EXPECT_NEAR(mode_frequency_hz(with_stiffness(p, k), bed), 20.0 * std::sqrt((inertia + added) / inertia), 1e-8);
}

TEST(LoadCellStiffnessForMode, IgnoresTheGivenStiffnessOrTarget) {
  RigParams a;  // target 20 Hz
  const RigParams b = with_stiffness(a, 1.0e3);
  a.load_cell.target_mode_frequency_hz = 7.0;
  EXPECT_DOUBLE_EQ(load_cell_stiffness_for_mode_hz(a, 15.0), load_cell_stiffness_for_mode_hz(b, 15.0));
}

TEST(LoadCellStiffnessForMode, RejectsBadTargetsAndUnreachableModes) {
  const RigParams p;
  EXPECT_THROW(load_cell_stiffness_for_mode_hz(p, 0.0), std::invalid_argument);
  EXPECT_THROW(load_cell_stiffness_for_mode_hz(p, -5.0), std::invalid_argument);
  EXPECT_THROW(load_cell_stiffness_for_mode_hz(p, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(load_cell_stiffness_for_mode_hz(p, 20.0, {}, -1e-3), std::invalid_argument);
  // A heavy counterweight hanging 0.9 m below the pivot: gravity alone gives K = g m d ~ 440 N m/rad,
  // far above (2 pi 0.01 Hz)^2 I, so no positive spring can bring the mode down to 0.01 Hz.
  RigParams hanging = p;
  hanging.counterweight.body.mass_kg = 50.0;
  hanging.counterweight.body.position_m = {-0.15, -1.04};
  try {
    load_cell_stiffness_for_mode_hz(hanging, 0.01);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0.01 Hz"), std::string::npos) << e.what();
  }
}

// With a rigid bed: the stiffness puts the mode the rig reports with that bed's static load at the
// target; with a preload fraction the counterweight is chosen for the bed first.
TEST(LoadCellStiffnessForLoadedMode, RoundTripsWithTheBedAndItsCounterweight) {
  const RigParams p;
  const double bed_kg = 1.5;
  const Eigen::Vector3d com(0.0, 0.0, -0.03);
  const double k = load_cell_stiffness_for_loaded_mode_hz(p, 10.0, bed_kg, com, std::nullopt);
  EXPECT_DOUBLE_EQ(k, load_cell_stiffness_for_mode_hz(p, 10.0, static_bed_load(p, bed_kg, com)));
  EXPECT_NEAR(mode_frequency_hz(with_stiffness(p, k), static_bed_load(p, bed_kg, com)), 10.0, 1e-9);

  RigParams balanced = p;
  balanced.counterweight.body.mass_kg = choose_counterweight(p, bed_kg, com, 0.5);
  const double k_balanced = load_cell_stiffness_for_loaded_mode_hz(p, 10.0, bed_kg, com, 0.5);
  EXPECT_DOUBLE_EQ(k_balanced,
                   load_cell_stiffness_for_mode_hz(balanced, 10.0, static_bed_load(balanced, bed_kg, com)));
  EXPECT_NEAR(mode_frequency_hz(with_stiffness(balanced, k_balanced), static_bed_load(balanced, bed_kg, com)), 10.0,
              1e-9);
  EXPECT_THROW(load_cell_stiffness_for_loaded_mode_hz(p, 10.0, bed_kg, com, 1.5), std::invalid_argument);
}

}  // namespace
}  // namespace vgdr::rig
