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

}  // namespace vgdr::particles
