// Derived quantities of the rig as pure functions of RigParams: masses and inertias of the parts
// (parallel-axis theorem about the pivot), the resolved load-cell stiffness/damping, the static
// equilibrium and load, the frame mode frequency, and the counterweight helper. SI units.
#pragma once
#include <Eigen/Core>
#include <Eigen/Dense>
#include <optional>

#include "rig/params.h"
#include "rig/types.h"

namespace vgdr::rig {

struct DrumMassProperties {
  double mass_kg = 0.0;             // tube + 2 end plates
  double spin_inertia_kg_m2 = 0.0;  // about the drum axis
  double inner_radius_m = 0.0;
  double inner_depth_m = 0.0;       // between the end plates
};
DrumMassProperties drum_mass_properties(const DrumParams& drum);

// Mass properties of everything that moves with the frame, about the pivot, at theta = 0.
// "Locked" = drive train held to the frame (rotor and drum spin inertia move with it).
struct FrameMassProperties {
  double mass_kg = 0.0;                                        // excl. lumped bed
  Eigen::Vector2d first_moment_kg_m = Eigen::Vector2d::Zero(); // sum m (r - pivot), excl. bed
  Eigen::Vector2d lumped_bed_first_moment_kg_m = Eigen::Vector2d::Zero();
  double body_inertia_kg_m2 = 0.0;   // I0: all frame-borne parts (incl. lumped bed) about the
                                     // pivot, WITHOUT the drum and rotor spin inertias
  double drum_spin_inertia_kg_m2 = 0.0;
  double rotor_spin_inertia_kg_m2 = 0.0;
  double locked_inertia_kg_m2 = 0.0;  // I0 + J_drum + (motor on frame ? J_rotor : 0)
};
FrameMassProperties frame_mass_properties(const RigParams& params);

// Frame moment of inertia about the pivot with the drive locked (the frame mode's inertia).
double frame_inertia_about_pivot(const RigParams& params);

// Generalised mass matrix for q = (theta, rotor angle, drum angle relative to the frame). The
// rotor angle is relative to the frame when the motor is on the frame, absolute otherwise.
Eigen::Matrix3d generalised_mass_matrix(const RigParams& params);

// Load-cell stiffness (N/m) and damping (N s/m): the given stiffness, or the one that puts the
// locked frame mode (empty drum, lumped bed if enabled) at target_mode_frequency_hz; damping from
// damping_ratio on that mode.
struct LoadCellResolved {
  double stiffness_N_m = 0.0;
  double damping_N_s_m = 0.0;
};
LoadCellResolved resolve_load_cell(const RigParams& params);

// Static equilibrium with a constant bed load, the drive at its steady state (motor off the
// frame: the steady shaft torque acts on the frame; locked: shaft unstressed at theta = 0), and
// the imperfection / base vibration averaged out (zero mean).
struct StaticEquilibrium {
  double frame_angle_rad = 0.0;
  double load_N = 0.0;                   // load-cell force
  double stiffness_about_pivot_Nm_rad = 0.0;  // -dM/dtheta (incl. gravitational stiffness)
  double moment_gravity_Nm = 0.0;
  double moment_bed_Nm = 0.0;
  double moment_drive_Nm = 0.0;
  double moment_load_cell_Nm = 0.0;
};
StaticEquilibrium static_equilibrium(const RigParams& params, const BedLoad& bed = {});
double static_load_N(const RigParams& params, const BedLoad& bed = {});

// Steady shaft torque on the drum at the set speed: drum-bearing friction minus the bed's (and the
// lumped bed's) drum-axis torque. Zero when the drive is disabled.
double steady_shaft_torque_Nm(const RigParams& params, const BedLoad& bed,
                             double frame_angle_rad = 0.0);

// Undamped frame-mode frequency sqrt(K / I_locked) / 2pi at the static equilibrium, Hz.
double mode_frequency_hz(const RigParams& params, const BedLoad& bed = {});

// Load-cell stiffness [N/m] that puts the loaded frame mode at target_mode_hz: the k for which
// sqrt(K(k) / (I_locked + added_inertia_kg_m2)) / 2pi = target_mode_hz, with K = -dM/dtheta at the
// static equilibrium with `bed` (for added_inertia_kg_m2 = 0 this is exactly what mode_frequency_hz
// reports for the rig with that stiffness). added_inertia_kg_m2: e.g. the bed's moment of inertia
// about the pivot [kg m^2], >= 0. params.load_cell.stiffness_N_m / target_mode_frequency_hz are ignored.
// Throws std::invalid_argument when target_mode_hz is not finite and > 0, added_inertia_kg_m2 < 0, or
// no positive stiffness reaches the target (gravity alone already stiffer than the target).
double load_cell_stiffness_for_mode_hz(const RigParams& params, double target_mode_hz, const BedLoad& bed = {},
                                       double added_inertia_kg_m2 = 0.0);

// Load-cell stiffness [N/m] that puts the loaded frame mode (what mode_frequency_hz reports with the
// bed's static load, static_bed_load) at target_mode_hz for the rig carrying a rigid bed of
// bed_mass_kg [kg] with its centre of mass at bed_com_position_m (world) [m]. With
// counterweight_preload_fraction the counterweight is first chosen for that bed as a run chooses it
// (choose_counterweight); without, params' counterweight is kept. The bed's own inertia is not added
// (mode_frequency_hz does not include it either). Throws std::invalid_argument from
// choose_counterweight and load_cell_stiffness_for_mode_hz.
double load_cell_stiffness_for_loaded_mode_hz(RigParams params, double target_mode_hz, double bed_mass_kg,
                                              const Eigen::Vector3d& bed_com_position_m,
                                              std::optional<double> counterweight_preload_fraction);

// Counterweight mass (kg, at counterweight.body.position_m) that puts the static load with a bed
// of bed_mass_kg whose centre of mass is at bed_com_position_m (world; y ignored) at
// target_fraction_of_range * load_cell.range_N. Throws std::invalid_argument if that would need a
// negative mass or the fraction is outside (0, 1).
double choose_counterweight(const RigParams& params, double bed_mass_kg,
                            const Eigen::Vector3d& bed_com_position_m,
                            double target_fraction_of_range);

// BedLoad of a rigid bed of given mass and COM (world) in static equilibrium (weight only).
BedLoad static_bed_load(const RigParams& params, double bed_mass_kg,
                        const Eigen::Vector3d& bed_com_position_m);

}  // namespace vgdr::rig
