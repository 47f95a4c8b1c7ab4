#include "coupling/exchange.h"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dsp/format.h"

namespace vgdr::coupling {

particles::RigidMotion drum_wall_motion(const rig::DrumPose& pose, double elapsed_s) {
  particles::RigidMotion m;
  const double extra_angle = pose.angular_velocity_rad_s.y() * elapsed_s;
  m.rotation = Eigen::AngleAxisd(extra_angle, Eigen::Vector3d::UnitY()).toRotationMatrix() * pose.rotation;
  m.translation_m = pose.drum_centre_m + pose.centre_velocity_m_s * elapsed_s;
  m.angular_velocity_rad_s = pose.angular_velocity_rad_s;
  m.velocity_m_s = pose.centre_velocity_m_s;
  return m;
}

particles::RigidMotion frame_wall_motion(const rig::DrumPose& pose, double elapsed_s) {
  particles::RigidMotion m;
  const double angle = pose.frame_angle_rad + pose.frame_omega_rad_s * elapsed_s;
  m.rotation = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  m.translation_m = pose.drum_centre_m + pose.centre_velocity_m_s * elapsed_s;
  m.angular_velocity_rad_s = Eigen::Vector3d(0.0, pose.frame_omega_rad_s, 0.0);
  m.velocity_m_s = pose.centre_velocity_m_s;
  return m;
}

namespace {

// Adds to `sum` the accumulated force and moment about the world origin of each wall in `walls`, in
// order (see bed_load_from_wall_loads for the preconditions it checks).
void add_wall_loads(const std::vector<particles::WallLoad>& accumulated, const std::vector<std::uint32_t>& walls,
                    std::size_t wall_count, particles::WallLoad& sum) {
  for (const std::uint32_t w : walls) {
    if (w >= wall_count) {
      std::string msg = "bed_load_from_wall_loads: wall id ";
      msg += std::to_string(w);
      msg += " is not in the bed's wall set (";
      msg += std::to_string(wall_count);
      msg += " walls)";
      throw std::logic_error(msg);
    }
    // The engine sizes its accumulators up to the highest wall id that has had a contact: a wall
    // beyond them has never been touched and carries no load.
    if (w < accumulated.size()) {
      sum.force_N += accumulated[w].force_N;
      sum.moment_origin_N_m += accumulated[w].moment_origin_N_m;
    }
  }
}

}  // namespace

rig::BedLoad bed_load_from_wall_loads(const std::vector<particles::WallLoad>& accumulated,
                                      const std::vector<std::uint32_t>& drum_walls,
                                      const std::vector<std::uint32_t>& frame_walls, std::size_t wall_count,
                                      std::uint64_t steps, const Eigen::Vector3d& pivot_m,
                                      const Eigen::Vector3d& drum_centre_m, double axial_scale,
                                      double bed_mass_kg) {
  if (accumulated.size() > wall_count) {
    std::string msg = "bed_load_from_wall_loads: ";
    msg += std::to_string(accumulated.size());
    msg += " wall-load accumulators for a wall set of ";
    msg += std::to_string(wall_count);
    msg += " walls";
    throw std::logic_error(msg);
  }
  if (steps == 0) {
    // A mean over no steps has no value: returning zero would hand the rig a bed that weighs nothing.
    throw std::logic_error("bed_load_from_wall_loads: the wall loads were accumulated over 0 steps");
  }
  particles::WallLoad drum, all;
  add_wall_loads(accumulated, drum_walls, wall_count, drum);
  all = drum;
  add_wall_loads(accumulated, frame_walls, wall_count, all);
  const double inv = 1.0 / static_cast<double>(steps);
  const Eigen::Vector3d f_all = inv * all.force_N, f_drum = inv * drum.force_N;
  const double m0_all = inv * all.moment_origin_N_m.y(), m0_drum = inv * drum.moment_origin_N_m.y();
  rig::BedLoad load;
  load.force_N = axial_scale * f_all;
  load.moment_about_pivot_Nm = axial_scale * (m0_all - moment_y(pivot_m, f_all));
  load.torque_about_drum_axis_Nm = axial_scale * (m0_drum - moment_y(drum_centre_m, f_drum));
  load.bed_mass_kg = axial_scale * bed_mass_kg;
  return load;
}

BedRigMatch match_bed_to_rig(double bed_radius_m, double bed_length_m, bool periodic_slice,
                             const rig::RigParams& rig, double radius_tolerance) {
  BedRigMatch m;
  m.rig_inner_radius_m = 0.5 * rig.drum.outer_diameter_m - rig.drum.wall_thickness_m;
  m.rig_inner_length_m = rig.drum.depth_m - 2.0 * rig.drum.end_plate_thickness_m;
  if (!(bed_radius_m > 0.0) || !(bed_length_m > 0.0)) {
    throw std::invalid_argument("bed drum radius and length must be > 0");
  }
  if (std::abs(bed_radius_m - m.rig_inner_radius_m) > radius_tolerance * m.rig_inner_radius_m) {
    std::string msg = "the bed's drum (inner radius ";
    msg += format_number(bed_radius_m, 6);
    msg += " m = drum.diameter_m/2) does not fit the rig's drum (inner radius ";
    msg += format_number(m.rig_inner_radius_m, 6);
    msg += " m = rig.drum.outer_diameter_m/2 - rig.drum.wall_thickness_m): choose a rig sized for this drum (e.g. "
           "the bench-scale rig preset) or a bed drum of the rig's size";
    throw std::invalid_argument(msg);
  }
  if (periodic_slice) {
    // A slice stands for a part of the real drum: longer than the drum it would scale the wrench down.
    if (bed_length_m > m.rig_inner_length_m * (1.0 + radius_tolerance)) {
      std::string msg = "the bed's periodic slice (drum.length_m = ";
      msg += format_number(bed_length_m);
      msg += " m) is longer than the rig's drum (inner length ";
      msg += format_number(m.rig_inner_length_m, 6);
      msg += " m = rig.drum.depth_m - 2 rig.drum.end_plate_thickness_m): the axial scale would be ";
      msg += format_number(m.rig_inner_length_m / bed_length_m, 6);
      msg += " < 1; a slice may be at most the rig's inner length";
      throw std::invalid_argument(msg);
    }
    m.axial_scale = m.rig_inner_length_m / bed_length_m;
  } else {
    if (std::abs(bed_length_m - m.rig_inner_length_m) > radius_tolerance * m.rig_inner_length_m) {
      std::string msg = "the bed's closed drum is ";
      msg += format_number(bed_length_m);
      msg += " m long (drum.length_m) but the rig's drum is ";
      msg += format_number(m.rig_inner_length_m, 6);
      msg += " m inside (rig.drum.depth_m - 2 end plates): only a periodic slice (drum.periodic = true) may "
             "stand for a longer drum";
      throw std::invalid_argument(msg);
    }
    m.axial_scale = 1.0;
  }
  return m;
}

}  // namespace vgdr::coupling
