// RigModel (CVODE-integrated) against analytic results: free vibration, statics, motor speed
// control and ripple, energy, tolerance convergence, parameter validation, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "rig/rig_model.h"
#include "rig/statics.h"

namespace vgdr::rig {
namespace {

constexpr double kPi = std::numbers::pi;

// All time-dependent sources and noise off.
RigParams quiet_params() {
  RigParams p;
  p.imperfection.enabled = false;
  p.base_vibration.enabled = false;
  p.floor_noise.enabled = false;
  p.load_cell.noise_sigma_N = 0.0;
  p.drive.motor.ripple_relative_amplitude = 0.0;
  p.integrator.rtol = p.integrator.atol = 1e-10;
  p.integrator.drive_rtol = p.integrator.drive_atol = 1e-10;
  return p;
}

double lever_arm(const RigParams& p) {
  return p.load_cell.contact_position_m.x() - p.frame.pivot_position_m.x();
}

// Tilts the frame by d_theta with rotor and drum angles held (motor off the frame: the shaft
// twist alpha/N - theta - phi changes with it).
void perturb_frame_angle(RigModel& m, double d_theta) {
  RigState s = m.checkpoint();
  s.ode.frame_angle_rad += d_theta;
  if (!m.params().drive.motor_on_frame) s.ode.shaft_twist_rad -= d_theta;
  m.restore(s);
}

// Single-bin DFT amplitude of x at frequency f (Hz): 2 |sum x_n e^{-i 2 pi f t_n}| / N.
double dft_amplitude(const std::vector<double>& x, double fs, double f) {
  std::complex<double> acc = 0.0;
  for (std::size_t n = 0; n < x.size(); ++n)
    acc += x[n] * std::exp(std::complex<double>(0.0, -2.0 * kPi * f * static_cast<double>(n) / fs));
  return 2.0 * std::abs(acc) / static_cast<double>(x.size());
}

std::vector<double> demeaned(const std::vector<RigSample>& s, double RigSample::*field,
                             std::size_t from = 0) {
  std::vector<double> x;
  double mean = 0.0;
  for (std::size_t i = from; i < s.size(); ++i) mean += s[i].*field;
  mean /= static_cast<double>(s.size() - from);
  for (std::size_t i = from; i < s.size(); ++i) x.push_back(s[i].*field - mean);
  return x;
}

// ---- free vibration ---------------------------------------------------------------------

class FreeVibration : public ::testing::TestWithParam<bool> {};  // param: motor on frame

TEST_P(FreeVibration, FrequencyAndLogDecrementMatchTheLinearisedFrame) {
  RigParams p = quiet_params();
  p.drive.enabled = false;  // drive train locked to the frame: one degree of freedom
  p.drive.motor_on_frame = GetParam();
  const StaticEquilibrium eq = static_equilibrium(p);
  // Damping ratio of the load cell; off the frame the shaft damper c_s also acts on theta (the
  // twist follows -theta with the drive locked): zeta = (c L^2 + c_s) / (2 sqrt(K I)).
  const double K = eq.stiffness_about_pivot_Nm_rad;
  const double I = frame_inertia_about_pivot(p);
  const double L = lever_arm(p);
  const double c_theta = resolve_load_cell(p).damping_N_s_m * L * L +
                         (p.drive.motor_on_frame ? 0.0 : p.drive.shaft.damping_Nm_s);
  const double zeta = c_theta / (2.0 * std::sqrt(K * I));
  if (p.drive.motor_on_frame) {
    EXPECT_NEAR(zeta, p.load_cell.damping_ratio, 1e-6);
  }
  const double fn = mode_frequency_hz(p);  // sqrt(K / I), K incl. gravity (and shaft off frame)
  RigModel m(p, 1);
  perturb_frame_angle(m, 2e-5);
  std::vector<RigSample> s;
  m.advance_to(1.0, s);

  std::vector<double> crossings;  // upward zero crossings of theta - theta_eq
  std::vector<double> peaks;
  for (std::size_t i = 1; i + 1 < s.size(); ++i) {
    const double a = s[i].frame_angle_rad - eq.frame_angle_rad;
    const double b = s[i + 1].frame_angle_rad - eq.frame_angle_rad;
    if (a < 0.0 && b >= 0.0) crossings.push_back(s[i].time_s + (s[i + 1].time_s - s[i].time_s) * (-a) / (b - a));
    const double prev = s[i - 1].frame_angle_rad - eq.frame_angle_rad;
    if (a > prev && a >= b && a > 0.0) {  // parabolic peak interpolation
      const double curv = prev - 2 * a + b;
      peaks.push_back(a - 0.125 * (prev - b) * (prev - b) / curv);
    }
  }
  ASSERT_GE(crossings.size(), 15u);
  const double period = (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  const double fd_expected = fn * std::sqrt(1.0 - zeta * zeta);
  EXPECT_NEAR(1.0 / period, fd_expected, 0.005 * fd_expected);
  EXPECT_NEAR(fn, p.drive.motor_on_frame ? 20.0 : mode_frequency_hz(p), 1e-6);

  ASSERT_GE(peaks.size(), 10u);
  const std::size_t n = 10;
  const double log_dec = std::log(peaks[0] / peaks[n]) / static_cast<double>(n);
  const double expected = 2 * kPi * zeta / std::sqrt(1 - zeta * zeta);
  EXPECT_NEAR(log_dec, expected, 0.01 * expected);
}

INSTANTIATE_TEST_SUITE_P(MotorPlacement, FreeVibration, ::testing::Values(true, false));

TEST(RigModel, FrameModeWithRunningDriveIsNearTheLockedMode) {
  // With the drive running, the drum spin inertia (2 % of I) partly decouples above the shaft
  // mode: the frame mode stays within 1.5 % of the locked-drive value (docs/rig-model.md).
  RigParams p = quiet_params();
  RigModel m(p, 1);
  const double theta_eq = m.ode_state().frame_angle_rad;
  perturb_frame_angle(m, 2e-5);
  std::vector<RigSample> s;
  m.advance_to(0.6, s);
  std::vector<double> crossings;
  for (std::size_t i = 0; i + 1 < s.size(); ++i) {
    const double a = s[i].frame_angle_rad - theta_eq;
    const double b = s[i + 1].frame_angle_rad - theta_eq;
    if (a < 0.0 && b >= 0.0) crossings.push_back(s[i].time_s + 5e-4 * (-a) / (b - a));
  }
  ASSERT_GE(crossings.size(), 8u);
  const double f = (crossings.size() - 1) / (crossings.back() - crossings.front());
  EXPECT_NEAR(f, 20.0 * std::sqrt(1 - 0.05 * 0.05), 0.015 * 20.0);
}

// ---- statics ------------------------------------------------------------------------------

TEST(RigModel, SteadyReadingIsTheMomentBalanceAndStepsByDeltaMOverL) {
  RigParams p = quiet_params();
  p.drive.enabled = false;
  p.load_cell.damping_ratio = 0.5;  // settles in < 0.2 s
  BedLoad a = static_bed_load(p, 1.2, {0.02, 0.0, -0.05});
  RigModel m(p, 3, a);
  std::vector<RigSample> s;
  m.advance_to(0.2, s);
  const double fa = static_load_N(p, a);
  EXPECT_NEAR(s.back().load_true_N, fa, 1e-9 * fa);

  BedLoad b = a;
  const double dM = 0.2;  // N m
  b.moment_about_pivot_Nm += dM;
  m.set_bed_load(b);
  m.advance_to(1.5, s);
  const double fb = static_load_N(p, b);
  EXPECT_NEAR(s.back().load_true_N, fb, 1e-9 * fb);
  const double L = lever_arm(p);
  const double step = s.back().load_true_N - fa;
  EXPECT_NEAR(step, dM / L, 2e-3 * dM / L);  // first order; gravity stiffness is 0.1 %
  const StaticEquilibrium eq = static_equilibrium(p, a);
  const double k = resolve_load_cell(p).stiffness_N_m;
  EXPECT_NEAR(step, dM / L * k * L * L / eq.stiffness_about_pivot_Nm_rad, 2e-5 * dM / L);
}

TEST(RigModel, EverySampleSatisfiesTheMomentBalance) {
  RigParams p;  // all sources on
  const double inertia = frame_inertia_about_pivot(p);
  for (bool on_frame : {true, false}) {
    p.drive.motor_on_frame = on_frame;
    const double i_frame = frame_inertia_about_pivot(p);
    RigModel m(p, 5);
    std::vector<RigSample> s;
    m.advance_to(0.1, s);
    for (const RigSample& x : s) {
      const double sum = x.moment_gravity_Nm + x.moment_bed_Nm + x.moment_drive_Nm +
                         x.moment_load_cell_Nm + x.moment_base_Nm + x.moment_imperfection_Nm;
      EXPECT_NEAR(i_frame * x.frame_alpha_rad_s2, sum, 1e-12 * std::abs(x.moment_gravity_Nm));
    }
  }
  EXPECT_GT(inertia, 0.0);
}

// ---- motor ----------------------------------------------------------------------------------

class MotorSpeed : public ::testing::TestWithParam<double> {};

TEST_P(MotorSpeed, ReachesTheSetSpeedFromRestWithNoSteadyStateError) {
  const double rpm = GetParam();
  RigParams p;  // imperfection on (loads the drive), vibration/noise off for speed
  p.base_vibration.enabled = false;
  p.floor_noise.enabled = false;
  p.drive.speed_rpm = rpm;
  RigModel m(p, 7);
  RigState st = m.checkpoint();  // start from rest
  st.ode.rotor_omega_rad_s = st.ode.drum_omega_rad_s = st.ode.motor_current_A = 0.0;
  st.ode.speed_error_integral_rad = st.ode.shaft_twist_rad = st.ode.rotor_angle_rad = 0.0;
  m.restore(st);
  const double omega = rpm * 2 * kPi / 60.0;
  const double settle = 2.0;
  const double window = 60.0 / (2.0 * rpm);  // one period of the 2x imperfection torque
  std::vector<RigSample> s;
  m.advance_to(settle + window, s);
  double mean = 0.0;
  int n = 0;
  double vmax = 0.0;
  for (const RigSample& x : s) {
    if (x.time_s < settle) continue;
    mean += x.drum_omega_rad_s;
    ++n;
    vmax = std::max(vmax, std::abs(x.motor_voltage_V));
  }
  mean /= n;
  EXPECT_NEAR(mean, omega, 1e-4 * omega) << rpm << " rpm";
  EXPECT_LT(vmax, 130.0);  // controller out of saturation in steady state
}

INSTANTIATE_TEST_SUITE_P(PaperSpeeds, MotorSpeed, ::testing::Values(5.0, 10.0, 15.0, 20.0, 30.0));

TEST(RigModel, CommutationRippleAppearsAtSegmentsTimesMotorFrequency) {
  RigParams p = quiet_params();
  p.drive.motor.ripple_relative_amplitude = 0.02;
  p.drive.speed_rpm = 15.0;
  RigModel m(p, 1);
  std::vector<RigSample> s;
  m.advance_to(1.25, s);
  const std::size_t from = 500;  // last 1 s
  const double fs = p.adc.sample_rate_hz;
  const MotorParams& mo = p.drive.motor;
  const double n_gear = p.drive.gear_ratio;
  const double omega_r = n_gear * 15.0 * 2 * kPi / 60.0;
  const double fc = mo.n_commutator_segments * omega_r / (2 * kPi);  // 480 Hz
  double i_mean = 0.0;
  for (std::size_t i = from; i < s.size(); ++i) i_mean += s[i].motor_current_A;
  i_mean /= static_cast<double>(s.size() - from);

  // Linearised rotor + armature + PI response to the ripple of K (torque and EMF).
  using C = std::complex<double>;
  const double W = 2 * kPi * fc;
  const double a = mo.ripple_relative_amplitude;
  const double K = mo.torque_constant_Nm_A;
  const C Z(mo.armature_resistance_ohm, W * mo.armature_inductance_H);
  const C G = (p.drive.controller.proportional_V_s_rad +
               p.drive.controller.integral_V_rad / C(0.0, W)) / n_gear;
  const C lhs = C(mo.viscous_loss_Nm_s, W * mo.rotor_inertia_kg_m2) + K * (G + K) / Z;
  const double expected = std::abs((a * K * i_mean - a * K * K * omega_r / Z) / lhs);

  const std::vector<double> wr = demeaned(s, &RigSample::motor_omega_rad_s, from);
  EXPECT_NEAR(dft_amplitude(wr, fs, fc), expected, 0.03 * expected);
  const std::vector<double> wd = demeaned(s, &RigSample::drum_omega_rad_s, from);
  const double at = dft_amplitude(wd, fs, fc);
  EXPECT_GT(at, 1e-9);
  EXPECT_GT(at, 30.0 * dft_amplitude(wd, fs, 0.9 * fc));
  EXPECT_GT(at, 30.0 * dft_amplitude(wd, fs, 1.1 * fc));
}

// ---- energy ---------------------------------------------------------------------------------

class Energy : public ::testing::TestWithParam<bool> {};  // param: drive coasting (else locked)

TEST_P(Energy, DampedFreeMotionNeverGainsEnergy) {
  RigParams p = quiet_params();
  p.drive.motor.ripple_relative_amplitude = 0.02;  // lossless conversion: must not add energy
  if (GetParam()) {
    p.drive.controller.enabled = false;  // armature short-circuited, drum coasting from 15 rpm
  } else {
    p.drive.enabled = false;
  }
  BedLoad bed;
  bed.moment_about_pivot_Nm = 0.3;
  RigModel m(p, 1, bed);
  perturb_frame_angle(m, 3e-5);
  std::vector<RigSample> s;
  double e_prev = m.stored_energy_J();
  const double e0 = e_prev;
  int increases = 0;
  double worst = 0.0;
  for (int k = 1; k <= 2000; ++k) {
    m.advance_to(k * 5e-4, s);
    const double e = m.stored_energy_J();
    worst = std::max(worst, e - e_prev);
    if (e > e_prev + 1e-11) ++increases;
    e_prev = e;
  }
  EXPECT_EQ(increases, 0) << "largest increase " << worst << " J";
  EXPECT_LT(e_prev, e0);
}

INSTANTIATE_TEST_SUITE_P(DriveStates, Energy, ::testing::Values(false, true));

// ---- tolerance convergence --------------------------------------------------------------

std::vector<RigSample> held_run(RigParams p, double tol, double duration_s) {
  p.integrator.rtol = p.integrator.atol = tol;
  p.integrator.drive_rtol = p.integrator.drive_atol = tol;
  RigModel m(p, 11);
  std::vector<RigSample> s;
  const int holds = static_cast<int>(std::lround(duration_s / 5e-4));
  for (int k = 1; k <= holds; ++k) {
    BedLoad b;
    b.moment_about_pivot_Nm = 0.05 * std::sin(0.004 * k);
    b.torque_about_drum_axis_Nm = 0.01 * std::cos(0.003 * k);
    m.set_bed_load(b);
    m.advance_to(k * 5e-4, s);
  }
  return s;
}

TEST(RigModel, AnswerConvergesAsToleranceTightens) {
  const RigParams p;  // every source on, input re-held every 0.5 ms
  const std::vector<RigSample> ref = held_run(p, 1e-11, 0.25);
  double previous = 1e300;
  for (double tol : {1e-4, 1e-6, 1e-8}) {
    const std::vector<RigSample> s = held_run(p, tol, 0.25);
    ASSERT_EQ(s.size(), ref.size());
    double err = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
      err = std::max(err, std::abs(s[i].load_true_N - ref[i].load_true_N));
    EXPECT_LT(err, previous) << "tol " << tol;
    previous = err;
  }
  EXPECT_LT(previous, 2e-5);  // N, at tol 1e-8
}

// ---- validation ---------------------------------------------------------------------------

struct BadCase {
  std::string field;
  std::function<void(RigParams&)> mutate;
};

TEST(RigParamsValidation, RejectsBadValuesNamingTheField) {
  const std::vector<BadCase> cases = {
      {"load_cell.stiffness_N_m",
       [](RigParams& p) { p.load_cell.target_mode_frequency_hz.reset(); p.load_cell.stiffness_N_m = -5.0; }},
      {"load_cell.stiffness_N_m",
       [](RigParams& p) { p.load_cell.target_mode_frequency_hz.reset(); p.load_cell.stiffness_N_m = 0.0; }},
      {"load_cell.target_mode_frequency_hz",
       [](RigParams& p) { p.load_cell.stiffness_N_m = 6e4; }},  // both given
      {"load_cell.range_N", [](RigParams& p) { p.load_cell.range_N = 0.0; }},
      {"load_cell.damping_ratio", [](RigParams& p) { p.load_cell.damping_ratio = std::nan(""); }},
      {"drive.motor.rotor_inertia_kg_m2", [](RigParams& p) { p.drive.motor.rotor_inertia_kg_m2 = 0.0; }},
      {"drum.density_kg_m3", [](RigParams& p) { p.drum.density_kg_m3 = -1190.0; }},
      {"counterweight.body.mass_kg", [](RigParams& p) { p.counterweight.body.mass_kg = -1.0; }},
      {"frame.base_plate.mass_kg", [](RigParams& p) { p.frame.base_plate.mass_kg = std::nan(""); }},
      {"drive.speed_rpm", [](RigParams& p) { p.drive.speed_rpm = 40.0; }},  // 3200 motor rpm
      {"drive.speed_rpm", [](RigParams& p) { p.drive.speed_rpm = std::nan(""); }},
      {"load_cell.contact_position_m.x", [](RigParams& p) { p.load_cell.contact_position_m.x() = -0.5; }},
      {"adc.bits", [](RigParams& p) { p.adc.bits = 0; }},
      {"integrator.rtol", [](RigParams& p) { p.integrator.rtol = 0.0; }},
      {"imperfection.harmonic", [](RigParams& p) { p.imperfection.harmonic = 0; }},
  };
  EXPECT_NO_THROW(validate(RigParams{}));
  for (const BadCase& c : cases) {
    RigParams p;
    c.mutate(p);
    try {
      validate(p);
      ADD_FAILURE() << "accepted bad " << c.field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(c.field), std::string::npos)
          << "message '" << e.what() << "' does not name " << c.field;
    }
    EXPECT_THROW(RigModel(p, 1), std::invalid_argument) << c.field;
  }
  RigModel m(RigParams{}, 1);
  EXPECT_THROW(m.set_speed_rpm(35.0), std::invalid_argument);
}

// ---- saturation, pose ---------------------------------------------------------------------

TEST(RigModel, OverRangeSamplesAreFlaggedCountedAndNotClipped) {
  RigParams p = quiet_params();
  p.counterweight.body.mass_kg = 0.0;  // static load ~ 36 N > 22.24 N range
  RigModel m(p, 1);
  std::vector<RigSample> s;
  m.advance_to(0.05, s);
  const double expected = static_load_N(p);
  ASSERT_GT(expected, p.load_cell.range_N);
  for (const RigSample& x : s) {
    EXPECT_TRUE(x.saturated);
    EXPECT_EQ(x.counts, 65535);
    EXPECT_NEAR(x.load_N, expected, 1e-6 * expected);
  }
  EXPECT_EQ(m.saturated_count(), s.size());
}

TEST(RigModel, DrumPoseFollowsFrameAndDrumAngles) {
  RigParams p = quiet_params();
  p.drive.speed_rpm = 15.0;
  RigModel m(p, 1);
  std::vector<RigSample> s;
  m.advance_to(1.0, s);
  const DrumPose pose = m.drum_pose();
  const double th = pose.frame_angle_rad;
  EXPECT_NEAR(pose.drum_angle_rad, 15.0 * 2 * kPi / 60.0 * 1.0, 1e-4);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(th + pose.drum_angle_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_LT((pose.rotation - r).norm(), 1e-14);
  const Eigen::Vector3d pv(p.frame.pivot_position_m.x(), 0.0, p.frame.pivot_position_m.y());
  const Eigen::Vector3d c = pv + Eigen::AngleAxisd(th, Eigen::Vector3d::UnitY()) * (-pv);
  EXPECT_LT((pose.drum_centre_m - c).norm(), 1e-15);
  EXPECT_NEAR(pose.angular_velocity_rad_s.y(), pose.frame_omega_rad_s + pose.drum_omega_rad_s, 1e-15);
  const Eigen::Vector3d v = Eigen::Vector3d(0, pose.frame_omega_rad_s, 0).cross(c - pv);
  EXPECT_LT((pose.centre_velocity_m_s - v).norm(), 1e-15);
}

// ---- determinism ----------------------------------------------------------------------------

void expect_identical(const std::vector<RigSample>& a, const std::vector<RigSample>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].time_s, b[i].time_s) << i;
    ASSERT_EQ(a[i].load_N, b[i].load_N) << i;
    ASSERT_EQ(a[i].load_true_N, b[i].load_true_N) << i;
    ASSERT_EQ(a[i].counts, b[i].counts) << i;
    ASSERT_EQ(a[i].drum_angle_rad, b[i].drum_angle_rad) << i;
    ASSERT_EQ(a[i].motor_current_A, b[i].motor_current_A) << i;
  }
}

void drive_holds(RigModel& m, int from, int to, std::vector<RigSample>& s) {
  for (int k = from; k <= to; ++k) {
    BedLoad b;
    b.moment_about_pivot_Nm = 0.02 * std::sin(0.01 * k);
    m.set_bed_load(b);
    m.advance_to(k * 5e-4, s);
  }
}

TEST(RigModel, SameSeedGivesIdenticalSamples) {
  RigParams p;
  RigModel a(p, 42);
  RigModel b(p, 42);
  RigModel c(p, 43);
  std::vector<RigSample> sa, sb, sc;
  drive_holds(a, 1, 400, sa);
  drive_holds(b, 1, 400, sb);
  drive_holds(c, 1, 400, sc);
  expect_identical(sa, sb);
  int differ = 0;
  for (std::size_t i = 0; i < sa.size(); ++i) differ += sa[i].load_N != sc[i].load_N;
  EXPECT_GT(differ, 390);  // noise differs with the seed
}

TEST(RigModel, CheckpointRestoreContinuesBitIdentically) {
  for (bool floor_noise : {true, false}) {
    RigParams p;
    p.floor_noise.enabled = floor_noise;
    RigModel a(p, 9);
    std::vector<RigSample> head, tail_a, tail_b;
    drive_holds(a, 1, 300, head);
    std::stringstream saved;
    a.save(saved);
    drive_holds(a, 301, 700, tail_a);
    // Continuous run without restarts inside a long call, too.
    a.advance_to(0.5, tail_a);

    RigModel b(p, 12345);  // a different seed: everything must come from the checkpoint
    b.load(saved);
    EXPECT_EQ(b.time_s(), 0.15);
    drive_holds(b, 301, 700, tail_b);
    b.advance_to(0.5, tail_b);
    expect_identical(tail_a, tail_b);
    EXPECT_EQ(head.size() + tail_a.size(), 1000u);
  }
}

}  // namespace
}  // namespace vgdr::rig
