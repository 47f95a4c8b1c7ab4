#include "rig/laws.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vgdr::rig {

Eigen::Vector2d rotate_about_y(const Eigen::Vector2d& r, double angle_rad) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  return {r.x() * c + r.y() * s, -r.x() * s + r.y() * c};
}

double moment_y(const Eigen::Vector2d& r, const Eigen::Vector2d& force) {
  return r.y() * force.x() - r.x() * force.y();
}

double centroidal_inertia_kg_m2(const BoxPart& part) {
  return part.mass_kg * (part.size_x_m * part.size_x_m + part.size_z_m * part.size_z_m) / 12.0;
}

double centroidal_inertia_kg_m2(const CylinderPart& part) {
  return 0.5 * part.mass_kg * part.radius_m * part.radius_m;
}

double parallel_axis_kg_m2(double centroidal_kg_m2, double mass_kg, const Eigen::Vector2d& d_m) {
  return centroidal_kg_m2 + mass_kg * d_m.squaredNorm();
}

double gravity_moment_Nm(double gravity_m_s2, const Eigen::Vector2d& first_moment_kg_m,
                         double theta_rad) {
  return gravity_m_s2 * (first_moment_kg_m.x() * std::cos(theta_rad) +
                         first_moment_kg_m.y() * std::sin(theta_rad));
}

double gravity_potential_J(double gravity_m_s2, const Eigen::Vector2d& first_moment_kg_m,
                           double theta_rad) {
  return gravity_m_s2 * (-first_moment_kg_m.x() * std::sin(theta_rad) +
                         first_moment_kg_m.y() * std::cos(theta_rad));
}

LoadCellKinematics load_cell_kinematics(const Eigen::Vector2d& contact_from_pivot_m,
                                        double theta_rad, double theta_dot_rad_s) {
  const double c = std::cos(theta_rad);
  const double s = std::sin(theta_rad);
  const double cx = contact_from_pivot_m.x();
  const double cz = contact_from_pivot_m.y();
  LoadCellKinematics k;
  k.compression_m = cx * s + cz * (1.0 - c);
  k.arm_x_m = cx * c + cz * s;
  k.compression_rate_m_s = k.arm_x_m * theta_dot_rad_s;  // d(compression)/dtheta = arm_x
  return k;
}

double spring_damper_force_N(double stiffness_N_m, double damping_N_s_m, double compression_m,
                             double compression_rate_m_s) {
  return stiffness_N_m * compression_m + damping_N_s_m * compression_rate_m_s;
}

double shaft_torque_Nm(const ShaftParams& shaft, double twist_rad, double twist_rate_rad_s) {
  return shaft.stiffness_Nm_rad * twist_rad + shaft.damping_Nm_s * twist_rate_rad_s;
}

double motor_constant_with_ripple(const MotorParams& motor, double rotor_angle_rad) {
  return motor.torque_constant_Nm_A *
         (1.0 + motor.ripple_relative_amplitude *
                    std::cos(motor.n_commutator_segments * rotor_angle_rad));
}

double commutator_ripple_frequency_hz(const DriveParams& drive, double drum_speed_rpm) {
  return drive.motor.n_commutator_segments * drive.gear_ratio * drum_speed_rpm / 60.0;
}

double armature_current_rate_A_s(const MotorParams& motor, double voltage_V, double current_A,
                                 double back_emf_V) {
  return (voltage_V - motor.armature_resistance_ohm * current_A - back_emf_V) /
         motor.armature_inductance_H;
}

PiOutput pi_speed_controller(const ControllerParams& controller, double setpoint_rad_s,
                             double measured_rad_s, double integral_rad) {
  const double error = setpoint_rad_s - measured_rad_s;
  const double command =
      controller.proportional_V_s_rad * error + controller.integral_V_rad * integral_rad;
  const double limit = controller.voltage_limit_V;
  PiOutput out;
  out.voltage_V = std::clamp(command, -limit, limit);
  out.limited = out.voltage_V != command;
  out.integral_rate_rad_s = error;
  if (controller.integral_V_rad > 0.0) {
    out.integral_rate_rad_s +=
        (out.voltage_V - command) / (controller.integral_V_rad * controller.anti_windup_time_s);
  }
  return out;
}

Eigen::Vector2d base_vibration_acceleration_m_s2(const BaseVibrationParams& vibration,
                                                  double time_s) {
  if (!vibration.enabled) return Eigen::Vector2d::Zero();
  const double s = std::sin(2.0 * std::numbers::pi * vibration.frequency_hz * time_s);
  return {vibration.horizontal_amplitude_m_s2 * s, vibration.vertical_amplitude_m_s2 * s};
}

double base_excitation_moment_Nm(const Eigen::Vector2d& current_first_moment_kg_m,
                                 const Eigen::Vector2d& base_acceleration_m_s2) {
  // Pseudo-force on mass m at r: F = -m a_base. Summed y-moment r_z F_x - r_x F_z.
  return base_acceleration_m_s2.y() * current_first_moment_kg_m.x() -
         base_acceleration_m_s2.x() * current_first_moment_kg_m.y();
}

double wobble_frequency_hz(const ImperfectionParams& imperfection, double drum_speed_rpm) {
  return imperfection.harmonic * drum_speed_rpm / 60.0;
}

ImperfectionLoad imperfection_load(const ImperfectionParams& imperfection, double gravity_m_s2,
                                   double frame_angle_rad, double drum_angle_rad,
                                   double drum_omega_rad_s,
                                   const Eigen::Vector2d& centre_from_pivot_m) {
  ImperfectionLoad load;
  if (!imperfection.enabled) return load;
  const double n = imperfection.harmonic;
  const double psi = frame_angle_rad + n * drum_angle_rad + imperfection.phase_rad;
  const Eigen::Vector2d e_hat = rotate_about_y({1.0, 0.0}, psi);
  const double omega_u = n * drum_omega_rad_s;
  const double mr = imperfection.unbalance_kg_m;
  const Eigen::Vector2d& d = centre_from_pivot_m;
  load.moment_about_pivot_Nm =
      mr * (omega_u * omega_u * (d.y() * e_hat.x() - d.x() * e_hat.y()) +
            gravity_m_s2 * e_hat.x());
  load.torque_about_drum_axis_Nm = mr * gravity_m_s2 * e_hat.x();
  return load;
}

}  // namespace vgdr::rig
