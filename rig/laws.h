// Stateless physical laws of the rig, one law per function (SI units). In-plane vectors are
// Eigen::Vector2d (x, z). "About the pivot" = y-component of r_pivot_to_point x F. A rotation by
// angle a about +y maps (x, z) to (x cos a + z sin a, -x sin a + z cos a): positive frame angle
// lowers the +x side (where the load cell is).
#pragma once
#include <Eigen/Core>

#include "rig/params.h"

namespace vgdr::rig {

// Rotates an in-plane vector by angle_rad about +y.
Eigen::Vector2d rotate_about_y(const Eigen::Vector2d& r, double angle_rad);

// y-moment of a force (Fx, Fz) applied at r (both in-plane): r_z F_x - r_x F_z.
double moment_y(const Eigen::Vector2d& r, const Eigen::Vector2d& force);

// Centroidal moments of inertia about y: box m(a^2+c^2)/12, solid cylinder m r^2/2.
double centroidal_inertia_kg_m2(const BoxPart& part);
double centroidal_inertia_kg_m2(const CylinderPart& part);

// Parallel-axis theorem: I_axis = I_centroid + m |d|^2, d = in-plane offset of the centroid.
double parallel_axis_kg_m2(double centroidal_kg_m2, double mass_kg, const Eigen::Vector2d& d_m);

// Gravity moment about the pivot of masses with first moment S = sum m_i r_i (r_i from the pivot
// at theta = 0): M = g (S_x cos theta + S_z sin theta). Potential: V = g (-S_x sin + S_z cos).
double gravity_moment_Nm(double gravity_m_s2, const Eigen::Vector2d& first_moment_kg_m,
                         double theta_rad);
double gravity_potential_J(double gravity_m_s2, const Eigen::Vector2d& first_moment_kg_m,
                           double theta_rad);

// Load-cell contact kinematics for a contact point c (from the pivot, at theta = 0) pressing on a
// vertical spring fixed to the ground; compression = c_x sin theta + c_z (1 - cos theta).
struct LoadCellKinematics {
  double compression_m = 0.0;
  double compression_rate_m_s = 0.0;
  double arm_x_m = 0.0;  // current x of the contact relative to the pivot (the force's lever arm)
};
LoadCellKinematics load_cell_kinematics(const Eigen::Vector2d& contact_from_pivot_m,
                                        double theta_rad, double theta_dot_rad_s);

// Spring-damper force (compression positive): F = k delta + c delta'. Its moment on the frame
// about the pivot is -arm_x F (an upward force on the +x side).
double spring_damper_force_N(double stiffness_N_m, double damping_N_s_m, double compression_m,
                             double compression_rate_m_s);

// Flexible shaft torque on the drum: T = k twist + c twist'.
double shaft_torque_Nm(const ShaftParams& shaft, double twist_rad, double twist_rate_rad_s);

// Commutation ripple: torque/back-EMF constant K (1 + a cos(n rotor_angle)); the same constant
// in torque and EMF keeps the electromechanical conversion lossless.
double motor_constant_with_ripple(const MotorParams& motor, double rotor_angle_rad);

// Frequency [Hz] of that ripple at a drum speed relative to the frame [rpm]: segments x gear ratio
// x rpm / 60 (the rotor turns gear_ratio times per drum revolution). Precondition: speed >= 0.
double commutator_ripple_frequency_hz(const DriveParams& drive, double drum_speed_rpm);

// Armature: L di/dt = V - R i - K_eff omega_rotor.
double armature_current_rate_A_s(const MotorParams& motor, double voltage_V, double current_A,
                                 double back_emf_V);

// PI speed controller on voltage with back-calculation anti-windup:
// V_cmd = Kp e + Ki z, V = clamp(V_cmd, +-V_lim), z' = e + (V - V_cmd) / (Ki T_aw).
struct PiOutput {
  double voltage_V = 0.0;
  double integral_rate_rad_s = 0.0;  // z'
  bool limited = false;
};
PiOutput pi_speed_controller(const ControllerParams& controller, double setpoint_rad_s,
                             double measured_rad_s, double integral_rad);

// Base (floor) acceleration of the sinusoidal vibration at time t, (a_x, a_z), m/s^2.
Eigen::Vector2d base_vibration_acceleration_m_s2(const BaseVibrationParams& vibration,
                                                  double time_s);

// Moment about the pivot of the pseudo-forces -m a_base on masses with current first moment S
// (about the pivot, world axes): M = a_z S_x - a_x S_z.
double base_excitation_moment_Nm(const Eigen::Vector2d& current_first_moment_kg_m,
                                 const Eigen::Vector2d& base_acceleration_m_s2);

// Imperfection: effective mass-radius product mr at angle psi = theta + n phi + phase, turning at
// omega_u = n phi'. Force on the drum: mr omega_u^2 e_hat - m g z_hat (static weight excluded,
// it is part of the drum); e_hat = rotate_about_y((1, 0), psi). Returns its moment about the pivot
// (drum centre at d from the pivot, current) and about the drum axis.
struct ImperfectionLoad {
  double moment_about_pivot_Nm = 0.0;
  double torque_about_drum_axis_Nm = 0.0;
};
// Frequency [Hz] of the imperfection's load at a drum speed [rpm]: harmonic x rpm / 60 (the
// paper's empty-cylinder "wobble"). Precondition: speed >= 0.
double wobble_frequency_hz(const ImperfectionParams& imperfection, double drum_speed_rpm);

ImperfectionLoad imperfection_load(const ImperfectionParams& imperfection, double gravity_m_s2,
                                   double frame_angle_rad, double drum_angle_rad,
                                   double drum_omega_rad_s,
                                   const Eigen::Vector2d& centre_from_pivot_m);

}  // namespace vgdr::rig
