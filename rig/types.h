// Data exchanged between the rig model and its users (coupling/, scenarios/). SI units, world frame.
#pragma once
#include <Eigen/Core>
#include <cstdint>

namespace vgdr::rig {

// The load the bed exerts on the drum walls, held constant (zero-order hold) until the next
// RigModel::set_bed_load. The wall forces of a bed in static equilibrium already contain its
// weight, so the bed's static moment is in moment_about_pivot_Nm; the rig adds no bed weight of its
// own (except the optional lumped bed, params.lumped_bed, which is separate from this struct).
struct BedLoad {
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();  // total force of the bed on the walls, world
  double moment_about_pivot_Nm = 0.0;      // y-moment of the wall forces about the pivot axis
  double torque_about_drum_axis_Nm = 0.0;  // y-moment of the wall forces about the drum axis
  double bed_mass_kg = 0.0;                // bookkeeping only (not used in the dynamics)
  bool operator==(const BedLoad&) const = default;
};

// One load-cell sample (at the ADC sample rate) with the moment balance about the pivot:
// frame_inertia * frame_alpha = gravity + bed + drive + load_cell + base + imperfection.
struct RigSample {
  double time_s = 0.0;
  double load_N = 0.0;        // load-cell force incl. electrical noise, before the ADC
  double load_true_N = 0.0;   // noise-free spring + damper force (compression positive)
  double load_adc_N = 0.0;    // counts converted back to N (quantised and clipped)
  std::int32_t counts = 0;    // ADC output, clipped to [0, 2^bits - 1]
  bool saturated = false;     // load_N outside the ADC input range or |load_N| > load_cell.range_N
  double drum_angle_rad = 0.0;    // relative to the frame
  double drum_omega_rad_s = 0.0;  // relative to the frame
  double motor_omega_rad_s = 0.0; // rotor relative to its stator
  double motor_current_A = 0.0;
  double motor_voltage_V = 0.0;
  double frame_angle_rad = 0.0;
  double frame_omega_rad_s = 0.0;
  double frame_alpha_rad_s2 = 0.0;
  double shaft_torque_Nm = 0.0;   // flexible-shaft torque on the drum
  // Moment balance about the pivot, N m (y-components):
  double moment_gravity_Nm = 0.0;      // weights of frame, drum, drive parts, counterweight
  double moment_bed_Nm = 0.0;          // BedLoad moment + lumped-bed weight (if enabled)
  double moment_drive_Nm = 0.0;        // drive reaction: shaft torque (motor off frame) minus
                                       // the relative spin accelerations of rotor and drum
  double moment_load_cell_Nm = 0.0;
  double moment_base_Nm = 0.0;         // base-excitation (pseudo-force) moment
  double moment_imperfection_Nm = 0.0; // unbalance: weight + centrifugal force
};

// Pose of the drum for the wall geometry. rotation = world-from-drum-body: rotation by the frame
// angle theta about y, then by the drum angle phi about y (= rotation by theta + phi about y).
struct DrumPose {
  Eigen::Vector3d drum_centre_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();  // (0, theta' + phi', 0)
  Eigen::Vector3d centre_velocity_m_s = Eigen::Vector3d::Zero();
  double drum_angle_rad = 0.0;
  double drum_omega_rad_s = 0.0;
  double frame_angle_rad = 0.0;
  double frame_omega_rad_s = 0.0;
};

}  // namespace vgdr::rig
