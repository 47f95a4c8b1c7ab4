// The bed <-> rig exchange as pure functions, against hand-computed values.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "coupling/bed_metrics.h"
#include "coupling/cosim.h"
#include "coupling/exchange.h"

namespace vgdr::coupling {
namespace {

TEST(Exchange, MomentYIsTheYComponentOfTheCrossProduct) {
  const Eigen::Vector3d r(0.3, -0.2, 0.1), f(2.0, 5.0, -7.0);
  EXPECT_DOUBLE_EQ(moment_y(r, f), r.cross(f).y());
  // A weight at +x about the origin: M_y = +m g x.
  EXPECT_DOUBLE_EQ(moment_y({0.1, 0, 0}, {0, 0, -9.81}), 0.981);
}

TEST(Exchange, BedLoadMovesMomentsToPivotAndAxisAndScales) {
  std::vector<particles::WallLoad> acc(3);
  // Over 4 steps: wall 0 carries F = (1, 0, -8) N with M0 = (0, 0.4, 0) per step; wall 2 adds
  // F = (0, 0, -2) N, M0 = (0, 0.1, 0). Wall 1 is not a drum wall and must be ignored.
  acc[0].force_N = 4.0 * Eigen::Vector3d(1, 0, -8);
  acc[0].moment_origin_N_m = 4.0 * Eigen::Vector3d(0, 0.4, 0);
  acc[1].force_N = Eigen::Vector3d(100, 100, 100);
  acc[2].force_N = 4.0 * Eigen::Vector3d(0, 0, -2);
  acc[2].moment_origin_N_m = 4.0 * Eigen::Vector3d(0, 0.1, 0);
  const Eigen::Vector3d pivot(-0.15, 0, -0.14), centre(0.001, 0, 0.0);
  const double scale = 25.4;
  const rig::BedLoad b = bed_load_from_wall_loads(acc, {0, 2}, {}, 3, 4, pivot, centre, scale, 0.5);
  const Eigen::Vector3d f(1, 0, -10);
  const double m0 = 0.5;
  EXPECT_NEAR(b.force_N.x(), scale * 1.0, 1e-12);
  EXPECT_NEAR(b.force_N.z(), scale * -10.0, 1e-12);
  EXPECT_NEAR(b.moment_about_pivot_Nm, scale * (m0 - pivot.cross(f).y()), 1e-12);
  EXPECT_NEAR(b.torque_about_drum_axis_Nm, scale * (m0 - centre.cross(f).y()), 1e-12);
  EXPECT_NEAR(b.bed_mass_kg, scale * 0.5, 1e-12);
}

// end_walls = "fixed": the end caps are fixed to the frame. Their friction acts on the rig as a whole
// (force and moment about the pivot) but does not turn the drum: the torque about the drum axis, which
// enters the drum's spin equation, is the mantle's alone. Hand-computed over 2 steps:
//   mantle (drum wall 0): F = (0, 0, -8) N, M0 = (0, 0.4, 0) N m per step;
//   front cap (frame wall 1): a friction force F = (2, 0, 0) N at q = (0, -0.005, -0.03) m, so
//     M0_y = q_z F_x - q_x F_z = -0.03 * 2 = -0.06 N m; its moment about the drum centre c would be
//     (q_z - c_z) F_x = -0.0305 * 2 = -0.061 N m, about the pivot p (q_z - p_z) F_x = 0.11 * 2 = 0.22 N m;
//   back cap (frame wall 2): the mirror image in y (same force, same y-moment).
// Pivot p = (-0.15, 0, -0.14) m, drum centre c = (0.001, 0, 0.0005) m, axial scale 3.
TEST(Exchange, FixedEndWallsFrictionTorqueActsOnTheFrameNotOnTheDrumSpin) {
  std::vector<particles::WallLoad> acc(3);
  acc[0].force_N = 2.0 * Eigen::Vector3d(0, 0, -8);
  acc[0].moment_origin_N_m = 2.0 * Eigen::Vector3d(0, 0.4, 0);
  const Eigen::Vector3d q_front(0, -0.005, -0.03), q_back(0, 0.005, -0.03), f_cap(2, 0, 0);
  acc[1].force_N = 2.0 * f_cap;
  acc[1].moment_origin_N_m = 2.0 * q_front.cross(f_cap);
  acc[2].force_N = 2.0 * f_cap;
  acc[2].moment_origin_N_m = 2.0 * q_back.cross(f_cap);
  ASSERT_NEAR(acc[1].moment_origin_N_m.y(), 2.0 * -0.06, 1e-15);
  const Eigen::Vector3d pivot(-0.15, 0, -0.14), centre(0.001, 0, 0.0005);
  const double scale = 3.0;
  // Mantle alone: M_c = 0.4 - (c_z F_x - c_x F_z) = 0.4 - (0 - 0.001 * -8) = 0.392 N m;
  //               M_p = 0.4 - (p_z F_x - p_x F_z) = 0.4 - (0 - (-0.15)(-8)) = 1.6 N m.
  // Caps: F = 2 x (2, 0, 0) N, M_p = 2 x 0.22 = 0.44 N m.
  const rig::BedLoad fixed = bed_load_from_wall_loads(acc, {0}, {1, 2}, 3, 2, pivot, centre, scale, 0.5);
  EXPECT_NEAR(fixed.force_N.x(), scale * 4.0, 1e-12);
  EXPECT_NEAR(fixed.force_N.z(), scale * -8.0, 1e-12);
  EXPECT_NEAR(fixed.moment_about_pivot_Nm, scale * (1.6 + 0.44), 1e-12);
  EXPECT_NEAR(fixed.torque_about_drum_axis_Nm, scale * 0.392, 1e-12);
  // The same caps turning with the drum (end_walls = "rotating"): their friction torque about the
  // drum axis, 2 x -0.061 N m, brakes the drum; the rig as a whole sees the same load.
  const rig::BedLoad rotating = bed_load_from_wall_loads(acc, {0, 1, 2}, {}, 3, 2, pivot, centre, scale, 0.5);
  EXPECT_NEAR(rotating.torque_about_drum_axis_Nm, scale * (0.392 - 0.122), 1e-12);
  EXPECT_NEAR(rotating.moment_about_pivot_Nm, fixed.moment_about_pivot_Nm, 1e-12);
  EXPECT_EQ(rotating.force_N, fixed.force_N);
  // An id outside the wall set is refused in either group.
  EXPECT_THROW(bed_load_from_wall_loads(acc, {0}, {3}, 3, 2, pivot, centre, scale, 0.5), std::logic_error);
}

// The engine sizes its accumulators only up to the highest wall id that has had a contact: a wall
// of the set beyond them (never touched) carries no load; a wall id outside the set is a broken
// invariant of the caller.
TEST(Exchange, BedLoadCountsUntouchedWallsAsZeroAndRefusesIdsOutsideTheWallSet) {
  std::vector<particles::WallLoad> acc(1);
  acc[0].force_N = Eigen::Vector3d(0, 0, -3);
  const Eigen::Vector3d pivot(-0.15, 0, -0.14), centre(0, 0, 0);
  const rig::BedLoad b = bed_load_from_wall_loads(acc, {0, 1, 2}, {}, 3, 1, pivot, centre, 1.0, 0.1);
  EXPECT_EQ(b.force_N, Eigen::Vector3d(0, 0, -3));
  try {
    bed_load_from_wall_loads(acc, {0, 3}, {}, 3, 1, pivot, centre, 1.0, 0.1);
    FAIL() << "expected a std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("wall id 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3 walls"), std::string::npos) << e.what();
  }
  EXPECT_THROW(bed_load_from_wall_loads(std::vector<particles::WallLoad>(4), {0}, {}, 3, 1, pivot, centre, 1.0, 0.1),
               std::logic_error);
}

// The load is a mean over the interval's steps: over no steps it has no value (returning zero would
// hand the rig a weightless bed), so zero steps is a broken invariant of the caller.
TEST(Exchange, BedLoadRefusesAMeanOverZeroSteps) {
  std::vector<particles::WallLoad> acc(1);
  acc[0].force_N = Eigen::Vector3d(0, 0, -3);
  try {
    bed_load_from_wall_loads(acc, {0}, {}, 1, 0, Eigen::Vector3d(-0.15, 0, -0.14), Eigen::Vector3d::Zero(), 1.0, 0.1);
    FAIL() << "expected a std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("0 steps"), std::string::npos) << e.what();
  }
}

TEST(Exchange, DrumWallMotionExtrapolatesAtConstantRates) {
  rig::DrumPose pose;
  pose.frame_angle_rad = 1e-4;
  pose.drum_angle_rad = 0.3;
  pose.rotation = Eigen::AngleAxisd(0.3 + 1e-4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pose.angular_velocity_rad_s = Eigen::Vector3d(0, 1.5, 0);
  pose.drum_centre_m = Eigen::Vector3d(1e-5, 0, -2e-5);
  pose.centre_velocity_m_s = Eigen::Vector3d(1e-3, 0, 2e-3);
  const auto m = drum_wall_motion(pose, 0.01);
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(0.3 + 1e-4 + 0.015, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_LT((m.rotation - expected).norm(), 1e-14);
  EXPECT_LT((m.translation_m - Eigen::Vector3d(2e-5, 0, 0)).norm(), 1e-15);
  // Wall velocity at a point on the shell: v_c + w x (p - c).
  const Eigen::Vector3d p = m.translation_m + Eigen::Vector3d(0.045, 0, 0);
  EXPECT_LT((m.velocity_at(p) - (pose.centre_velocity_m_s + Eigen::Vector3d(0, 1.5, 0).cross(p - m.translation_m))).norm(),
            1e-15);
  // Frame-fixed walls turn with the frame only.
  pose.frame_omega_rad_s = 0.02;
  const auto mf = frame_wall_motion(pose, 0.01);
  const Eigen::Matrix3d ef = Eigen::AngleAxisd(1e-4 + 2e-4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_LT((mf.rotation - ef).norm(), 1e-15);
}

TEST(Exchange, BedMustFitTheRig) {
  rig::RigParams rig;  // the paper's rig: 8 in. outer diameter, 1/4 in. wall, 10 in. depth
  const double r_in = 0.5 * rig.drum.outer_diameter_m - rig.drum.wall_thickness_m;
  const double l_in = rig.drum.depth_m - 2 * rig.drum.end_plate_thickness_m;
  // The paper's 9 cm DEM drum does not fit the 8 in. rig: refused, naming the radii.
  try {
    match_bed_to_rig(0.045, 0.01, false, rig);
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit"), std::string::npos) << e.what();
  }
  // A closed drum of the rig's radius but another length: refused.
  EXPECT_THROW(match_bed_to_rig(r_in, 0.01, false, rig), std::invalid_argument);
  // A periodic 1 cm slice of the rig's drum: scaled by the length ratio.
  const auto m = match_bed_to_rig(r_in, 0.01, true, rig);
  EXPECT_NEAR(m.axial_scale, l_in / 0.01, 1e-12);
  // A closed drum of exactly the rig's size: no scaling.
  EXPECT_NEAR(match_bed_to_rig(r_in, l_in, false, rig).axial_scale, 1.0, 0.0);
  // A periodic slice as long as the rig's drum (within the tolerance): scale 1 (to rounding).
  EXPECT_NEAR(match_bed_to_rig(r_in, l_in * (1.0 + 0.5e-3), true, rig).axial_scale, 1.0, 1e-3);
  // A periodic slice longer than the rig's drum would scale the wrench down: refused, naming both
  // lengths and the scale it would have.
  try {
    match_bed_to_rig(r_in, 0.3, true, rig);
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("longer than the rig's drum"), std::string::npos) << m;
    EXPECT_NE(m.find("drum.length_m = 0.3 m"), std::string::npos) << m;
    EXPECT_NE(m.find("inner length 0.2413 m"), std::string::npos) << m;  // 10 in. - 2 x 1/4 in.
    EXPECT_NE(m.find("would be 0.804333 < 1"), std::string::npos) << m;
  }
}

TEST(Exchange, CouplingIntervalMustBeWholeDemStepsAndMatchTheSampleGrid) {
  EXPECT_NO_THROW(validate(CouplingParams{5e-4}, 1e-5, 2000.0));
  EXPECT_NO_THROW(validate(CouplingParams{2.5e-4}, 1.25e-5, 2000.0));
  EXPECT_NO_THROW(validate(CouplingParams{2e-3}, 1e-5, 2000.0));  // 4 samples per interval
  EXPECT_THROW(validate(CouplingParams{5.5e-4}, 1e-4, 2000.0), std::invalid_argument);
  EXPECT_THROW(validate(CouplingParams{3e-4}, 1e-5, 2000.0), std::invalid_argument);
  try {
    validate(CouplingParams{-1.0}, 1e-5, 2000.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("coupling.interval_s"), std::string::npos);
  }
  // Numbers are printed in full (not std::to_string's six decimals: 1.25e-5 -> "0.000013").
  try {
    validate(CouplingParams{1.25e-5}, 1e-5, 2000.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("coupling.interval_s = 1.25e-05 s"), std::string::npos) << m;
    EXPECT_NE(m.find("dem.timestep_s = 1e-05 s"), std::string::npos) << m;
  }
  try {
    validate(CouplingParams{3e-4}, 1e-5, 2000.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1/sample_rate_hz = 0.0005 s"), std::string::npos) << e.what();
  }
}

TEST(BedMetrics, OccupiedAreaCountsCells) {
  // Four points in two distinct 1 mm cells, and one far away: 3 cells.
  const std::vector<double> x{0.0001, 0.0002, 0.0015, 0.0101, 0.0001};
  const std::vector<double> z{0.0001, 0.0003, 0.0001, 0.0101, 0.0004};
  EXPECT_NEAR(occupied_area_m2(x, z, 1e-3), 3e-6, 1e-18);
  EXPECT_THROW(occupied_area_m2(x, z, 0.0), std::invalid_argument);
}

TEST(BedMetrics, ComAngleIsMeasuredFromTheDownwardVertical) {
  EXPECT_NEAR(bed_com_angle_deg(0.0, -0.02), 0.0, 1e-12);
  EXPECT_NEAR(bed_com_angle_deg(0.02, -0.02), 45.0, 1e-12);
  EXPECT_NEAR(bed_com_angle_deg(-0.02, -0.02), 45.0, 1e-12);  // either sense of rotation
  EXPECT_NEAR(bed_com_angle_deg(0.02, 0.0), 90.0, 1e-12);
}

TEST(BedMetrics, TruthStatisticsCountAvalanchesAsComAngleDrops) {
  // The COM at radius 2 cm swings between 30 deg and 34 deg (drops of 4 deg) twice per second for
  // 10 s, plus a 0.5 deg ripple at 7 Hz that must not count; the moment of inertia alternates
  // between 1 and 3 (SD 1).
  const double fs = 2000.0, r = 0.02;
  const std::size_t n = 20000;
  std::vector<double> x(n), z(n), inertia(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / fs;
    const double phase = std::fmod(2.0 * t + 0.5, 1.0);  // 20 complete cycles
    const double saw = phase < 0.9 ? phase / 0.9 : (1.0 - phase) / 0.1;
    const double deg = 30.0 + 4.0 * saw + 0.25 * std::sin(2.0 * std::numbers::pi * 7.0 * t);
    x[i] = r * std::sin(deg * std::numbers::pi / 180.0);
    z[i] = -r * std::cos(deg * std::numbers::pi / 180.0);
    inertia[i] = i % 2 == 0 ? 1.0 : 3.0;
  }
  const TruthStatistics t = truth_statistics(x, z, inertia, fs);
  EXPECT_EQ(t.avalanches, 20u);
  EXPECT_NEAR(t.avalanche_mean_drop_deg, 4.0, 0.6);
  EXPECT_NEAR(t.avalanche_rate_hz, 2.0, 1e-9);
  EXPECT_NEAR(t.com_angle_mean_deg, 32.0, 0.05);
  EXPECT_NEAR(t.moment_of_inertia_mean_kg_m2, 2.0, 1e-12);
  EXPECT_NEAR(t.moment_of_inertia_sd_kg_m2, 1.0, 1e-12);
  TruthStatisticsOptions big;
  big.avalanche_drop_deg = 5.0;  // larger than every drop
  EXPECT_EQ(truth_statistics(x, z, inertia, fs, big).avalanches, 0u);
  EXPECT_THROW(truth_statistics(x, z, std::vector<double>(3), fs), std::invalid_argument);
}

// Two point masses about the drum axis (y), their kinetic energy from their velocities: turning rigidly
// with the drum the ratio is 1; with the outer one held still (a bed slipping on the wall) it is the
// inner one's share of I; with the outer one moving faster than the wall (a flowing layer) it is > 1.
TEST(BedMetrics, KineticEnergyOverSolidBodyIsOneForARigidBedAndBelowOneWhenItLagsTheWall) {
  const double m1 = 0.2, r1 = 0.03, m2 = 0.1, r2 = 0.08;  // kg, m
  const double inertia = m1 * r1 * r1 + m2 * r2 * r2;
  const auto ratio_with_speeds = [&](double omega, double v1, double v2) {
    std::vector<double> ke, I, w;
    for (int k = 0; k < 50; ++k) {
      const double om = omega * (1.0 + 0.05 * std::sin(0.3 * k));  // drum speed ripple
      ke.push_back(0.5 * m1 * (v1 * om * r1) * (v1 * om * r1) + 0.5 * m2 * (v2 * om * r2) * (v2 * om * r2));
      I.push_back(inertia);
      w.push_back(om);
    }
    return kinetic_energy_over_solid_body(ke, I, w);
  };
  EXPECT_NEAR(ratio_with_speeds(1.047, 1.0, 1.0), 1.0, 1e-12);
  EXPECT_NEAR(ratio_with_speeds(1.047, 1.0, 0.0), m1 * r1 * r1 / inertia, 1e-12);
  EXPECT_GT(ratio_with_speeds(1.047, 1.0, 1.5), 1.0);
  EXPECT_TRUE(std::isnan(ratio_with_speeds(0.0, 1.0, 1.0)));
  EXPECT_THROW(kinetic_energy_over_solid_body(std::vector<double>(2), std::vector<double>(3), std::vector<double>(2)),
               std::invalid_argument);
}

// Particles on a ring about a drum axis at (0.01, *, -0.02) m that moves at (0.3, 0, -0.1) m/s. Turning
// rigidly about it at omega, their mean angular velocity is omega; held still (relative to the axis),
// 0; particles touching another wall, or a second contact of the same particle, do not count.
TEST(BedMetrics, WallLayerMotionIsTheDrumSpeedWhenCarriedAndZeroWhenHeld) {
  const Eigen::Vector3d axis(0.01, 0.0, -0.02), axis_v(0.3, 0.0, -0.1);
  const double radius = 0.1, omega = 1.3;
  particles::ParticleState p;
  std::vector<particles::WallTouch> touches;
  for (int k = 0; k < 8; ++k) {
    const double a = 0.4 * k;
    const Eigen::Vector3d r(radius * std::sin(a), 0.002 * k, -radius * std::cos(a));
    // Rigid rotation about +y: v = omega y x r = omega (r_z, 0, -r_x).
    const Eigen::Vector3d v = axis_v + omega * Eigen::Vector3d(r.z(), 0.0, -r.x());
    p.add(axis + r, 1e-3, 2500.0, v);
    touches.push_back({static_cast<std::uint32_t>(k), 0u, k % 2 == 0});
  }
  touches.push_back({3u, 0u, false});  // a second contact of particle 3 with the mantle
  // A still particle that touches only wall 1 (an end cap).
  p.add(axis + Eigen::Vector3d(0.0, 0.0, -radius), 1e-3, 2500.0, axis_v);
  touches.push_back({8u, 1u, true});
  const WallLayerMotion carried = wall_layer_motion(p, touches, 0, axis, axis_v);
  EXPECT_EQ(carried.particles, 8u);
  EXPECT_NEAR(carried.mean_angular_velocity_rad_s, omega, 1e-12);
  EXPECT_NEAR(carried.sliding_fraction, 4.0 / 9.0, 1e-12);  // 4 of the 9 mantle contacts slide
  const WallLayerMotion cap = wall_layer_motion(p, touches, 1, axis, axis_v);
  EXPECT_EQ(cap.particles, 1u);
  EXPECT_NEAR(cap.mean_angular_velocity_rad_s, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(cap.sliding_fraction, 1.0);
  // Half the layer held still: half the speed.
  for (std::uint32_t i = 0; i < 4; ++i) {
    p.vx[i] = axis_v.x();
    p.vz[i] = axis_v.z();
  }
  EXPECT_NEAR(wall_layer_motion(p, touches, 0, axis, axis_v).mean_angular_velocity_rad_s, 0.5 * omega, 1e-12);
  const WallLayerMotion none = wall_layer_motion(p, touches, 2, axis, axis_v);
  EXPECT_EQ(none.particles, 0u);
  EXPECT_EQ(none.mean_angular_velocity_rad_s, 0.0);
  EXPECT_EQ(none.sliding_fraction, 0.0);
}

TEST(BedMetrics, WallLayerSpeedOverDrumIsTheRatioOfTheMeans) {
  const std::vector<double> drum{1.0, 1.1, 0.9, 1.0}, layer{0.5, 0.4, 0.6, 0.5};
  EXPECT_NEAR(wall_layer_speed_over_drum(layer, drum), 0.5, 1e-12);
  EXPECT_NEAR(wall_layer_speed_over_drum(drum, drum), 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(wall_layer_speed_over_drum(layer, std::vector<double>(4, 0.0))));
  EXPECT_THROW(wall_layer_speed_over_drum(layer, std::vector<double>(3, 1.0)), std::invalid_argument);
  EXPECT_THROW(wall_layer_speed_over_drum(std::vector<double>{}, std::vector<double>{}), std::invalid_argument);
}

}  // namespace
}  // namespace vgdr::coupling
