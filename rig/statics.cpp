#include "rig/statics.h"

#include "dsp/format.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "rig/laws.h"

namespace vgdr::rig {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double drum_speed_rad_s(const RigParams& p) { return p.drive.speed_rpm * kTwoPi / 60.0; }

Eigen::Vector2d contact_from_pivot(const RigParams& p) {
  return p.load_cell.contact_position_m - p.frame.pivot_position_m;
}

// Sum of static moments about the pivot and its theta-derivative, for load-cell stiffness k.
struct MomentSum {
  double total_Nm = 0.0;
  double derivative_Nm_rad = 0.0;
  double gravity_Nm = 0.0;
  double bed_Nm = 0.0;
  double drive_Nm = 0.0;
  double load_cell_Nm = 0.0;
  double load_N = 0.0;
};

MomentSum static_moments(const RigParams& p, const FrameMassProperties& mp, double k,
                         const BedLoad& bed, double theta) {
  const double g = p.gravity_m_s2;
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  MomentSum m;
  m.gravity_Nm = gravity_moment_Nm(g, mp.first_moment_kg_m, theta);
  m.bed_Nm = bed.moment_about_pivot_Nm + gravity_moment_Nm(g, mp.lumped_bed_first_moment_kg_m, theta);
  const Eigen::Vector2d S = mp.first_moment_kg_m + mp.lumped_bed_first_moment_kg_m;
  double derivative = g * (-S.x() * s + S.y() * c);

  const Eigen::Vector2d cp = contact_from_pivot(p);
  const LoadCellKinematics kin = load_cell_kinematics(cp, theta, 0.0);
  m.load_N = k * kin.compression_m;
  m.load_cell_Nm = -kin.arm_x_m * m.load_N;
  const double arm_derivative = -cp.x() * s + cp.y() * c;
  derivative -= arm_derivative * m.load_N + kin.arm_x_m * k * kin.arm_x_m;

  if (!p.drive.motor_on_frame) {
    if (p.drive.enabled) {
      m.drive_Nm = steady_shaft_torque_Nm(p, bed, theta);
      if (p.lumped_bed.enabled) {
        const Eigen::Vector2d b = p.lumped_bed.position_m;
        derivative -= p.lumped_bed.mass_kg * g * (-b.x() * s + b.y() * c);
      }
    } else {
      m.drive_Nm = -p.drive.shaft.stiffness_Nm_rad * theta;  // shaft unstressed at theta = 0
      derivative -= p.drive.shaft.stiffness_Nm_rad;
    }
  }
  m.total_Nm = m.gravity_Nm + m.bed_Nm + m.load_cell_Nm + m.drive_Nm;
  m.derivative_Nm_rad = derivative;
  return m;
}

struct Solved {
  double theta = 0.0;
  MomentSum moments;
};

Solved solve_equilibrium(const RigParams& p, const FrameMassProperties& mp, double k,
                         const BedLoad& bed) {
  Solved out;
  for (int it = 0; it < 60; ++it) {
    out.moments = static_moments(p, mp, k, bed, out.theta);
    const double step = out.moments.total_Nm / out.moments.derivative_Nm_rad;
    out.theta -= step;
    if (std::abs(step) <= 1e-16 * (1.0 + std::abs(out.theta))) break;
  }
  out.moments = static_moments(p, mp, k, bed, out.theta);
  return out;
}

}  // namespace

DrumMassProperties drum_mass_properties(const DrumParams& drum) {
  const double ro = 0.5 * drum.outer_diameter_m;
  const double ri = ro - drum.wall_thickness_m;
  const double rho = drum.density_kg_m3;
  const double tube_mass = rho * std::numbers::pi * (ro * ro - ri * ri) * drum.depth_m;
  // End plates sit inside the tube (radius ri), closing it at both ends.
  const double plate_mass = rho * std::numbers::pi * ri * ri * drum.end_plate_thickness_m;
  DrumMassProperties out;
  out.mass_kg = tube_mass + 2.0 * plate_mass;
  out.spin_inertia_kg_m2 = 0.5 * tube_mass * (ro * ro + ri * ri) + 2.0 * 0.5 * plate_mass * ri * ri;
  out.inner_radius_m = ri;
  out.inner_depth_m = drum.depth_m - 2.0 * drum.end_plate_thickness_m;
  return out;
}

FrameMassProperties frame_mass_properties(const RigParams& p) {
  const Eigen::Vector2d pivot = p.frame.pivot_position_m;
  FrameMassProperties out;
  auto add_point_mass = [&](double mass, double centroidal, const Eigen::Vector2d& position) {
    const Eigen::Vector2d d = position - pivot;
    out.mass_kg += mass;
    out.first_moment_kg_m += mass * d;
    out.body_inertia_kg_m2 += parallel_axis_kg_m2(centroidal, mass, d);
  };
  auto add_box = [&](const BoxPart& b) {
    add_point_mass(b.mass_kg, centroidal_inertia_kg_m2(b), b.position_m);
  };
  add_box(p.frame.base_plate);
  add_box(p.frame.uprights);
  add_box(p.frame.bearings);
  const CylinderPart& cw = p.counterweight.body;
  add_point_mass(cw.mass_kg, centroidal_inertia_kg_m2(cw), cw.position_m);

  const DrumMassProperties drum = drum_mass_properties(p.drum);
  add_point_mass(drum.mass_kg, 0.0, Eigen::Vector2d::Zero());  // spin inertia kept separately
  out.drum_spin_inertia_kg_m2 = drum.spin_inertia_kg_m2;
  out.rotor_spin_inertia_kg_m2 = p.drive.motor.rotor_inertia_kg_m2;

  if (p.drive.motor_on_frame) {
    add_box(p.drive.gearbox);
    const CylinderPart& h = p.drive.motor.housing;
    // The housing mass includes the rotor; its spin inertia J_rotor is taken separately.
    const double stator_centroidal =
        std::max(0.0, centroidal_inertia_kg_m2(h) - p.drive.motor.rotor_inertia_kg_m2);
    add_point_mass(h.mass_kg, stator_centroidal, h.position_m);
  }
  if (p.lumped_bed.enabled) {
    const Eigen::Vector2d d = p.lumped_bed.position_m - pivot;  // drum centre = origin
    out.lumped_bed_first_moment_kg_m = p.lumped_bed.mass_kg * d;
    out.body_inertia_kg_m2 += parallel_axis_kg_m2(0.0, p.lumped_bed.mass_kg, d);
  }
  out.locked_inertia_kg_m2 = out.body_inertia_kg_m2 + out.drum_spin_inertia_kg_m2 +
                             (p.drive.motor_on_frame ? out.rotor_spin_inertia_kg_m2 : 0.0);
  return out;
}

double frame_inertia_about_pivot(const RigParams& params) {
  return frame_mass_properties(params).locked_inertia_kg_m2;
}

Eigen::Matrix3d generalised_mass_matrix(const RigParams& params) {
  const FrameMassProperties mp = frame_mass_properties(params);
  const double i0 = mp.body_inertia_kg_m2;
  const double jd = mp.drum_spin_inertia_kg_m2;
  const double jm = mp.rotor_spin_inertia_kg_m2;
  Eigen::Matrix3d m;
  if (params.drive.motor_on_frame) {
    m << i0 + jm + jd, jm, jd,
         jm, jm, 0.0,
         jd, 0.0, jd;
  } else {
    m << i0 + jd, 0.0, jd,
         0.0, jm, 0.0,
         jd, 0.0, jd;
  }
  return m;
}

double steady_shaft_torque_Nm(const RigParams& params, const BedLoad& bed, double frame_angle_rad) {
  if (!params.drive.enabled) return 0.0;
  double torque = params.drum.bearing_friction_Nm_s * drum_speed_rad_s(params) -
                  bed.torque_about_drum_axis_Nm;
  if (params.lumped_bed.enabled) {
    const Eigen::Vector2d b = rotate_about_y(params.lumped_bed.position_m, frame_angle_rad);
    torque -= params.lumped_bed.mass_kg * params.gravity_m_s2 * b.x();
  }
  return torque;
}

LoadCellResolved resolve_load_cell(const RigParams& p) {
  const FrameMassProperties mp = frame_mass_properties(p);
  const double inertia = mp.locked_inertia_kg_m2;
  const Eigen::Vector2d cp = contact_from_pivot(p);
  LoadCellResolved out;
  if (p.load_cell.stiffness_N_m) {
    out.stiffness_N_m = *p.load_cell.stiffness_N_m;
  } else {
    const double omega = kTwoPi * p.load_cell.target_mode_frequency_hz.value_or(20.0);
    const double target_K = inertia * omega * omega;
    double k = target_K / (cp.x() * cp.x());
    for (int it = 0; it < 50; ++it) {
      const Solved eq = solve_equilibrium(p, mp, k, {});
      const double K = -eq.moments.derivative_Nm_rad;
      const double step = (target_K - K) / (cp.x() * cp.x());
      k += step;
      if (std::abs(step) <= 1e-14 * k) break;
    }
    out.stiffness_N_m = k;
  }
  const Solved eq = solve_equilibrium(p, mp, out.stiffness_N_m, {});
  const double K = -eq.moments.derivative_Nm_rad;
  const double arm = load_cell_kinematics(cp, eq.theta, 0.0).arm_x_m;
  out.damping_N_s_m = 2.0 * p.load_cell.damping_ratio * std::sqrt(std::max(K, 0.0) * inertia) /
                      (arm * arm);
  return out;
}

StaticEquilibrium static_equilibrium(const RigParams& params, const BedLoad& bed) {
  const FrameMassProperties mp = frame_mass_properties(params);
  const LoadCellResolved lc = resolve_load_cell(params);
  const Solved eq = solve_equilibrium(params, mp, lc.stiffness_N_m, bed);
  StaticEquilibrium out;
  out.frame_angle_rad = eq.theta;
  out.load_N = eq.moments.load_N;
  out.stiffness_about_pivot_Nm_rad = -eq.moments.derivative_Nm_rad;
  out.moment_gravity_Nm = eq.moments.gravity_Nm;
  out.moment_bed_Nm = eq.moments.bed_Nm;
  out.moment_drive_Nm = eq.moments.drive_Nm;
  out.moment_load_cell_Nm = eq.moments.load_cell_Nm;
  return out;
}

double static_load_N(const RigParams& params, const BedLoad& bed) {
  return static_equilibrium(params, bed).load_N;
}

double mode_frequency_hz(const RigParams& params, const BedLoad& bed) {
  const StaticEquilibrium eq = static_equilibrium(params, bed);
  const double K = eq.stiffness_about_pivot_Nm_rad;
  if (K <= 0.0) return 0.0;  // statically unstable: no oscillatory mode
  return std::sqrt(K / frame_inertia_about_pivot(params)) / kTwoPi;
}

double load_cell_stiffness_for_mode_hz(const RigParams& params, double target_mode_hz, const BedLoad& bed,
                                       double added_inertia_kg_m2) {
  if (!(std::isfinite(target_mode_hz) && target_mode_hz > 0.0)) {
    throw_invalid_value("target_mode_hz", target_mode_hz, "finite and > 0");
  }
  if (!(std::isfinite(added_inertia_kg_m2) && added_inertia_kg_m2 >= 0.0)) {
    throw_invalid_value("added_inertia_kg_m2", added_inertia_kg_m2, "finite and >= 0");
  }
  const FrameMassProperties mp = frame_mass_properties(params);
  const double omega = kTwoPi * target_mode_hz;
  const double target_K = (mp.locked_inertia_kg_m2 + added_inertia_kg_m2) * omega * omega;
  const double xc = contact_from_pivot(params).x();
  // K(k) = k arm^2 + (terms from gravity, the load and the drive): Newton on k with slope arm^2.
  double k = target_K / (xc * xc);
  for (int it = 0; it < 60; ++it) {
    const Solved eq = solve_equilibrium(params, mp, k, bed);
    const double K = -eq.moments.derivative_Nm_rad;
    const double arm = load_cell_kinematics(contact_from_pivot(params), eq.theta, 0.0).arm_x_m;
    const double step = (target_K - K) / (arm * arm);
    k += step;
    if (!(k > 0.0) || !std::isfinite(k)) break;
    if (std::abs(step) <= 1e-14 * k) break;
  }
  if (!(k > 0.0) || !std::isfinite(k)) {
    throw std::invalid_argument("no positive load-cell stiffness puts the frame mode at " +
                                format_number(target_mode_hz) +
                                " Hz (the rig's gravitational stiffness alone is above the target)");
  }
  return k;
}

BedLoad static_bed_load(const RigParams& params, double bed_mass_kg,
                        const Eigen::Vector3d& bed_com_position_m) {
  const double weight = bed_mass_kg * params.gravity_m_s2;
  const Eigen::Vector2d com{bed_com_position_m.x(), bed_com_position_m.z()};
  BedLoad bed;
  bed.force_N = Eigen::Vector3d(0.0, 0.0, -weight);
  bed.moment_about_pivot_Nm = moment_y(com - params.frame.pivot_position_m, {0.0, -weight});
  bed.torque_about_drum_axis_Nm = moment_y(com, {0.0, -weight});
  bed.bed_mass_kg = bed_mass_kg;
  return bed;
}

double choose_counterweight(const RigParams& params, double bed_mass_kg,
                            const Eigen::Vector3d& bed_com_position_m,
                            double target_fraction_of_range) {
  if (!(target_fraction_of_range > 0.0 && target_fraction_of_range < 1.0)) {
    throw_invalid_value("target_fraction_of_range", target_fraction_of_range, "in (0, 1)");
  }
  const BedLoad bed = static_bed_load(params, bed_mass_kg, bed_com_position_m);
  const double target_N = target_fraction_of_range * params.load_cell.range_N;
  RigParams p = params;
  auto load_with = [&](double mass) {
    p.counterweight.body.mass_kg = mass;
    return static_load_N(p, bed) - target_N;
  };
  double m0 = params.counterweight.body.mass_kg;
  double m1 = m0 + 1.0;
  double f0 = load_with(m0);
  double f1 = load_with(m1);
  for (int it = 0; it < 30 && f1 != 0.0 && f1 != f0; ++it) {
    const double m2 = m1 - f1 * (m1 - m0) / (f1 - f0);
    m0 = m1;
    f0 = f1;
    m1 = m2;
    f1 = load_with(m1);
    if (std::abs(f1) <= 1e-12 * params.load_cell.range_N) break;
  }
  if (!(m1 >= 0.0) || !std::isfinite(m1)) {
    throw std::invalid_argument("counterweight.body.mass_kg would have to be " + format_number(m1, 6) +
                                " kg (must be >= 0) to put the static load at " + format_number(target_N, 6) +
                                " N: move counterweight.body.position_m");
  }
  return m1;
}

double load_cell_stiffness_for_loaded_mode_hz(RigParams params, double target_mode_hz, double bed_mass_kg,
                                              const Eigen::Vector3d& bed_com_position_m,
                                              std::optional<double> counterweight_preload_fraction) {
  if (counterweight_preload_fraction) {
    params.counterweight.body.mass_kg =
        choose_counterweight(params, bed_mass_kg, bed_com_position_m, *counterweight_preload_fraction);
  }
  return load_cell_stiffness_for_mode_hz(params, target_mode_hz,
                                         static_bed_load(params, bed_mass_kg, bed_com_position_m));
}

}  // namespace vgdr::rig
