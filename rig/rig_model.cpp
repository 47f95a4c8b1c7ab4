#include "rig/rig_model.h"

#include "dsp/format.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <istream>
#include <numbers>
#include <ostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <string>

#include "rig/adc.h"
#include "rig/laws.h"
#include "rig/statics.h"

namespace vgdr::rig {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// The ONE place where the named state maps onto the CVODE vector.
void to_array(const OdeState& s, double* y) {
  y[0] = s.frame_angle_rad;
  y[1] = s.frame_omega_rad_s;
  y[2] = s.rotor_angle_rad;
  y[3] = s.rotor_omega_rad_s;
  y[4] = s.shaft_twist_rad;
  y[5] = s.drum_omega_rad_s;
  y[6] = s.motor_current_A;
  y[7] = s.speed_error_integral_rad;
}
OdeState from_array(const double* y) {
  OdeState s;
  s.frame_angle_rad = y[0];
  s.frame_omega_rad_s = y[1];
  s.rotor_angle_rad = y[2];
  s.rotor_omega_rad_s = y[3];
  s.shaft_twist_rad = y[4];
  s.drum_omega_rad_s = y[5];
  s.motor_current_A = y[6];
  s.speed_error_integral_rad = y[7];
  return s;
}

void check_flag(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("CVODE: ") + what + " failed, flag " +
                                         std::to_string(flag));
}
template <class T>
T* check_ptr(T* p, const char* what) {
  if (p == nullptr) throw std::runtime_error(std::string("SUNDIALS: ") + what + " returned null");
  return p;
}

struct ContextDeleter {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorDeleter {
  void operator()(_generic_N_Vector* v) const { N_VDestroy(v); }
};
struct CvodeDeleter {
  void operator()(void* m) const { CVodeFree(&m); }
};
struct MatrixDeleter {
  void operator()(_generic_SUNMatrix* a) const { SUNMatDestroy(a); }
};
struct LinSolDeleter {
  void operator()(_generic_SUNLinearSolver* s) const { SUNLinSolFree(s); }
};
struct NonlinSolDeleter {
  void operator()(_generic_SUNNonlinearSolver* s) const { SUNNonlinSolFree(s); }
};

std::string hex_bits(double v) {
  std::ostringstream o;
  o << std::hex << std::bit_cast<std::uint64_t>(v);
  return o.str();
}
double from_hex_bits(const std::string& s) {
  std::size_t used = 0;
  const std::uint64_t bits = std::stoull(s, &used, 16);
  if (used != s.size()) throw std::runtime_error("rig state: bad number '" + s + "'");
  return std::bit_cast<double>(bits);
}

}  // namespace

// Quantities evaluated from (t, state, held inputs): the state derivative and everything a sample
// reports.
struct Dynamics {
  OdeState rate;
  double drum_angle_rad = 0.0;
  double load_N = 0.0;
  double voltage_V = 0.0;
  double shaft_torque_Nm = 0.0;
  double moment_gravity_Nm = 0.0;
  double moment_bed_Nm = 0.0;
  double moment_drive_Nm = 0.0;
  double moment_load_cell_Nm = 0.0;
  double moment_base_Nm = 0.0;
  double moment_imperfection_Nm = 0.0;
};

struct RigModel::Impl {
  RigParams p;
  // Derived constants.
  FrameMassProperties mp;
  Eigen::Matrix3d mass;
  Eigen::Matrix3d mass_inverse;
  LoadCellResolved lc;
  Eigen::Vector2d contact_from_pivot;
  Eigen::Vector2d centre_from_pivot;  // at theta = 0
  double sample_period_s = 0.0;
  // Held inputs and discrete state.
  BedLoad bed;
  double speed_setpoint_rad_s = 0.0;
  double floor_acceleration_m_s2 = 0.0;
  double time_s = 0.0;
  std::uint64_t next_sample_index = 0;
  std::uint64_t saturated_count = 0;
  double initial_step_s = 0.0;
  bool restart_pending = true;
  OdeState current;
  std::mt19937_64 adc_engine;
  std::normal_distribution<double> adc_normal;
  std::mt19937_64 floor_engine;
  std::normal_distribution<double> floor_normal;
  // SUNDIALS objects (declaration order = reverse destruction order: context last).
  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter> context;
  std::unique_ptr<_generic_N_Vector, VectorDeleter> y;
  std::unique_ptr<_generic_N_Vector, VectorDeleter> atol;
  std::unique_ptr<_generic_SUNMatrix, MatrixDeleter> matrix;
  std::unique_ptr<_generic_SUNLinearSolver, LinSolDeleter> linear_solver;
  std::unique_ptr<_generic_SUNNonlinearSolver, NonlinSolDeleter> nonlinear_solver;
  std::unique_ptr<void, CvodeDeleter> cvode;
  Stats stats_base;

  Impl(const RigParams& params, std::uint64_t seed, const BedLoad& initial_bed);
  Dynamics evaluate(double t, const OdeState& s) const;
  RigSample make_sample(double t, const OdeState& s);
  void restart();
  void accumulate_stats();
  double sample_time(std::uint64_t k) const {
    return static_cast<double>(k) / p.adc.sample_rate_hz;
  }
  void write_y(const OdeState& s) { to_array(s, N_VGetArrayPointer(y.get())); }
};

namespace {
int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  const auto* impl = static_cast<const RigModel::Impl*>(user_data);
  const Dynamics d = impl->evaluate(t, from_array(N_VGetArrayPointer(y)));
  to_array(d.rate, N_VGetArrayPointer(ydot));
  return 0;
}
// Error weights w_i = 1 / (rtol_i |y_i| + atol_i): integrator.rtol for the frame states,
// integrator.drive_rtol for the drive-train states.
int error_weights(N_Vector y, N_Vector w, void* user_data) {
  const auto* impl = static_cast<const RigModel::Impl*>(user_data);
  const double* yy = N_VGetArrayPointer(y);
  const double* a = N_VGetArrayPointer(impl->atol.get());
  double* ww = N_VGetArrayPointer(w);
  for (int i = 0; i < OdeState::kSize; ++i) {
    const double r = i < 2 ? impl->p.integrator.rtol : impl->p.integrator.drive_rtol;
    ww[i] = 1.0 / (r * std::abs(yy[i]) + a[i]);
  }
  return 0;
}
}  // namespace

RigModel::Impl::Impl(const RigParams& params, std::uint64_t seed, const BedLoad& initial_bed)
    : p(params), bed(initial_bed) {
  validate(p);
  mp = frame_mass_properties(p);
  mass = generalised_mass_matrix(p);
  mass_inverse = mass.inverse();
  lc = resolve_load_cell(p);
  contact_from_pivot = p.load_cell.contact_position_m - p.frame.pivot_position_m;
  centre_from_pivot = -p.frame.pivot_position_m;
  sample_period_s = 1.0 / p.adc.sample_rate_hz;
  speed_setpoint_rad_s = p.drive.speed_rpm * kTwoPi / 60.0;

  const std::uint32_t lo = static_cast<std::uint32_t>(seed);
  const std::uint32_t hi = static_cast<std::uint32_t>(seed >> 32);
  std::seed_seq adc_seq{lo, hi, 0x6164u};    // "ad"
  std::seed_seq floor_seq{lo, hi, 0x666cu};  // "fl"
  adc_engine.seed(adc_seq);
  floor_engine.seed(floor_seq);

  // Initial state: static equilibrium, drive in its steady state.
  const StaticEquilibrium eq = static_equilibrium(p, bed);
  const double theta = eq.frame_angle_rad;
  current.frame_angle_rad = theta;
  const double n = p.drive.gear_ratio;
  const MotorParams& m = p.drive.motor;
  if (p.drive.enabled) {
    const double omega = speed_setpoint_rad_s;
    const double shaft = steady_shaft_torque_Nm(p, bed, theta);
    current.drum_omega_rad_s = omega;
    current.rotor_omega_rad_s = n * omega;
    current.shaft_twist_rad = shaft / p.drive.shaft.stiffness_Nm_rad;
    const double drum_angle_offset = p.drive.motor_on_frame ? 0.0 : theta;
    current.rotor_angle_rad = n * (current.shaft_twist_rad + drum_angle_offset);
    if (p.drive.controller.enabled) {
      const double k = m.torque_constant_Nm_A;
      current.motor_current_A = (m.viscous_loss_Nm_s * n * omega + shaft / n) / k;
      const double voltage = m.armature_resistance_ohm * current.motor_current_A + k * n * omega;
      if (p.drive.controller.integral_V_rad > 0.0)
        current.speed_error_integral_rad = voltage / p.drive.controller.integral_V_rad;
    }
  } else if (!p.drive.motor_on_frame) {
    current.shaft_twist_rad = -theta;  // shaft unstressed at theta = 0, rotor held on the ground
  }

  SUNContext raw_context = nullptr;
  check_flag(SUNContext_Create(nullptr, &raw_context), "SUNContext_Create");
  context.reset(raw_context);
  y.reset(check_ptr(N_VNew_Serial(OdeState::kSize, context.get()), "N_VNew_Serial"));
  atol.reset(check_ptr(N_VNew_Serial(OdeState::kSize, context.get()), "N_VNew_Serial"));
  write_y(current);

  // Absolute tolerances: integrator.atol times each state's characteristic magnitude.
  const double theta_scale = p.load_cell.range_N / (lc.stiffness_N_m * contact_from_pivot.x());
  const double mode_omega = kTwoPi * mode_frequency_hz(p);
  const double motor_max_rad_s = m.max_speed_rpm * kTwoPi / 60.0;
  const double current_scale = std::max(m.rated_power_W, 1.0) / p.drive.controller.voltage_limit_V;
  const double integral_scale =
      p.drive.controller.integral_V_rad > 0.0
          ? p.drive.controller.voltage_limit_V / p.drive.controller.integral_V_rad
          : 1.0;
  OdeState scale;
  scale.frame_angle_rad = theta_scale;
  scale.frame_omega_rad_s = theta_scale * std::max(mode_omega, 1.0);
  scale.rotor_angle_rad = 1.0;
  scale.rotor_omega_rad_s = motor_max_rad_s;
  scale.shaft_twist_rad = 1e-3;
  scale.drum_omega_rad_s = motor_max_rad_s / n;
  scale.motor_current_A = current_scale;
  scale.speed_error_integral_rad = integral_scale;
  double* a = N_VGetArrayPointer(atol.get());
  to_array(scale, a);
  for (int i = 0; i < OdeState::kSize; ++i)
    a[i] *= i < 2 ? p.integrator.atol : p.integrator.drive_atol;

  void* mem = check_ptr(CVodeCreate(p.integrator.use_bdf ? CV_BDF : CV_ADAMS, context.get()),
                        "CVodeCreate");
  cvode.reset(mem);
  check_flag(CVodeInit(mem, rhs, 0.0, y.get()), "CVodeInit");
  check_flag(CVodeWFtolerances(mem, error_weights), "CVodeWFtolerances");
  check_flag(CVodeSetUserData(mem, this), "CVodeSetUserData");
  check_flag(CVodeSetMaxStep(mem, p.integrator.max_step_s), "CVodeSetMaxStep");
  check_flag(CVodeSetMaxNumSteps(mem, 1000000), "CVodeSetMaxNumSteps");
  if (p.integrator.use_bdf) {
    matrix.reset(check_ptr(SUNDenseMatrix(OdeState::kSize, OdeState::kSize, context.get()),
                           "SUNDenseMatrix"));
    linear_solver.reset(
        check_ptr(SUNLinSol_Dense(y.get(), matrix.get(), context.get()), "SUNLinSol_Dense"));
    check_flag(CVodeSetLinearSolver(mem, linear_solver.get(), matrix.get()),
               "CVodeSetLinearSolver");
  } else {
    nonlinear_solver.reset(check_ptr(SUNNonlinSol_FixedPoint(y.get(), 0, context.get()),
                                     "SUNNonlinSol_FixedPoint"));
    check_flag(CVodeSetNonlinearSolver(mem, nonlinear_solver.get()), "CVodeSetNonlinearSolver");
  }
}

Dynamics RigModel::Impl::evaluate(double t, const OdeState& s) const {
  const double g = p.gravity_m_s2;
  const double n = p.drive.gear_ratio;
  const bool on_frame = p.drive.motor_on_frame;
  const bool locked = !p.drive.enabled;
  const MotorParams& motor = p.drive.motor;
  const double theta = s.frame_angle_rad;
  const double theta_dot = s.frame_omega_rad_s;

  Dynamics d;
  // Drive train kinematics (see OdeState for the twist definition).
  const double frame_term = on_frame ? 0.0 : theta;
  const double frame_rate_term = on_frame ? 0.0 : theta_dot;
  d.drum_angle_rad = s.rotor_angle_rad / n - s.shaft_twist_rad - frame_term;
  const double twist_rate = s.rotor_omega_rad_s / n - s.drum_omega_rad_s - frame_rate_term;
  d.shaft_torque_Nm = shaft_torque_Nm(p.drive.shaft, s.shaft_twist_rad, twist_rate);

  // Motor and controller.
  const double k_eff = motor_constant_with_ripple(motor, s.rotor_angle_rad);
  const double back_emf = k_eff * s.rotor_omega_rad_s;
  double integral_rate = 0.0;
  if (!locked && p.drive.controller.enabled) {
    const PiOutput pi = pi_speed_controller(p.drive.controller, speed_setpoint_rad_s,
                                            s.rotor_omega_rad_s / n, s.speed_error_integral_rad);
    d.voltage_V = pi.voltage_V;
    integral_rate = pi.integral_rate_rad_s;
  }
  const double current_rate =
      armature_current_rate_A_s(motor, d.voltage_V, s.motor_current_A, back_emf);
  const double motor_torque = k_eff * s.motor_current_A;

  // Moments about the pivot.
  d.moment_gravity_Nm = gravity_moment_Nm(g, mp.first_moment_kg_m, theta);
  d.moment_bed_Nm =
      bed.moment_about_pivot_Nm + gravity_moment_Nm(g, mp.lumped_bed_first_moment_kg_m, theta);
  const LoadCellKinematics kin = load_cell_kinematics(contact_from_pivot, theta, theta_dot);
  d.load_N = spring_damper_force_N(lc.stiffness_N_m, lc.damping_N_s_m, kin.compression_m,
                                   kin.compression_rate_m_s);
  d.moment_load_cell_Nm = -kin.arm_x_m * d.load_N;
  Eigen::Vector2d base_acc = base_vibration_acceleration_m_s2(p.base_vibration, t);
  base_acc.y() += floor_acceleration_m_s2;
  const Eigen::Vector2d current_first_moment =
      rotate_about_y(mp.first_moment_kg_m + mp.lumped_bed_first_moment_kg_m, theta);
  d.moment_base_Nm = base_excitation_moment_Nm(current_first_moment, base_acc);
  const Eigen::Vector2d centre = rotate_about_y(centre_from_pivot, theta);
  const ImperfectionLoad imp = imperfection_load(p.imperfection, g, theta, d.drum_angle_rad,
                                                 s.drum_omega_rad_s, centre);
  d.moment_imperfection_Nm = imp.moment_about_pivot_Nm;

  // Torques about the drum axis (on the drum).
  double drum_axis_torque = bed.torque_about_drum_axis_Nm + imp.torque_about_drum_axis_Nm;
  if (p.lumped_bed.enabled) {
    drum_axis_torque +=
        p.lumped_bed.mass_kg * g * rotate_about_y(p.lumped_bed.position_m, theta).x();
  }

  // Generalised forces for q = (theta, rotor angle, drum angle) and accelerations.
  const double shaft_on_frame = on_frame ? 0.0 : d.shaft_torque_Nm;
  const double external = d.moment_gravity_Nm + d.moment_bed_Nm + d.moment_load_cell_Nm +
                          d.moment_base_Nm + d.moment_imperfection_Nm;
  const Eigen::Vector3d q_force(
      external + shaft_on_frame,
      motor_torque - motor.viscous_loss_Nm_s * s.rotor_omega_rad_s - d.shaft_torque_Nm / n,
      d.shaft_torque_Nm - p.drum.bearing_friction_Nm_s * s.drum_omega_rad_s + drum_axis_torque);
  Eigen::Vector3d q_acc;
  if (locked) {
    q_acc = Eigen::Vector3d(q_force.x() / mass(0, 0), 0.0, 0.0);
  } else {
    q_acc = mass_inverse * q_force;
  }
  d.moment_drive_Nm = shaft_on_frame - mass(0, 1) * q_acc.y() - mass(0, 2) * q_acc.z();

  d.rate.frame_angle_rad = theta_dot;
  d.rate.frame_omega_rad_s = q_acc.x();
  d.rate.rotor_angle_rad = s.rotor_omega_rad_s;
  d.rate.rotor_omega_rad_s = q_acc.y();
  d.rate.shaft_twist_rad = twist_rate;
  d.rate.drum_omega_rad_s = q_acc.z();
  d.rate.motor_current_A = current_rate;
  d.rate.speed_error_integral_rad = integral_rate;
  return d;
}

RigSample RigModel::Impl::make_sample(double t, const OdeState& s) {
  const Dynamics d = evaluate(t, s);
  RigSample out;
  out.time_s = t;
  out.load_true_N = d.load_N;
  out.load_N = d.load_N;
  if (p.load_cell.noise_sigma_N > 0.0)
    out.load_N += p.load_cell.noise_sigma_N * adc_normal(adc_engine);
  const AdcReading adc = adc_convert(p.adc, out.load_N);
  out.counts = adc.counts;
  out.load_adc_N = adc.load_N;
  out.saturated = adc.clipped || !(std::abs(out.load_N) <= p.load_cell.range_N);
  if (out.saturated) ++saturated_count;
  out.drum_angle_rad = d.drum_angle_rad;
  out.drum_omega_rad_s = s.drum_omega_rad_s;
  out.motor_omega_rad_s = s.rotor_omega_rad_s;
  out.motor_current_A = s.motor_current_A;
  out.motor_voltage_V = d.voltage_V;
  out.frame_angle_rad = s.frame_angle_rad;
  out.frame_omega_rad_s = s.frame_omega_rad_s;
  out.frame_alpha_rad_s2 = d.rate.frame_omega_rad_s;
  out.shaft_torque_Nm = d.shaft_torque_Nm;
  out.moment_gravity_Nm = d.moment_gravity_Nm;
  out.moment_bed_Nm = d.moment_bed_Nm;
  out.moment_drive_Nm = d.moment_drive_Nm;
  out.moment_load_cell_Nm = d.moment_load_cell_Nm;
  out.moment_base_Nm = d.moment_base_Nm;
  out.moment_imperfection_Nm = d.moment_imperfection_Nm;
  return out;
}

void RigModel::Impl::accumulate_stats() {
  long nst = 0;
  long nfe = 0;
  CVodeGetNumSteps(cvode.get(), &nst);
  CVodeGetNumRhsEvals(cvode.get(), &nfe);
  stats_base.steps += nst;
  stats_base.rhs_evaluations += nfe;
}

void RigModel::Impl::restart() {
  accumulate_stats();
  write_y(current);
  check_flag(CVodeReInit(cvode.get(), time_s, y.get()), "CVodeReInit");
  check_flag(CVodeSetInitStep(cvode.get(), initial_step_s), "CVodeSetInitStep");
  ++stats_base.restarts;
  restart_pending = false;
}

RigModel::RigModel(const RigParams& params, std::uint64_t seed, const BedLoad& initial_bed)
    : impl_(std::make_unique<Impl>(params, seed, initial_bed)) {}
RigModel::~RigModel() = default;
RigModel::RigModel(RigModel&&) noexcept = default;
RigModel& RigModel::operator=(RigModel&&) noexcept = default;

void RigModel::set_bed_load(const BedLoad& bed) {
  if (bed == impl_->bed) return;  // unchanged input: no discontinuity, no restart
  impl_->bed = bed;
  impl_->restart_pending = true;
}

void RigModel::set_speed_rpm(double speed_rpm) {
  RigParams p = impl_->p;
  p.drive.speed_rpm = speed_rpm;
  validate(p);
  impl_->p.drive.speed_rpm = speed_rpm;
  impl_->speed_setpoint_rad_s = speed_rpm * kTwoPi / 60.0;
  impl_->restart_pending = true;
}

void RigModel::advance_to(double t_end_s, std::vector<RigSample>& samples_out) {
  Impl& m = *impl_;
  const double eps = 1e-6 * m.sample_period_s;
  if (!(t_end_s >= m.time_s - eps)) {
    throw std::invalid_argument("RigModel::advance_to: t_end_s = " + format_number(t_end_s) +
                                " is before the current time " + format_number(m.time_s));
  }
  const bool floor_noise = m.p.floor_noise.enabled && m.p.floor_noise.sigma_m_s2 > 0.0;
  void* mem = m.cvode.get();
  double* y = N_VGetArrayPointer(m.y.get());
  while (true) {
    // Samples due at the current time (exact state, no interpolation). The floor acceleration is
    // held per sample interval: a new value is a discontinuity, hence a restart.
    while (true) {
      const double tk = m.sample_time(m.next_sample_index);
      if (tk > m.time_s + eps || tk >= t_end_s - eps) break;
      if (floor_noise) {
        m.floor_acceleration_m_s2 = m.p.floor_noise.sigma_m_s2 * m.floor_normal(m.floor_engine);
        m.restart_pending = true;
      }
      samples_out.push_back(m.make_sample(tk, m.current));
      ++m.next_sample_index;
    }
    if (m.time_s >= t_end_s - eps) break;

    double segment_end = t_end_s;
    if (floor_noise) segment_end = std::min(segment_end, m.sample_time(m.next_sample_index));
    if (m.restart_pending) m.restart();
    check_flag(CVodeSetStopTime(mem, segment_end), "CVodeSetStopTime");
    sunrealtype t_reached = m.time_s;
    // Samples inside the segment: CVODE interpolates its polynomial at them (CV_NORMAL).
    while (true) {
      const double tk = m.sample_time(m.next_sample_index);
      if (tk >= segment_end - eps) break;
      check_flag(CVode(mem, tk, m.y.get(), &t_reached, CV_NORMAL), "CVode");
      samples_out.push_back(m.make_sample(tk, from_array(y)));
      ++m.next_sample_index;
    }
    check_flag(CVode(mem, segment_end, m.y.get(), &t_reached, CV_NORMAL), "CVode");
    m.time_s = segment_end;
    m.current = from_array(y);
    // Restarts use CVODE's own initial-step estimate: reusing the last step (x0.1 ... x1) was
    // measured no faster and less accurate (docs/rig-model.md).
    m.initial_step_s = 0.0;
  }
}

DrumPose RigModel::drum_pose() const {
  const Impl& m = *impl_;
  const OdeState& s = m.current;
  const double theta = s.frame_angle_rad;
  const double drum_angle = s.rotor_angle_rad / m.p.drive.gear_ratio - s.shaft_twist_rad -
                            (m.p.drive.motor_on_frame ? 0.0 : theta);
  const Eigen::Vector2d d = rotate_about_y(m.centre_from_pivot, theta);
  const Eigen::Vector2d pivot = m.p.frame.pivot_position_m;
  DrumPose pose;
  pose.drum_centre_m = Eigen::Vector3d(pivot.x() + d.x(), 0.0, pivot.y() + d.y());
  pose.rotation = Eigen::AngleAxisd(theta + drum_angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pose.angular_velocity_rad_s =
      Eigen::Vector3d(0.0, s.frame_omega_rad_s + s.drum_omega_rad_s, 0.0);
  pose.centre_velocity_m_s =
      s.frame_omega_rad_s * Eigen::Vector3d(d.y(), 0.0, -d.x());  // theta' y_hat x d
  pose.drum_angle_rad = drum_angle;
  pose.drum_omega_rad_s = s.drum_omega_rad_s;
  pose.frame_angle_rad = theta;
  pose.frame_omega_rad_s = s.frame_omega_rad_s;
  return pose;
}

double RigModel::time_s() const { return impl_->time_s; }
const OdeState& RigModel::ode_state() const { return impl_->current; }
const RigParams& RigModel::params() const { return impl_->p; }
std::uint64_t RigModel::saturated_count() const { return impl_->saturated_count; }

double RigModel::stored_energy_J() const {
  const Impl& m = *impl_;
  const OdeState& s = m.current;
  const Eigen::Vector3d qdot(s.frame_omega_rad_s, s.rotor_omega_rad_s, s.drum_omega_rad_s);
  const double kinetic = 0.5 * qdot.dot(m.mass * qdot);
  const LoadCellKinematics kin = load_cell_kinematics(m.contact_from_pivot, s.frame_angle_rad, 0.0);
  const double spring = 0.5 * m.lc.stiffness_N_m * kin.compression_m * kin.compression_m;
  const double shaft = 0.5 * m.p.drive.shaft.stiffness_Nm_rad * s.shaft_twist_rad * s.shaft_twist_rad;
  const double gravity =
      gravity_potential_J(m.p.gravity_m_s2,
                          m.mp.first_moment_kg_m + m.mp.lumped_bed_first_moment_kg_m,
                          s.frame_angle_rad);
  const double inductor =
      0.5 * m.p.drive.motor.armature_inductance_H * s.motor_current_A * s.motor_current_A;
  const double bed = -m.bed.moment_about_pivot_Nm * s.frame_angle_rad;
  return kinetic + spring + shaft + gravity + inductor + bed;
}

RigState RigModel::state() const {
  const Impl& m = *impl_;
  RigState st;
  st.time_s = m.time_s;
  st.ode = m.current;
  st.bed = m.bed;
  st.speed_setpoint_rad_s = m.speed_setpoint_rad_s;
  st.next_sample_index = m.next_sample_index;
  st.saturated_count = m.saturated_count;
  st.floor_acceleration_m_s2 = m.floor_acceleration_m_s2;
  st.initial_step_s = m.initial_step_s;
  std::ostringstream adc;
  adc << m.adc_engine << ' ' << m.adc_normal;
  st.adc_rng = adc.str();
  std::ostringstream floor;
  floor << m.floor_engine << ' ' << m.floor_normal;
  st.floor_rng = floor.str();
  return st;
}

RigState RigModel::checkpoint() {
  impl_->restart_pending = true;
  return state();
}

void RigModel::restore(const RigState& st) {
  Impl& m = *impl_;
  m.time_s = st.time_s;
  m.current = st.ode;
  m.bed = st.bed;
  m.speed_setpoint_rad_s = st.speed_setpoint_rad_s;
  m.p.drive.speed_rpm = st.speed_setpoint_rad_s * 60.0 / kTwoPi;
  m.next_sample_index = st.next_sample_index;
  m.saturated_count = st.saturated_count;
  m.floor_acceleration_m_s2 = st.floor_acceleration_m_s2;
  m.initial_step_s = st.initial_step_s;
  std::istringstream adc(st.adc_rng);
  adc >> m.adc_engine >> m.adc_normal;
  std::istringstream floor(st.floor_rng);
  floor >> m.floor_engine >> m.floor_normal;
  if (!adc || !floor) throw std::runtime_error("RigModel::restore: bad RNG state");
  m.write_y(m.current);
  m.restart_pending = true;
}

RigModel::Stats RigModel::stats() const {
  Stats s = impl_->stats_base;
  long nst = 0;
  long nfe = 0;
  CVodeGetNumSteps(impl_->cvode.get(), &nst);
  CVodeGetNumRhsEvals(impl_->cvode.get(), &nfe);
  s.steps += nst;
  s.rhs_evaluations += nfe;
  return s;
}


void save(const RigState& st, std::ostream& out) {
  auto num = [&](const char* key, double v) { out << key << ' ' << hex_bits(v) << '\n'; };
  out << "vgdr_rig_state 1\n";
  num("time_s", st.time_s);
  double y[OdeState::kSize];
  to_array(st.ode, y);
  out << "ode";
  for (double v : y) out << ' ' << hex_bits(v);
  out << '\n';
  num("bed.force_N.x", st.bed.force_N.x());
  num("bed.force_N.y", st.bed.force_N.y());
  num("bed.force_N.z", st.bed.force_N.z());
  num("bed.moment_about_pivot_Nm", st.bed.moment_about_pivot_Nm);
  num("bed.torque_about_drum_axis_Nm", st.bed.torque_about_drum_axis_Nm);
  num("bed.bed_mass_kg", st.bed.bed_mass_kg);
  num("speed_setpoint_rad_s", st.speed_setpoint_rad_s);
  out << "next_sample_index " << st.next_sample_index << '\n';
  out << "saturated_count " << st.saturated_count << '\n';
  num("floor_acceleration_m_s2", st.floor_acceleration_m_s2);
  num("initial_step_s", st.initial_step_s);
  out << "adc_rng " << st.adc_rng << '\n';
  out << "floor_rng " << st.floor_rng << '\n';
}

RigState load_rig_state(std::istream& in) {
  auto expect = [&](const std::string& key) {
    std::string k;
    if (!(in >> k) || k != key)
      throw std::runtime_error("rig state: expected '" + key + "', got '" + k + "'");
  };
  auto num = [&](const std::string& key) {
    expect(key);
    std::string v;
    if (!(in >> v)) throw std::runtime_error("rig state: missing value for " + key);
    return from_hex_bits(v);
  };
  auto line = [&](const std::string& key) {
    expect(key);
    std::string rest;
    std::getline(in, rest);
    if (!rest.empty() && rest.front() == ' ') rest.erase(0, 1);
    return rest;
  };
  expect("vgdr_rig_state");
  int version = 0;
  if (!(in >> version) || version != 1) throw std::runtime_error("rig state: bad version");
  RigState st;
  st.time_s = num("time_s");
  expect("ode");
  double y[OdeState::kSize];
  for (double& v : y) {
    std::string s;
    if (!(in >> s)) throw std::runtime_error("rig state: short ode line");
    v = from_hex_bits(s);
  }
  st.ode = from_array(y);
  st.bed.force_N.x() = num("bed.force_N.x");
  st.bed.force_N.y() = num("bed.force_N.y");
  st.bed.force_N.z() = num("bed.force_N.z");
  st.bed.moment_about_pivot_Nm = num("bed.moment_about_pivot_Nm");
  st.bed.torque_about_drum_axis_Nm = num("bed.torque_about_drum_axis_Nm");
  st.bed.bed_mass_kg = num("bed.bed_mass_kg");
  st.speed_setpoint_rad_s = num("speed_setpoint_rad_s");
  expect("next_sample_index");
  in >> st.next_sample_index;
  expect("saturated_count");
  in >> st.saturated_count;
  st.floor_acceleration_m_s2 = num("floor_acceleration_m_s2");
  st.initial_step_s = num("initial_step_s");
  st.adc_rng = line("adc_rng");
  st.floor_rng = line("floor_rng");
  if (!in) throw std::runtime_error("rig state: truncated stream");
  return st;
}


std::vector<RigSample> run_rig(const RigParams& params, double speed_rpm, double duration_s,
                               std::uint64_t seed, std::optional<BedLoad> constant_bed) {
  RigParams p = params;
  p.drive.speed_rpm = speed_rpm;
  if (!(std::isfinite(duration_s) && duration_s >= 0.0)) {
    throw_invalid_value("run_rig: duration_s", duration_s, "finite and >= 0");
  }
  const BedLoad bed = constant_bed.value_or(BedLoad{});
  RigModel model(p, seed, bed);
  const auto n = static_cast<std::size_t>(std::llround(duration_s * p.adc.sample_rate_hz));
  std::vector<RigSample> samples;
  samples.reserve(n);
  model.advance_to(static_cast<double>(n) / p.adc.sample_rate_hz, samples);
  return samples;
}

}  // namespace vgdr::rig
