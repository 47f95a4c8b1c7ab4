// Parameters of the GDR instrument model (rig/). SI units throughout; rpm only in `speed_rpm` and
// `max_speed_rpm`. Field names are the intended TOML keys (section.field), e.g. the load-cell
// stiffness is `load_cell.stiffness_N_m`; validate() names fields exactly so.
//
// Frames: world z up (gravity -z), drum axis along +y, the cross-section is the x-z plane. World
// origin = the drum centre when the frame angle theta = 0. In-plane positions are Eigen::Vector2d
// holding (x, z) in metres, world coordinates at theta = 0 (the unloaded reference configuration);
// they rotate rigidly with the frame about the pivot. Defaults and their sources: docs/rig-model.md.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "dsp/units.h"

namespace vgdr::rig {

// A rectangular solid carried by the frame: mass, cross-section in the x-z plane, centre position.
// Centroidal moment of inertia about y: m (a^2 + c^2) / 12.
struct BoxPart {
  double mass_kg = 1.0;
  double size_x_m = 0.05;                          // extent along x
  double size_z_m = 0.05;                          // extent along z
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // centre (x, z)
};

// A solid cylinder with its axis parallel to y (motor housing, counterweight disc).
// Centroidal moment of inertia about y: m r^2 / 2.
struct CylinderPart {
  double mass_kg = 1.0;
  double radius_m = 0.03;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // axis position (x, z)
};

// The drum: a Plexiglas tube closed by two end plates (discs of the outer diameter), centred on the
// world origin. Paper: 8 in. diameter, 10 in. deep, Plexiglas.
struct DrumParams {
  double outer_diameter_m = 0.2032;        // 8 in.
  double depth_m = 0.254;                  // 10 in., tube length (end plates are inside it)
  double wall_thickness_m = 0.00635;       // 1/4 in. tube wall
  double end_plate_thickness_m = 0.00635;  // 1/4 in. plates
  double density_kg_m3 = 1190.0;           // PMMA
  double bearing_friction_Nm_s = 2.0e-3;   // viscous drum-bearing torque per rad/s (relative to frame)
};

// The pivoted frame and the parts rigidly fixed to it (besides drum, drive, counterweight).
struct FrameParams {
  Eigen::Vector2d pivot_position_m{-0.15, -0.14};  // pivot axis (x, z), parallel to y
  BoxPart base_plate{2.2, 0.52, 0.008, {0.06, -0.14}};   // aluminium plate 520 x 200 x 8 mm
  BoxPart uprights{1.2, 0.04, 0.13, {0.0, -0.075}};      // two bearing uprights, combined
  BoxPart bearings{0.5, 0.04, 0.04, {0.0, 0.0}};         // two pillow blocks on the drum axis
};

// Adjustable counterweight: mass at an adjustable position (the arm is its distance from the
// pivot); placed on the far side of the pivot from the load cell it lowers the static preload.
struct CounterweightParams {
  CylinderPart body{5.0, 0.035, {-0.40, -0.14}};  // steel disc, ~0.25 m behind the pivot
};

// The load cell: a stiff vertical spring-damper between the base (ground) and a contact point on
// the frame; compression-positive force. Exactly one of stiffness_N_m / target_mode_frequency_hz
// must be set: the other is derived (rig/statics.h). Damping is a ratio of the frame mode.
struct LoadCellParams {
  Eigen::Vector2d contact_position_m{0.25, -0.14};  // contact point on the frame (x, z)
  std::optional<double> stiffness_N_m;              // spring rate, N/m
  std::optional<double> target_mode_frequency_hz = 20.0;  // undamped frame mode, Hz
  double damping_ratio = 0.05;   // of the locked-drive frame mode, dimensionless, [0, 1)
  double range_N = 22.24;        // rated capacity (5 lb), compression; |F| beyond it saturates
  double noise_sigma_N = 2.0e-3; // white electrical noise added to the reading, N (0 = off)
};

// Data acquisition: ADC mapping [input_min_N, input_max_N] to counts [0, 2^bits - 1].
struct AdcParams {
  int bits = 16;
  double input_min_N = 0.0;
  double input_max_N = 22.24;
  double sample_rate_hz = 2000.0;
};

struct MotorParams {
  double armature_resistance_ohm = 7.5;
  double armature_inductance_H = 0.02;
  double torque_constant_Nm_A = 0.45;   // = back-EMF constant, V s/rad
  double rotor_inertia_kg_m2 = 1.5e-4;
  double viscous_loss_Nm_s = 1.0e-4;    // rotor viscous torque per rad/s
  double max_speed_rpm = 2500.0;        // paper: 2500 rpm max
  double rated_power_W = 190.0;         // paper: 190 W (documentation; not used in dynamics)
  int n_commutator_segments = 24;       // torque ripple periods per motor revolution
  double ripple_relative_amplitude = 0.02;  // relative modulation of the torque/EMF constant
  CylinderPart housing{2.4, 0.045, {0.02, 0.0}};  // stator housing (mass incl. rotor) position
};

struct ControllerParams {
  bool enabled = true;                 // false: no supply, armature short-circuited (V = 0)
  double proportional_V_s_rad = 100.0; // volts per rad/s of drum-referred speed error
  double integral_V_rad = 2000.0;      // volts per rad of integrated error
  double anti_windup_time_s = 0.05;    // back-calculation tracking time constant
  double voltage_limit_V = 130.0;      // supply: |V| <= 130 V (paper: 130 V DC motor)
};

struct ShaftParams {
  double stiffness_Nm_rad = 60.0;  // torsional stiffness of the flexible shaft
  double damping_Nm_s = 0.35;      // torsional damping of the flexible shaft
};

struct DriveParams {
  bool enabled = true;         // false: self-locking worm gear holds drum and rotor to the frame
  bool motor_on_frame = true;  // stator and gearbox on the frame (paper) or on the ground
  double speed_rpm = 15.0;     // drum speed set point (relative to the frame)
  double gear_ratio = 80.0;    // motor revolutions per drum revolution
  MotorParams motor;
  ControllerParams controller;
  ShaftParams shaft;
  BoxPart gearbox{0.7, 0.08, 0.08, {0.0, 0.0}};  // gearbox housing on the drive end
};

// Drum imperfection: an effective mass-radius product m_u r_u turning at `harmonic` times the
// drum angle (harmonic 2: once every half revolution, as the paper's empty-cylinder peak).
struct ImperfectionParams {
  bool enabled = true;
  double unbalance_kg_m = 2.0e-3;  // m_u r_u
  int harmonic = 2;
  double phase_rad = 0.0;
};

// Sinusoidal base (floor) acceleration applied to the frame as base excitation.
struct BaseVibrationParams {
  bool enabled = true;
  double frequency_hz = 180.0;
  double vertical_amplitude_m_s2 = 0.5;
  double horizontal_amplitude_m_s2 = 0.0;
};

// Broadband floor vibration: vertical base acceleration, Gaussian, independent per sample
// interval and held over it (zero-order hold on the ADC sample grid).
struct FloorNoiseParams {
  bool enabled = true;
  double sigma_m_s2 = 0.05;
};

// Rigid lumped bed for rig-only tests: a point mass fixed in the drum cross-section (not turning
// with the drum); the rig then adds its weight, inertia and its drum-axis torque itself.
struct LumpedBedParams {
  bool enabled = false;
  double mass_kg = 1.5;
  Eigen::Vector2d position_m{0.03, -0.04};  // (x, z) relative to the drum centre
};

struct IntegratorParams {
  bool use_bdf = false;  // false: Adams-Moulton + fixed-point; true: BDF + dense Newton
  double rtol = 1.0e-6;  // relative tolerance of the frame states (theta, theta')
  double atol = 1.0e-6;  // of the frame states, times each state's characteristic magnitude
  double drive_rtol = 1.0e-4;  // relative tolerance of the drive-train states
  double drive_atol = 1.0e-4;  // absolute tolerance of the drive-train states (scaled)
  double max_step_s = 1.0e-3;
};

struct RigParams {
  DrumParams drum;
  FrameParams frame;
  CounterweightParams counterweight;
  LoadCellParams load_cell;
  AdcParams adc;
  DriveParams drive;
  ImperfectionParams imperfection;
  BaseVibrationParams base_vibration;
  FloorNoiseParams floor_noise;
  LumpedBedParams lumped_bed;
  IntegratorParams integrator;
  double gravity_m_s2 = kStandardGravity_m_s2;  // a scenario sets it from dem.gravity_m_s2
};

// Throws std::invalid_argument naming the first offending field (e.g. "load_cell.stiffness_N_m =
// -1 must be > 0"). Checks finiteness, signs, ranges, geometry (load cell on the positive-x side
// of the pivot), exactly-one-of stiffness/target frequency, and that speed_rpm * gear_ratio is
// within the motor's max speed and supply voltage.
void validate(const RigParams& params);

}  // namespace vgdr::rig
