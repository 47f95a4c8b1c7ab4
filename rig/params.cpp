#include "rig/params.h"

#include "dsp/format.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace vgdr::rig {
namespace {

void positive(const std::string& field, double v) {
  if (!(std::isfinite(v) && v > 0.0)) throw_invalid_value(field, v, "finite and > 0");
}
void non_negative(const std::string& field, double v) {
  if (!(std::isfinite(v) && v >= 0.0)) throw_invalid_value(field, v, "finite and >= 0");
}
void finite(const std::string& field, double v) {
  if (!std::isfinite(v)) throw_invalid_value(field, v, "finite");
}
void finite(const std::string& field, const Eigen::Vector2d& v) {
  finite(field + ".x", v.x());
  finite(field + ".z", v.y());
}

void check_box(const std::string& name, const BoxPart& b) {
  non_negative(name + ".mass_kg", b.mass_kg);
  non_negative(name + ".size_x_m", b.size_x_m);
  non_negative(name + ".size_z_m", b.size_z_m);
  finite(name + ".position_m", b.position_m);
}
void check_cylinder(const std::string& name, const CylinderPart& c) {
  non_negative(name + ".mass_kg", c.mass_kg);
  non_negative(name + ".radius_m", c.radius_m);
  finite(name + ".position_m", c.position_m);
}

void check_drum(const DrumParams& d) {
  positive("drum.outer_diameter_m", d.outer_diameter_m);
  positive("drum.depth_m", d.depth_m);
  positive("drum.wall_thickness_m", d.wall_thickness_m);
  if (!(d.wall_thickness_m < 0.5 * d.outer_diameter_m))
    throw_invalid_value("drum.wall_thickness_m", d.wall_thickness_m, "< drum.outer_diameter_m / 2");
  positive("drum.end_plate_thickness_m", d.end_plate_thickness_m);
  if (!(2.0 * d.end_plate_thickness_m < d.depth_m))
    throw_invalid_value("drum.end_plate_thickness_m", d.end_plate_thickness_m, "< drum.depth_m / 2");
  positive("drum.density_kg_m3", d.density_kg_m3);
  non_negative("drum.bearing_friction_Nm_s", d.bearing_friction_Nm_s);
}

// The frame's parts, the counterweight and the load cell on the +x side of the pivot.
void check_frame_and_load_cell(const RigParams& p) {
  finite("frame.pivot_position_m", p.frame.pivot_position_m);
  check_box("frame.base_plate", p.frame.base_plate);
  check_box("frame.uprights", p.frame.uprights);
  check_box("frame.bearings", p.frame.bearings);
  check_cylinder("counterweight.body", p.counterweight.body);

  const LoadCellParams& lc = p.load_cell;
  finite("load_cell.contact_position_m", lc.contact_position_m);
  const double lever = lc.contact_position_m.x() - p.frame.pivot_position_m.x();
  if (!(lever > 0.0))
    throw_invalid_value("load_cell.contact_position_m.x", lc.contact_position_m.x(),
         "> frame.pivot_position_m.x (load cell on the +x side of the pivot)");
  if (lc.stiffness_N_m && lc.target_mode_frequency_hz)
    throw std::invalid_argument(
        "load_cell.stiffness_N_m and load_cell.target_mode_frequency_hz are both set: give "
        "exactly one of them");
  if (!lc.stiffness_N_m && !lc.target_mode_frequency_hz)
    throw std::invalid_argument(
        "load_cell.stiffness_N_m and load_cell.target_mode_frequency_hz are both unset: give "
        "exactly one of them");
  if (lc.stiffness_N_m) positive("load_cell.stiffness_N_m", *lc.stiffness_N_m);
  if (lc.target_mode_frequency_hz)
    positive("load_cell.target_mode_frequency_hz", *lc.target_mode_frequency_hz);
  if (!(std::isfinite(lc.damping_ratio) && lc.damping_ratio >= 0.0 && lc.damping_ratio < 1.0))
    throw_invalid_value("load_cell.damping_ratio", lc.damping_ratio, "in [0, 1)");
  positive("load_cell.range_N", lc.range_N);
  non_negative("load_cell.noise_sigma_N", lc.noise_sigma_N);
}

void check_adc(const AdcParams& adc) {
  if (!(adc.bits >= 1 && adc.bits <= 30)) throw_invalid_value("adc.bits", adc.bits, "in [1, 30]");
  finite("adc.input_min_N", adc.input_min_N);
  finite("adc.input_max_N", adc.input_max_N);
  if (!(adc.input_max_N > adc.input_min_N))
    throw_invalid_value("adc.input_max_N", adc.input_max_N, "> adc.input_min_N");
  positive("adc.sample_rate_hz", adc.sample_rate_hz);
}

// Motor, gearbox, controller and shaft, and a speed the motor and the supply can reach.
void check_drive(const DriveParams& dr) {
  const MotorParams& m = dr.motor;
  positive("drive.gear_ratio", dr.gear_ratio);
  positive("drive.motor.armature_resistance_ohm", m.armature_resistance_ohm);
  positive("drive.motor.armature_inductance_H", m.armature_inductance_H);
  positive("drive.motor.torque_constant_Nm_A", m.torque_constant_Nm_A);
  positive("drive.motor.rotor_inertia_kg_m2", m.rotor_inertia_kg_m2);
  non_negative("drive.motor.viscous_loss_Nm_s", m.viscous_loss_Nm_s);
  positive("drive.motor.max_speed_rpm", m.max_speed_rpm);
  non_negative("drive.motor.rated_power_W", m.rated_power_W);
  if (!(m.n_commutator_segments >= 1))
    throw_invalid_value("drive.motor.n_commutator_segments", m.n_commutator_segments, ">= 1");
  if (!(std::isfinite(m.ripple_relative_amplitude) && m.ripple_relative_amplitude >= 0.0 &&
        m.ripple_relative_amplitude < 1.0))
    throw_invalid_value("drive.motor.ripple_relative_amplitude", m.ripple_relative_amplitude, "in [0, 1)");
  check_cylinder("drive.motor.housing", m.housing);
  check_box("drive.gearbox", dr.gearbox);
  const ControllerParams& c = dr.controller;
  non_negative("drive.controller.proportional_V_s_rad", c.proportional_V_s_rad);
  non_negative("drive.controller.integral_V_rad", c.integral_V_rad);
  positive("drive.controller.anti_windup_time_s", c.anti_windup_time_s);
  positive("drive.controller.voltage_limit_V", c.voltage_limit_V);
  positive("drive.shaft.stiffness_Nm_rad", dr.shaft.stiffness_Nm_rad);
  non_negative("drive.shaft.damping_Nm_s", dr.shaft.damping_Nm_s);

  finite("drive.speed_rpm", dr.speed_rpm);
  const double motor_rpm = std::abs(dr.speed_rpm) * dr.gear_ratio;
  if (motor_rpm > m.max_speed_rpm) {
    throw_invalid_value("drive.speed_rpm", dr.speed_rpm,
         "within the motor's reach: |speed_rpm| * drive.gear_ratio (" + format_number(motor_rpm) +
             " rpm) <= drive.motor.max_speed_rpm (" + format_number(m.max_speed_rpm) + " rpm)");
  }
  const double omega_motor = motor_rpm * 2.0 * 3.14159265358979323846 / 60.0;
  if (m.torque_constant_Nm_A * omega_motor > c.voltage_limit_V) {
    throw_invalid_value("drive.speed_rpm", dr.speed_rpm,
         "reachable with the supply: back-EMF " + format_number(m.torque_constant_Nm_A * omega_motor) +
             " V <= drive.controller.voltage_limit_V (" + format_number(c.voltage_limit_V) + " V)");
  }
}

// Imperfection, base vibration, floor noise and the lumped bed.
void check_disturbances_and_lumped_bed(const RigParams& p) {
  const ImperfectionParams& im = p.imperfection;
  non_negative("imperfection.unbalance_kg_m", im.unbalance_kg_m);
  if (!(im.harmonic >= 1)) throw_invalid_value("imperfection.harmonic", im.harmonic, ">= 1");
  finite("imperfection.phase_rad", im.phase_rad);

  const BaseVibrationParams& bv = p.base_vibration;
  positive("base_vibration.frequency_hz", bv.frequency_hz);
  finite("base_vibration.vertical_amplitude_m_s2", bv.vertical_amplitude_m_s2);
  finite("base_vibration.horizontal_amplitude_m_s2", bv.horizontal_amplitude_m_s2);
  non_negative("floor_noise.sigma_m_s2", p.floor_noise.sigma_m_s2);

  positive("lumped_bed.mass_kg", p.lumped_bed.mass_kg);
  finite("lumped_bed.position_m", p.lumped_bed.position_m);
}

void check_integrator(const IntegratorParams& in) {
  if (!(std::isfinite(in.rtol) && in.rtol >= 1e-14 && in.rtol <= 1e-2))
    throw_invalid_value("integrator.rtol", in.rtol, "in [1e-14, 1e-2]");
  if (!(std::isfinite(in.atol) && in.atol > 0.0 && in.atol <= 1e-2))
    throw_invalid_value("integrator.atol", in.atol, "in (0, 1e-2]");
  if (!(std::isfinite(in.drive_rtol) && in.drive_rtol >= 1e-14 && in.drive_rtol <= 1e-1))
    throw_invalid_value("integrator.drive_rtol", in.drive_rtol, "in [1e-14, 1e-1]");
  if (!(std::isfinite(in.drive_atol) && in.drive_atol > 0.0 && in.drive_atol <= 1e-1))
    throw_invalid_value("integrator.drive_atol", in.drive_atol, "in (0, 1e-1]");
  positive("integrator.max_step_s", in.max_step_s);
}

}  // namespace

void validate(const RigParams& p) {
  positive("gravity_m_s2", p.gravity_m_s2);
  check_drum(p.drum);
  check_frame_and_load_cell(p);
  check_adc(p.adc);
  check_drive(p.drive);
  check_disturbances_and_lumped_bed(p);
  check_integrator(p.integrator);
}

}  // namespace vgdr::rig
