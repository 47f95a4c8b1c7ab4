// Pure laws and derived quantities of the rig against their analytic results.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rig/adc.h"
#include "rig/laws.h"
#include "rig/statics.h"

namespace vgdr::rig {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(RigLaws, RotationLowersPositiveXSide) {
  const Eigen::Vector2d r = rotate_about_y({1.0, 0.0}, 0.1);
  EXPECT_NEAR(r.x(), std::cos(0.1), 1e-15);
  EXPECT_NEAR(r.y(), -std::sin(0.1), 1e-15);
  // Matches Eigen's right-handed rotation about +y.
  const Eigen::Vector3d r3 =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()) * Eigen::Vector3d(0.3, 0.0, -0.2);
  const Eigen::Vector2d r2 = rotate_about_y({0.3, -0.2}, 0.7);
  EXPECT_NEAR(r2.x(), r3.x(), 1e-15);
  EXPECT_NEAR(r2.y(), r3.z(), 1e-15);
}

TEST(RigLaws, MomentOfAWeightOnThePositiveSideIsPositive) {
  // (r x F)_y for r = (0.5, 0, 0.1), F = (0, 0, -2): r_z F_x - r_x F_z = 1.
  EXPECT_DOUBLE_EQ(moment_y({0.5, 0.1}, {0.0, -2.0}), 1.0);
  const Eigen::Vector3d full = Eigen::Vector3d(0.2, 0.0, 0.3).cross(Eigen::Vector3d(1.5, 0.0, -0.7));
  EXPECT_DOUBLE_EQ(moment_y({0.2, 0.3}, {1.5, -0.7}), full.y());
}

TEST(RigLaws, InertiaFormulas) {
  BoxPart b{2.0, 0.3, 0.1, {0.0, 0.0}};
  EXPECT_DOUBLE_EQ(centroidal_inertia_kg_m2(b), 2.0 * (0.09 + 0.01) / 12.0);
  CylinderPart c{3.0, 0.2, {0.0, 0.0}};
  EXPECT_DOUBLE_EQ(centroidal_inertia_kg_m2(c), 0.5 * 3.0 * 0.04);
  EXPECT_DOUBLE_EQ(parallel_axis_kg_m2(0.1, 2.0, {0.3, 0.4}), 0.1 + 2.0 * 0.25);
}

TEST(RigLaws, DrumShellMassMatchesPaperGeometry) {
  DrumParams d;  // 8 in. x 10 in. Plexiglas, 1/4 in. wall and plates
  const DrumMassProperties m = drum_mass_properties(d);
  const double ro = 0.1016;
  const double ri = ro - 0.00635;
  const double tube = 1190.0 * kPi * (ro * ro - ri * ri) * 0.254;
  const double plate = 1190.0 * kPi * ri * ri * 0.00635;
  EXPECT_NEAR(m.mass_kg, tube + 2 * plate, 1e-12);
  EXPECT_NEAR(m.spin_inertia_kg_m2, 0.5 * tube * (ro * ro + ri * ri) + plate * ri * ri, 1e-14);
  EXPECT_NEAR(m.inner_depth_m, 0.254 - 2 * 0.00635, 1e-15);
  EXPECT_NEAR(m.mass_kg, 1.62, 0.01);  // ~1.6 kg of PMMA
}

TEST(RigLaws, GravityMomentIsMinusDerivativeOfPotential) {
  const Eigen::Vector2d s{0.7, 0.4};
  const double g = 9.81;
  for (double th : {-0.3, 0.0, 1e-4, 0.5}) {
    const double h = 1e-6;
    const double dv = (gravity_potential_J(g, s, th + h) - gravity_potential_J(g, s, th - h)) / (2 * h);
    EXPECT_NEAR(gravity_moment_Nm(g, s, th), -dv, 1e-8);
  }
  EXPECT_DOUBLE_EQ(gravity_moment_Nm(g, s, 0.0), g * 0.7);
}

TEST(RigLaws, LoadCellKinematics) {
  const Eigen::Vector2d c{0.4, 0.05};
  const double th = 2e-3;
  const LoadCellKinematics k = load_cell_kinematics(c, th, 0.5);
  EXPECT_NEAR(k.compression_m, 0.4 * std::sin(th) + 0.05 * (1 - std::cos(th)), 1e-18);
  EXPECT_NEAR(k.arm_x_m, 0.4 * std::cos(th) + 0.05 * std::sin(th), 1e-16);
  // compression rate = d(compression)/dtheta * theta'
  const double h = 1e-7;
  const double dd = (load_cell_kinematics(c, th + h, 0).compression_m -
                     load_cell_kinematics(c, th - h, 0).compression_m) / (2 * h);
  EXPECT_NEAR(k.compression_rate_m_s, dd * 0.5, 1e-10);
}

TEST(RigLaws, PiControllerClampsAndStopsWindUp) {
  ControllerParams c;  // Kp 100, Ki 2000, limit 130 V
  PiOutput free = pi_speed_controller(c, 1.0, 0.9, 0.01);
  EXPECT_DOUBLE_EQ(free.voltage_V, 100.0 * 0.1 + 2000.0 * 0.01);
  EXPECT_FALSE(free.limited);
  EXPECT_DOUBLE_EQ(free.integral_rate_rad_s, 0.1);
  PiOutput sat = pi_speed_controller(c, 2.0, 0.0, 0.1);  // command 400 V
  EXPECT_DOUBLE_EQ(sat.voltage_V, 130.0);
  EXPECT_TRUE(sat.limited);
  // Back-calculation: z' = e + (V - V_cmd) / (Ki T_aw) = 2 + (130 - 400) / (2000 * 0.05) < 0.
  EXPECT_NEAR(sat.integral_rate_rad_s, 2.0 - 270.0 / 100.0, 1e-12);
}

TEST(RigLaws, CommutationRippleModulatesTheMotorConstant) {
  MotorParams m;
  m.ripple_relative_amplitude = 0.1;
  m.n_commutator_segments = 12;
  EXPECT_NEAR(motor_constant_with_ripple(m, 0.0), 0.45 * 1.1, 1e-15);
  EXPECT_NEAR(motor_constant_with_ripple(m, kPi / 12.0), 0.45 * 0.9, 1e-15);
}

TEST(RigLaws, LineFrequenciesScaleWithTheDrumSpeed) {
  ImperfectionParams im;
  im.harmonic = 2;
  EXPECT_DOUBLE_EQ(wobble_frequency_hz(im, 15.0), 0.5);  // twice per 4 s revolution
  EXPECT_DOUBLE_EQ(wobble_frequency_hz(im, 0.0), 0.0);
  DriveParams drive;
  drive.gear_ratio = 80.0;
  drive.motor.n_commutator_segments = 24;
  EXPECT_DOUBLE_EQ(commutator_ripple_frequency_hz(drive, 15.0), 480.0);  // rotor at 20 rev/s
  EXPECT_DOUBLE_EQ(commutator_ripple_frequency_hz(drive, 10.0), 320.0);
}

TEST(RigLaws, ImperfectionAtTwiceTheDrumAngle) {
  ImperfectionParams im;
  im.unbalance_kg_m = 1e-3;
  im.harmonic = 2;
  const Eigen::Vector2d d{0.15, 0.14};
  // Static (no spin): moment = mr g cos(psi) about both pivot and drum axis.
  for (double phi : {0.0, 0.3, kPi / 2}) {
    const ImperfectionLoad l = imperfection_load(im, 9.81, 0.0, phi, 0.0, d);
    EXPECT_NEAR(l.moment_about_pivot_Nm, 1e-3 * 9.81 * std::cos(2 * phi), 1e-15);
    EXPECT_NEAR(l.torque_about_drum_axis_Nm, 1e-3 * 9.81 * std::cos(2 * phi), 1e-15);
  }
  // Spinning at phi' = 2 rad/s, psi = 0: centrifugal force mr (2 phi')^2 along +x at the drum
  // centre d: moment d_z F_x.
  const ImperfectionLoad l = imperfection_load(im, 0.0, 0.0, 0.0, 2.0, d);
  EXPECT_NEAR(l.moment_about_pivot_Nm, 0.14 * 1e-3 * 16.0, 1e-15);
}

TEST(RigLaws, BaseExcitationMoment) {
  // Vertical base acceleration a: pseudo-force -m a z_hat -> moment a S_x.
  EXPECT_DOUBLE_EQ(base_excitation_moment_Nm({0.6, 0.2}, {0.0, 2.0}), 1.2);
  EXPECT_DOUBLE_EQ(base_excitation_moment_Nm({0.6, 0.2}, {3.0, 0.0}), -0.6);
  BaseVibrationParams v;
  EXPECT_NEAR(base_vibration_acceleration_m_s2(v, 1.0 / (4 * 180.0)).y(), 0.5, 1e-12);
}

TEST(RigAdc, QuantisesAndFlagsClipping) {
  AdcParams a;  // 16 bits over [0, 22.24] N
  const double lsb = 22.24 / 65535.0;
  EXPECT_DOUBLE_EQ(adc_resolution_N(a), lsb);
  const AdcReading r = adc_convert(a, 10.0);
  EXPECT_EQ(r.counts, static_cast<std::int32_t>(std::nearbyint(10.0 / lsb)));
  EXPECT_LE(std::abs(r.load_N - 10.0), 0.5 * lsb + 1e-15);
  EXPECT_FALSE(r.clipped);
  const AdcReading hi = adc_convert(a, 30.0);
  EXPECT_EQ(hi.counts, 65535);
  EXPECT_TRUE(hi.clipped);
  const AdcReading lo = adc_convert(a, -0.1);
  EXPECT_EQ(lo.counts, 0);
  EXPECT_TRUE(lo.clipped);
}

// ---- derived quantities ----------------------------------------------------------------

TEST(RigStatics, InertiaIsTheSumOfThePartsAboutThePivot) {
  RigParams p;
  const Eigen::Vector2d pv = p.frame.pivot_position_m;
  auto box = [&](const BoxPart& b) {
    return centroidal_inertia_kg_m2(b) + b.mass_kg * (b.position_m - pv).squaredNorm();
  };
  const DrumMassProperties d = drum_mass_properties(p.drum);
  const CylinderPart& cw = p.counterweight.body;
  const CylinderPart& h = p.drive.motor.housing;
  const double expected = box(p.frame.base_plate) + box(p.frame.uprights) + box(p.frame.bearings) +
                          box(p.drive.gearbox) + 0.5 * cw.mass_kg * cw.radius_m * cw.radius_m +
                          cw.mass_kg * (cw.position_m - pv).squaredNorm() + d.spin_inertia_kg_m2 +
                          d.mass_kg * pv.squaredNorm() + 0.5 * h.mass_kg * h.radius_m * h.radius_m +
                          h.mass_kg * (h.position_m - pv).squaredNorm();
  EXPECT_NEAR(frame_inertia_about_pivot(p), expected, 1e-12);
  // The counterweight raises the inertia by m d^2 + m r^2/2.
  RigParams q = p;
  q.counterweight.body.mass_kg += 1.0;
  EXPECT_NEAR(frame_inertia_about_pivot(q) - frame_inertia_about_pivot(p),
              (cw.position_m - pv).squaredNorm() + 0.5 * cw.radius_m * cw.radius_m, 1e-12);
}

TEST(RigStatics, StiffnessFromTargetFrequencyAndBack) {
  RigParams p;  // target 20 Hz
  EXPECT_NEAR(mode_frequency_hz(p), 20.0, 1e-9);
  const LoadCellResolved lc = resolve_load_cell(p);
  // The other direction: frequency from that stiffness.
  RigParams q = p;
  q.load_cell.target_mode_frequency_hz.reset();
  q.load_cell.stiffness_N_m = lc.stiffness_N_m;
  EXPECT_NEAR(mode_frequency_hz(q), 20.0, 1e-9);
  // Analytic linearisation: K = k c_x^2 + c_z F0 - g S_z (contact at pivot height: c_z = 0).
  const FrameMassProperties mp = frame_mass_properties(p);
  const double cx = p.load_cell.contact_position_m.x() - p.frame.pivot_position_m.x();
  const double K = lc.stiffness_N_m * cx * cx - p.gravity_m_s2 * mp.first_moment_kg_m.y();
  EXPECT_NEAR(std::sqrt(K / mp.locked_inertia_kg_m2) / (2 * kPi), 20.0, 20.0 * 1e-5);
  // Doubling k raises the frequency by ~sqrt(2) (less the gravitational softening).
  q.load_cell.stiffness_N_m = 2 * lc.stiffness_N_m;
  const double K2 = 2 * lc.stiffness_N_m * cx * cx - p.gravity_m_s2 * mp.first_moment_kg_m.y();
  EXPECT_NEAR(mode_frequency_hz(q), std::sqrt(K2 / mp.locked_inertia_kg_m2) / (2 * kPi), 1e-3);
  // Damping ratio: c L^2 = 2 zeta sqrt(K I).
  EXPECT_NEAR(lc.damping_N_s_m * cx * cx, 2 * 0.05 * std::sqrt(K * mp.locked_inertia_kg_m2),
              1e-6 * lc.damping_N_s_m * cx * cx);
}

TEST(RigStatics, StaticLoadIsTheMomentBalanceAboutThePivot) {
  RigParams p;
  p.drive.enabled = false;
  const BedLoad bed = static_bed_load(p, 1.5, {0.03, 0.0, -0.04});
  const StaticEquilibrium eq = static_equilibrium(p, bed);
  const double sum = eq.moment_gravity_Nm + eq.moment_bed_Nm + eq.moment_drive_Nm + eq.moment_load_cell_Nm;
  EXPECT_NEAR(sum, 0.0, 1e-12);
  const double cx = p.load_cell.contact_position_m.x() - p.frame.pivot_position_m.x();
  const double arm = cx * std::cos(eq.frame_angle_rad);  // contact at pivot height
  EXPECT_NEAR(eq.load_N, (eq.moment_gravity_Nm + eq.moment_bed_Nm) / arm, 1e-12 * eq.load_N);
  // Bed weight m g at x from the pivot adds m g x / L to first order.
  const double dF = eq.load_N - static_load_N(p);
  EXPECT_NEAR(dF, 1.5 * p.gravity_m_s2 * (0.03 - p.frame.pivot_position_m.x()) / cx, 2e-3 * dF);
}

TEST(RigStatics, DriveReactionOnlyWhenTheMotorIsOffTheFrame) {
  RigParams on;
  on.drive.speed_rpm = 20.0;
  BedLoad bed = static_bed_load(on, 1.5, {0.03, 0.0, -0.04});
  RigParams locked = on;
  locked.drive.enabled = false;
  // Motor on the frame: drive torques are internal, no change in the static reading.
  EXPECT_NEAR(static_load_N(on, bed), static_load_N(locked, bed), 1e-12);
  // Motor on the ground: the steady shaft torque T_s is an external moment, T_s / L on the cell
  // (to first order; the gravitational stiffness changes it by ~0.1 %).
  RigParams off = on;
  off.drive.motor_on_frame = false;
  const double ts = steady_shaft_torque_Nm(off, bed);
  EXPECT_NEAR(ts, off.drum.bearing_friction_Nm_s * 20.0 * 2 * kPi / 60.0 - bed.torque_about_drum_axis_Nm,
              1e-15);
  RigParams off_free = off;  // same rig, no steady shaft torque
  off_free.drum.bearing_friction_Nm_s = 0.0;
  BedLoad bed_no_torque = bed;
  bed_no_torque.torque_about_drum_axis_Nm = 0.0;
  const double cx = on.load_cell.contact_position_m.x() - on.frame.pivot_position_m.x();
  EXPECT_NEAR(static_load_N(off, bed) - static_load_N(off_free, bed_no_torque), ts / cx,
              2e-3 * std::abs(ts / cx));
}

TEST(RigStatics, CounterweightHelperHitsTheTargetFraction) {
  RigParams p;
  for (double f : {0.3, 0.5, 0.7}) {
    const double m = choose_counterweight(p, 1.5, {0.03, 0.0, -0.04}, f);
    RigParams q = p;
    q.counterweight.body.mass_kg = m;
    EXPECT_NEAR(static_load_N(q, static_bed_load(q, 1.5, {0.03, 0.0, -0.04})), f * 22.24, 1e-9);
  }
  EXPECT_THROW(choose_counterweight(p, 1.5, {0.03, 0.0, -0.04}, 1.2), std::invalid_argument);
  // Unreachable (would need a negative mass): a heavy load beyond the pivot lifts the frame.
  EXPECT_THROW(choose_counterweight(p, 10.0, {-0.5, 0.0, 0.0}, 0.5), std::invalid_argument);
}

TEST(RigStatics, DefaultRigSitsInsideTheLoadCellRange) {
  RigParams p;
  const double empty = static_load_N(p);
  const double filled = static_load_N(p, static_bed_load(p, 1.5, {0.03, 0.0, -0.04}));
  EXPECT_GT(empty, 0.1 * 22.24);
  EXPECT_LT(filled, 0.9 * 22.24);
}

}  // namespace
}  // namespace vgdr::rig
