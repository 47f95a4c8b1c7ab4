// The GDR instrument as an ODE model integrated with SUNDIALS CVODE (docs/rig-model.md).
// Driven by an external bed load (zero-order hold between set_bed_load calls); produces load-cell
// samples at adc.sample_rate_hz and the drum pose for the wall geometry.
#pragma once
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rig/params.h"
#include "rig/types.h"

namespace vgdr::rig {

// The continuous state, SI units. Mapped to the CVODE vector in ONE place (rig_model.cpp,
// to_array/from_array). rotor_angle is relative to the frame when the motor is on the frame,
// absolute otherwise; shaft_twist = rotor_angle / gear_ratio - drum angle (- theta off frame).
struct OdeState {
  double frame_angle_rad = 0.0;
  double frame_omega_rad_s = 0.0;
  double rotor_angle_rad = 0.0;
  double rotor_omega_rad_s = 0.0;
  double shaft_twist_rad = 0.0;
  double drum_omega_rad_s = 0.0;           // relative to the frame
  double motor_current_A = 0.0;
  double speed_error_integral_rad = 0.0;   // PI controller integrator
  static constexpr int kSize = 8;
  bool operator==(const OdeState&) const = default;
};

// Everything needed to continue a run bit-identically (see RigModel::checkpoint).
struct RigState {
  double time_s = 0.0;
  OdeState ode;
  BedLoad bed;
  double speed_setpoint_rad_s = 0.0;
  std::uint64_t next_sample_index = 0;
  std::uint64_t saturated_count = 0;
  double floor_acceleration_m_s2 = 0.0;  // held broadband floor acceleration
  double initial_step_s = 0.0;           // CVODE initial step after the next restart (0 = auto)
  std::string adc_rng;                   // engine + distribution, via operator<<
  std::string floor_rng;
};

// Text serialisation (doubles as exact hex bit patterns). load() throws std::runtime_error on a
// malformed stream.
void save(const RigState& state, std::ostream& out);
RigState load_rig_state(std::istream& in);

// The rig model. Non-copyable (it owns SUNDIALS objects), movable (state lives behind a pointer
// that CVODE's user data refers to).
class RigModel {
 public:
  // Starts at the static equilibrium for `initial_bed` with the drive in its steady state at
  // drive.speed_rpm (drum angle 0). Throws std::invalid_argument via validate(params).
  RigModel(const RigParams& params, std::uint64_t seed, const BedLoad& initial_bed = {});
  ~RigModel();
  RigModel(RigModel&&) noexcept;
  RigModel& operator=(RigModel&&) noexcept;
  RigModel(const RigModel&) = delete;
  RigModel& operator=(const RigModel&) = delete;

  // Holds `bed` from the current time on. A changed load restarts CVODE at the current time.
  void set_bed_load(const BedLoad& bed);
  // New drum speed set point (validated against the motor's reach); restarts CVODE.
  void set_speed_rpm(double speed_rpm);

  // Integrates to t_end_s, appending every sample with time in [time_s(), t_end_s) (sample k at
  // t = k / sample_rate_hz; half-open, so consecutive calls never duplicate or skip one).
  void advance_to(double t_end_s, std::vector<RigSample>& samples_out);

  DrumPose drum_pose() const;
  double time_s() const;
  const OdeState& ode_state() const;
  const RigParams& params() const;
  std::uint64_t saturated_count() const;

  // Stored energy (J): kinetic 1/2 qdot' M qdot + load-cell and shaft springs + gravity (frame,
  // lumped bed) + armature inductance - (held bed moment) theta. Excludes the work of the bed's
  // drum-axis torque and of the time-dependent sources (imperfection, vibration, supply).
  double stored_energy_J() const;

  // Full state. checkpoint() also schedules a solver restart at the current time, so that this
  // run and any run restored from the returned state follow the same path bit for bit.
  RigState state() const;
  RigState checkpoint();
  void restore(const RigState& state);
  void save(std::ostream& out) { vgdr::rig::save(checkpoint(), out); }
  void load(std::istream& in) { restore(load_rig_state(in)); }

  // Solver statistics since construction (for benchmarks/diagnostics).
  struct Stats {
    long steps = 0;
    long rhs_evaluations = 0;
    long restarts = 0;
  };
  Stats stats() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Rig-only run (empty cylinder, or a constant bed load): drive.speed_rpm = speed_rpm, starting at
// the steady state, returning round(duration_s * sample_rate_hz) samples from t = 0.
std::vector<RigSample> run_rig(const RigParams& params, double speed_rpm, double duration_s,
                               std::uint64_t seed, std::optional<BedLoad> constant_bed = {});

}  // namespace vgdr::rig
