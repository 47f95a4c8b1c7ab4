#include "coupling/cosim.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "coupling/bed_metrics.h"
#include "coupling/exchange.h"
#include "dsp/format.h"

namespace vgdr::coupling {

void validate(const CouplingParams& p, double dem_timestep_s, double sample_rate_hz) {
  const auto whole = [](double ratio) { return ratio >= 1.0 - 1e-9 && std::abs(ratio - std::round(ratio)) < 1e-6; };
  std::string msg = "coupling.interval_s = ";
  msg += format_number(p.interval_s);
  if (!(p.interval_s > 0.0) || !std::isfinite(p.interval_s)) {
    msg += " s must be > 0";
    throw std::invalid_argument(msg);
  }
  if (!whole(p.interval_s / dem_timestep_s)) {
    msg += " s must be a whole number of DEM steps (dem.timestep_s = ";
    msg += format_number(dem_timestep_s);
    msg += " s)";
    throw std::invalid_argument(msg);
  }
  if (!whole((1.0 / sample_rate_hz) / p.interval_s) && !whole(p.interval_s * sample_rate_hz)) {
    msg += " s must divide the sample interval 1/sample_rate_hz = ";
    msg += format_number(1.0 / sample_rate_hz, 6);
    msg += " s, or be a whole number of them";
    throw std::invalid_argument(msg);
  }
}

CoSimulation::CoSimulation(particles::Bed& bed, std::vector<std::uint32_t> drum_walls,
                           std::vector<std::uint32_t> frame_walls, rig::RigModel& rig, const CouplingParams& params,
                           double axial_scale)
    : bed_(&bed),
      drum_walls_(std::move(drum_walls)),
      frame_walls_(std::move(frame_walls)),
      rig_(&rig),
      params_(params),
      axial_scale_(axial_scale) {
  load_walls_ = drum_walls_;
  load_walls_.insert(load_walls_.end(), frame_walls_.begin(), frame_walls_.end());
  validate(params_, bed.engine().params().timestep_s, rig.params().adc.sample_rate_hz);
  if (!(axial_scale > 0.0)) throw std::invalid_argument("axial scale must be > 0");
  if (drum_walls_.empty()) throw std::invalid_argument("CoSimulation: no drum wall (the first one is the mantle)");
  for (const std::uint32_t w : frame_walls_) {
    if (std::find(drum_walls_.begin(), drum_walls_.end(), w) != drum_walls_.end()) {
      throw std::invalid_argument("CoSimulation: wall id " + std::to_string(w) +
                                  " is both a drum wall and a frame wall");
    }
  }
  for (const std::uint32_t w : load_walls_) {
    if (w >= bed.walls().wall_count()) {
      std::string msg = "CoSimulation: wall id ";
      msg += std::to_string(w);
      msg += " is not in the bed's wall set (";
      msg += std::to_string(bed.walls().wall_count());
      msg += " walls)";
      throw std::invalid_argument(msg);
    }
  }
  steps_per_interval_ =
      static_cast<std::uint64_t>(std::llround(params_.interval_s / bed.engine().params().timestep_s));
  const auto& pv = rig.params().frame.pivot_position_m;
  pivot_m_ = Eigen::Vector3d(pv.x(), 0.0, pv.y());
}

void CoSimulation::place_settled_bed_in_rig_pose() {
  const rig::DrumPose pose = rig_->drum_pose();
  const particles::RigidMotion m = settled_bed_to_pose(pose);
  bed_->engine().move_rigidly(m.rotation, m.translation_m);
  for (const std::uint32_t w : drum_walls_) bed_->walls().set_motion(w, m);
  if (!frame_walls_.empty()) {
    const particles::RigidMotion mf = frame_wall_motion(pose, 0.0);
    for (const std::uint32_t w : frame_walls_) bed_->walls().set_motion(w, mf);
  }
}

double ceil_to_coupling_interval_s(double t_s, double interval_s) {
  return std::ceil(t_s / interval_s - 1e-9) * interval_s;
}

TruthSample CoSimulation::truth_now() const {
  const auto& e = bed_->engine();
  const rig::DrumPose pose = rig_->drum_pose();
  TruthSample t;
  t.time_s = rig_->time_s();
  const double mass = e.total_mass_kg();
  const Eigen::Vector3d com = e.center_of_mass_m();
  t.com_x_m = com.x() - pose.drum_centre_m.x();
  t.com_z_m = com.z() - pose.drum_centre_m.z();
  const Eigen::Vector3d weight(0.0, 0.0, -mass * rig_->params().gravity_m_s2);
  t.weight_moment_about_pivot_Nm = axial_scale_ * moment_y(com - pivot_m_, weight);
  t.wall_moment_about_pivot_Nm = last_load_.moment_about_pivot_Nm;
  t.wall_torque_about_drum_axis_Nm = last_load_.torque_about_drum_axis_Nm;
  t.moment_of_inertia_kg_m2 = axial_scale_ * e.moment_of_inertia(pose.drum_centre_m, Eigen::Vector3d::UnitY());
  t.drum_omega_rad_s = pose.drum_omega_rad_s;
  t.kinetic_energy_J = axial_scale_ * e.kinetic_energy_J();
  const auto& d = e.contact_diagnostics();
  const WallLayerMotion layer = wall_layer_motion(e.particles(), e.wall_touches(), drum_walls_.front(),
                                                  pose.drum_centre_m, pose.centre_velocity_m_s);
  t.wall_layer_omega_rad_s = layer.mean_angular_velocity_rad_s;
  t.wall_layer_sliding_fraction = layer.sliding_fraction;
  t.cohesive_contacts = static_cast<double>(d.cohesive_pair_contacts + d.cohesive_wall_contacts);
  t.coordination_number = d.coordination_number;
  t.max_overlap_over_diameter = d.max_overlap_over_diameter;
  return t;
}

void CoSimulation::advance_to(double t_end_s, std::vector<rig::RigSample>& rig_out,
                              std::vector<TruthSample>& truth_out) {
  const double dt = bed_->engine().params().timestep_s;
  const double dtc = params_.interval_s;
  const auto t0_index = static_cast<std::uint64_t>(std::llround(rig_->time_s() / dtc));
  const auto t_end_index = static_cast<std::uint64_t>(std::floor(t_end_s / dtc + 1e-9));
  for (std::uint64_t k = t0_index; k < t_end_index; ++k) {
    const TruthSample truth = truth_now();
    // rig -> bed: walls follow the drum pose extrapolated from t0.
    const rig::DrumPose pose = rig_->drum_pose();
    bed_->engine().reset_wall_load_accumulators();
    for (std::uint64_t s = 1; s <= steps_per_interval_; ++s) {
      const double elapsed = static_cast<double>(s) * dt;
      const particles::RigidMotion m = drum_wall_motion(pose, elapsed);
      for (const std::uint32_t w : drum_walls_) bed_->walls().set_motion(w, m);
      if (!frame_walls_.empty()) {
        const particles::RigidMotion mf = frame_wall_motion(pose, elapsed);
        for (const std::uint32_t w : frame_walls_) bed_->walls().set_motion(w, mf);
      }
      bed_->step();
    }
    // bed -> rig: the mean wall load over the interval, held while the rig integrates it.
    last_load_ = bed_load_from_wall_loads(bed_->engine().accumulated_wall_loads(), drum_walls_, frame_walls_,
                                          bed_->walls().wall_count(), bed_->engine().accumulated_steps(), pivot_m_,
                                          pose.drum_centre_m, axial_scale_, bed_->engine().total_mass_kg());
    rig_->set_bed_load(last_load_);
    const std::size_t before = rig_out.size();
    rig_->advance_to(static_cast<double>(k + 1) * dtc, rig_out);
    for (std::size_t i = before; i < rig_out.size(); ++i) {
      TruthSample t = truth;
      t.time_s = rig_out[i].time_s;
      t.wall_moment_about_pivot_Nm = last_load_.moment_about_pivot_Nm;
      t.wall_torque_about_drum_axis_Nm = last_load_.torque_about_drum_axis_Nm;
      t.drum_omega_rad_s = rig_out[i].drum_omega_rad_s;
      truth_out.push_back(t);
    }
  }
}

}  // namespace vgdr::coupling
