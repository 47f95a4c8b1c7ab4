// The contract between the wall geometry (particles/walls*.{h,cpp}, Bullet-backed) and the DEM engine.
// World frame: z up, gravity -z, drum axis along +y. SI units.
#pragma once
#include <Eigen/Core>
#include <cstdint>

namespace vgdr::particles {

// Rigid motion of a wall body: world_point = rotation * body_point + translation_m.
// The velocity of the wall material at a world point p is
//   velocity_m_s + angular_velocity_rad_s x (p - translation_m).
struct RigidMotion {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();          // world-from-body, orthonormal
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();         // world position of the body origin
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();  // world frame
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();          // world velocity of the body origin

  Eigen::Vector3d velocity_at(const Eigen::Vector3d& world_point_m) const {
    return velocity_m_s + angular_velocity_rad_s.cross(world_point_m - translation_m);
  }
};

// One contact between a particle and a wall after reduction to the true contact set (a sphere
// pressing on a smooth tessellated surface yields ONE contact, not one per touched facet).
// `overlap_m` > 0 means interpenetration; contacts with a surface gap up to the cohesion range are
// reported with overlap_m < 0 (gap = -overlap_m) so the engine can apply square-well cohesion.
struct WallContact {
  std::uint32_t particle = 0;      // index into the particle arrays
  std::uint32_t wall = 0;          // wall id returned by WallSet::add_wall
  double overlap_m = 0.0;          // radius - distance(centre, closest point); < 0: gap
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();     // unit, from the wall towards the particle centre
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();    // closest point on the wall surface, world
  Eigen::Vector3d wall_velocity_m_s = Eigen::Vector3d::Zero();  // wall material velocity at point_m
};

// A particle touching a wall (overlap > 0) after a force evaluation, and whether that contact slides.
struct WallTouch {
  std::uint32_t particle = 0;  // index into the particle arrays
  std::uint32_t wall = 0;      // wall id
  bool sliding = false;        // the tangential force is at the dynamic friction limit
};

// What the caller of a wall search guarantees about the particle arrays since its previous search
// call, so that the search can skip (without reading them) particles that cannot have come within
// reach of a wall. The guarantee is about the caller's previous call (source, call): a wall set that
// saw a different previous call (another engine, a reset) screens every particle. SI units, world frame.
struct ParticleMotionHint {
  const void* source = nullptr;     // identity of the caller (e.g. the engine); nullptr: no guarantee
  std::uint64_t call = 0;           // this call's sequence number for `source` (1, 2, ...)
  std::uint64_t previous_call = 0;  // the caller's call that this one continues from; the guarantees
                                    // below hold only if the wall set's last call was (source, previous_call)
  // >= |x_i(now) - x_i(at previous_call)| for every particle not marked in `jumped`, m (finite, >= 0).
  double max_displacement_m = 0.0;
  // Non-null: the arrays were permuted since previous_call; new[k] = old[order[k]], k < n.
  const std::uint32_t* order = nullptr;
  // Non-null: jumped[k] != 0 marks particles (new index k) that moved discontinuously (e.g. a
  // periodic wrap); they are screened whatever max_displacement_m says.
  const std::uint8_t* jumped = nullptr;
  // Every particle centre lies in [box_lo_m, box_hi_m] now and lay there at previous_call, m.
  Eigen::Vector3d box_lo_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_hi_m = Eigen::Vector3d::Zero();
};

}  // namespace vgdr::particles
