#include "scenarios/schema/rig_schema.h"

namespace vgdr::scenarios {
namespace {
const Range kPos = Range::positive();
const Range kNonNeg = Range::non_negative();
const Range kAny{};
const Range kDuration = Range::positive_up_to(kMaxSimulatedDuration_s);
const Range kRate = Range::positive_up_to(kMaxRate_hz);

void bind_box(TableReader t, rig::BoxPart& b, std::string_view what) {
  const std::string w(what);
  t.number("mass_kg", b.mass_kg, kPos, "kg", "mass of the " + w);
  t.number("size_x_m", b.size_x_m, kPos, "m", "extent of the " + w + " along x");
  t.number("size_z_m", b.size_z_m, kPos, "m", "extent of the " + w + " along z");
  t.point_xz("position_m", b.position_m.x(), b.position_m.y(), kAny, "m",
             "centre of the " + w + " (x, z), world frame at frame angle 0");
  t.finish();
}

void bind_cylinder(TableReader t, rig::CylinderPart& c, std::string_view what) {
  const std::string w(what);
  t.number("mass_kg", c.mass_kg, kPos, "kg", "mass of the " + w);
  t.number("radius_m", c.radius_m, kPos, "m", "radius of the " + w + " (solid cylinder, axis along y)");
  t.point_xz("position_m", c.position_m.x(), c.position_m.y(), kAny, "m", "axis position of the " + w + " (x, z)");
  t.finish();
}

// [rig.drum]: the drum tube and its bearings.
void bind_drum(TableReader t, rig::DrumParams& drum) {
  t.number("outer_diameter_m", drum.outer_diameter_m, kPos, "m", "drum outer diameter (paper: 8 in.)");
  t.number("depth_m", drum.depth_m, kPos, "m", "drum tube length (paper: 10 in.)");
  t.number("wall_thickness_m", drum.wall_thickness_m, kPos, "m", "tube wall thickness");
  t.number("end_plate_thickness_m", drum.end_plate_thickness_m, kPos, "m", "end plate thickness");
  t.number("density_kg_m3", drum.density_kg_m3, kPos, "kg/m^3", "drum material density (PMMA)");
  t.number("bearing_friction_Nm_s", drum.bearing_friction_Nm_s, kNonNeg, "N m s/rad",
           "viscous drum-bearing torque per rad/s");
  t.finish();
}

// [rig.frame]: the pivoted frame: pivot and parts.
void bind_frame(TableReader t, rig::FrameParams& frame) {
  t.point_xz("pivot_position_m", frame.pivot_position_m.x(), frame.pivot_position_m.y(), kAny, "m",
             "pivot axis (x, z) relative to the drum centre");
  bind_box(t.table("base_plate"), frame.base_plate, "frame base plate");
  bind_box(t.table("uprights"), frame.uprights, "bearing uprights (combined)");
  bind_box(t.table("bearings"), frame.bearings, "drum bearings (combined)");
  t.finish();
}

// [rig.load_cell]: the load cell (spring, damping, range, noise).
void bind_load_cell(TableReader t, rig::LoadCellParams& load_cell) {
  t.point_xz("contact_position_m", load_cell.contact_position_m.x(), load_cell.contact_position_m.y(), kAny,
             "m", "load-cell contact point on the frame (x, z)");
  const bool has_k = t.has("stiffness_N_m");
  const bool has_f = t.has("target_mode_frequency_hz");
  if (!t.documenting() && has_k && !has_f) load_cell.target_mode_frequency_hz.reset();
  t.optional_number("stiffness_N_m", load_cell.stiffness_N_m, kPos, "N/m",
                    "load-cell spring rate; give this OR target_mode_frequency_hz");
  t.optional_number("target_mode_frequency_hz", load_cell.target_mode_frequency_hz, kRate, "Hz",
                    "frame mode frequency the stiffness is derived from");
  t.number("damping_ratio", load_cell.damping_ratio, Range{0.0, 1.0, true, false}, "",
           "damping ratio of the frame mode");
  t.number("range_N", load_cell.range_N, kPos, "N", "rated capacity (5 lb = 22.24 N); beyond it: saturated");
  t.number("noise_sigma_N", load_cell.noise_sigma_N, kNonNeg, "N", "white electrical noise SD (0 = off)");
  t.finish();
}

// [rig.adc]: the load-cell ADC.
void bind_adc(TableReader t, rig::AdcParams& adc) {
  t.integer("bits", adc.bits, 1, 31, "ADC resolution");
  t.number("input_min_N", adc.input_min_N, kAny, "N", "load mapped to count 0");
  t.number("input_max_N", adc.input_max_N, kAny, "N", "load mapped to the highest count");
  t.number("sample_rate_hz", adc.sample_rate_hz, kRate, "Hz", "load-cell sampling rate (paper: 2000 Hz)");
  t.finish();
}

// [rig.drive]: motor, controller, shaft and gearbox.
void bind_drive(TableReader d, rig::DriveParams& drive) {
  d.boolean("enabled", drive.enabled, "false: the drum is locked to the frame (no drive dynamics)");
  d.boolean("motor_on_frame", drive.motor_on_frame,
            "true: motor and gearbox ride on the frame (their reaction torque stays inside the frame)");
  d.number("gear_ratio", drive.gear_ratio, kPos, "", "motor revolutions per drum revolution");
  {
    auto m = d.table("motor");
    auto& mo = drive.motor;
    m.number("armature_resistance_ohm", mo.armature_resistance_ohm, kPos, "ohm", "armature resistance");
    m.number("armature_inductance_H", mo.armature_inductance_H, kPos, "H", "armature inductance");
    m.number("torque_constant_Nm_A", mo.torque_constant_Nm_A, kPos, "N m/A", "torque = back-EMF constant");
    m.number("rotor_inertia_kg_m2", mo.rotor_inertia_kg_m2, kPos, "kg m^2", "rotor moment of inertia");
    m.number("viscous_loss_Nm_s", mo.viscous_loss_Nm_s, kNonNeg, "N m s/rad", "rotor viscous loss");
    m.number("max_speed_rpm", mo.max_speed_rpm, kPos, "rpm", "motor speed limit (paper: 2500 rpm)");
    m.number("rated_power_W", mo.rated_power_W, kPos, "W", "rated power (paper: 190 W; documentation)");
    m.integer("n_commutator_segments", mo.n_commutator_segments, 1, 1000, "torque ripple periods per motor revolution");
    m.number("ripple_relative_amplitude", mo.ripple_relative_amplitude, Range{0.0, 1.0, true, false}, "",
             "relative commutation ripple of the motor constant");
    bind_cylinder(m.table("housing"), mo.housing, "motor housing");
    m.finish();
  }
  {
    auto c = d.table("controller");
    auto& co = drive.controller;
    c.boolean("enabled", co.enabled, "false: no supply, armature short-circuited");
    c.number("proportional_V_s_rad", co.proportional_V_s_rad, kNonNeg, "V s/rad", "PI proportional gain");
    c.number("integral_V_rad", co.integral_V_rad, kNonNeg, "V/rad", "PI integral gain");
    c.number("anti_windup_time_s", co.anti_windup_time_s, kDuration, "s", "back-calculation time constant");
    c.number("voltage_limit_V", co.voltage_limit_V, kPos, "V", "supply voltage limit (paper: 130 V)");
    c.finish();
  }
  {
    auto s = d.table("shaft");
    s.number("stiffness_Nm_rad", drive.shaft.stiffness_Nm_rad, kPos, "N m/rad", "flexible shaft stiffness");
    s.number("damping_Nm_s", drive.shaft.damping_Nm_s, kNonNeg, "N m s/rad", "flexible shaft damping");
    s.finish();
  }
  bind_box(d.table("gearbox"), drive.gearbox, "gearbox housing");
  d.finish();
}

// [rig.imperfection]: the drum-locked unbalance.
void bind_imperfection(TableReader t, rig::ImperfectionParams& imperfection) {
  t.boolean("enabled", imperfection.enabled, "drum-locked unbalance on/off");
  t.number("unbalance_kg_m", imperfection.unbalance_kg_m, kNonNeg, "kg m", "unbalance mass x radius");
  t.integer("harmonic", imperfection.harmonic, 1, 100, "cycles per drum revolution (paper: 2)");
  t.number("phase_rad", imperfection.phase_rad, kAny, "rad", "phase of the unbalance");
  t.finish();
}

// [rig.base_vibration]: the sinusoidal floor vibration.
void bind_base_vibration(TableReader t, rig::BaseVibrationParams& base_vibration) {
  t.boolean("enabled", base_vibration.enabled, "sinusoidal floor vibration on/off");
  t.number("frequency_hz", base_vibration.frequency_hz, kRate, "Hz", "vibration frequency (paper: ~180 Hz)");
  t.number("vertical_amplitude_m_s2", base_vibration.vertical_amplitude_m_s2, kNonNeg, "m/s^2",
           "vertical base acceleration amplitude");
  t.number("horizontal_amplitude_m_s2", base_vibration.horizontal_amplitude_m_s2, kNonNeg, "m/s^2",
           "horizontal base acceleration amplitude");
  t.finish();
}

// [rig.floor_noise]: the broadband floor vibration.
void bind_floor_noise(TableReader t, rig::FloorNoiseParams& floor_noise) {
  t.boolean("enabled", floor_noise.enabled, "broadband floor vibration on/off");
  t.number("sigma_m_s2", floor_noise.sigma_m_s2, kNonNeg, "m/s^2", "SD of the held vertical floor acceleration");
  t.finish();
}

// [rig.lumped_bed]: the rigid point-mass bed of rig-only runs.
void bind_lumped_bed(TableReader t, rig::LumpedBedParams& lumped_bed) {
  t.boolean("enabled", lumped_bed.enabled, "rig-only runs: a rigid point-mass bed fixed in the drum");
  t.number("mass_kg", lumped_bed.mass_kg, kPos, "kg", "lumped bed mass");
  t.point_xz("position_m", lumped_bed.position_m.x(), lumped_bed.position_m.y(), kAny, "m",
             "lumped bed position (x, z) relative to the drum centre");
  t.finish();
}

// [rig.integrator]: the CVODE settings.
void bind_integrator(TableReader t, rig::IntegratorParams& in) {
  t.boolean("use_bdf", in.use_bdf, "CVODE BDF + Newton (true) or Adams + fixed point (false)");
  t.number("rtol", in.rtol, Range::open(0.0, 1.0), "", "relative tolerance of the frame states");
  t.number("atol", in.atol, kPos, "", "absolute tolerance of the frame states (scaled)");
  t.number("drive_rtol", in.drive_rtol, Range::open(0.0, 1.0), "", "relative tolerance of the drive states");
  t.number("drive_atol", in.drive_atol, kPos, "", "absolute tolerance of the drive states (scaled)");
  t.number("max_step_s", in.max_step_s, kDuration, "s", "largest CVODE step");
  t.finish();
}
}  // namespace

void bind_rig(TableReader rig, rig::RigParams& p) {
  std::string preset;  // expanded by expand_presets before binding
  rig.text("preset", preset, "name of a rig preset in scenarios/rigs/ (its keys are read first)");
  bind_drum(rig.table("drum"), p.drum);
  bind_frame(rig.table("frame"), p.frame);
  bind_cylinder(rig.table("counterweight"), p.counterweight.body, "counterweight");
  bind_load_cell(rig.table("load_cell"), p.load_cell);
  bind_adc(rig.table("adc"), p.adc);
  bind_drive(rig.table("drive"), p.drive);
  bind_imperfection(rig.table("imperfection"), p.imperfection);
  bind_base_vibration(rig.table("base_vibration"), p.base_vibration);
  bind_floor_noise(rig.table("floor_noise"), p.floor_noise);
  bind_lumped_bed(rig.table("lumped_bed"), p.lumped_bed);
  bind_integrator(rig.table("integrator"), p.integrator);
  rig.finish();
}

}  // namespace vgdr::scenarios
