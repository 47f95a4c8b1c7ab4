#include "particles/bed.h"

#include <omp.h>

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vgdr::particles {

void WallSetContactSource::find_contacts(const ParticleState& p, double cohesion_range_m,
                                         std::vector<WallContact>& out) {
  search(p, cohesion_range_m, out, nullptr);
}

void WallSetContactSource::find_contacts_hinted(const ParticleState& p, double cohesion_range_m,
                                                std::vector<WallContact>& out, const ParticleMotionHint& hint) {
  search(p, cohesion_range_m, out, &hint);
}

void WallSetContactSource::search(const ParticleState& p, double cohesion_range_m, std::vector<WallContact>& out,
                                  const ParticleMotionHint* hint) {
  if (threads_ <= 0) {
    walls_->find_contacts(p.x.data(), p.y.data(), p.z.data(), p.radius.data(), p.size(), cohesion_range_m, out, hint);
    return;
  }
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads_);
  walls_->find_contacts(p.x.data(), p.y.data(), p.z.data(), p.radius.data(), p.size(), cohesion_range_m, out, hint);
  omp_set_num_threads(saved);
}

void validate(const DrumGeometry& g, const char* prefix) {
  auto bad = [&](const char* field, double v, const char* allowed) {
    std::ostringstream os;
    os << prefix << '.' << field << " = " << v << " is invalid: must be " << allowed;
    throw std::invalid_argument(os.str());
  };
  if (!(g.radius_m > 0.0) || !std::isfinite(g.radius_m)) bad("radius_m", g.radius_m, "finite and > 0");
  if (!(g.length_m > 0.0) || !std::isfinite(g.length_m)) bad("length_m", g.length_m, "finite and > 0");
  if (!(g.max_chord_error_m > 0.0 && g.max_chord_error_m < g.radius_m))
    bad("max_chord_error_m", g.max_chord_error_m, "in (0, radius_m)");
}

std::vector<std::uint32_t> DrumWallIds::all() const {
  std::vector<std::uint32_t> ids{shell};
  if (cap_front >= 0) ids.push_back(static_cast<std::uint32_t>(cap_front));
  if (cap_back >= 0) ids.push_back(static_cast<std::uint32_t>(cap_back));
  return ids;
}

DrumWallIds add_drum_walls(WallSet& walls, const DrumGeometry& g) {
  validate(g);
  DrumWallIds ids;
  DrumShellSpec shell;
  shell.radius_m = g.radius_m;
  shell.y_min_m = -0.5 * g.length_m;
  shell.y_max_m = 0.5 * g.length_m;
  shell.max_chord_error_m = g.max_chord_error_m;
  ids.shell = walls.add_wall("drum_shell", make_drum_shell(shell));
  if (g.end_caps) {
    DiscSpec front;
    front.radius_m = g.radius_m;
    front.y_m = -0.5 * g.length_m;
    front.normal_sign = +1;
    front.max_chord_error_m = g.max_chord_error_m;
    DiscSpec back = front;
    back.y_m = 0.5 * g.length_m;
    back.normal_sign = -1;
    ids.cap_front = walls.add_wall("drum_cap_front", make_disc(front));
    ids.cap_back = walls.add_wall("drum_cap_back", make_disc(back));
  }
  return ids;
}

RigidMotion drum_motion(double angle_rad, double omega_rad_s) {
  RigidMotion m;
  m.rotation = Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  m.angular_velocity_rad_s = Eigen::Vector3d(0.0, omega_rad_s, 0.0);
  return m;
}

void Bed::run_rotating(std::size_t steps, const std::vector<std::uint32_t>& drum_walls, double omega_rad_s,
                       double& angle_rad) {
  const double dt = engine_.params().timestep_s;
  sync_threads();
  for (std::size_t s = 0; s < steps; ++s) {
    angle_rad += omega_rad_s * dt;
    const RigidMotion m = drum_motion(angle_rad, omega_rad_s);
    for (const std::uint32_t w : drum_walls) walls_.set_motion(w, m);
    engine_.step(source_);
  }
}

}  // namespace vgdr::particles
