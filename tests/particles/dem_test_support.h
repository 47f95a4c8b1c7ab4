// Analytic wall contact sources for the DEM tests (infinite planes, cylinder) and small helpers.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "particles/dem.h"

namespace vgdr::particles::testing {

// Infinite planes {x : n.(x - point) = 0}; particles live on the side n points to.
struct Plane {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  std::int64_t only_particle_id = -1;  // >= 0: the plane acts on this particle id only
};

class PlaneWalls final : public WallContactSource {
 public:
  explicit PlaneWalls(std::vector<Plane> planes) : planes_(std::move(planes)) {
    for (auto& p : planes_) p.normal.normalize();
  }
  void find_contacts(const ParticleState& ps, double range, std::vector<WallContact>& out) override {
    out.clear();
    for (std::size_t i = 0; i < ps.size(); ++i) {
      for (std::size_t w = 0; w < planes_.size(); ++w) {
        const Plane& pl = planes_[w];
        if (pl.only_particle_id >= 0 && ps.id[i] != std::uint32_t(pl.only_particle_id)) continue;
        const Eigen::Vector3d x = ps.position(i);
        const double dist = pl.normal.dot(x - pl.point_m);
        const double overlap = ps.radius[i] - dist;
        if (overlap > -range) {
          WallContact c;
          c.particle = static_cast<std::uint32_t>(i);
          c.wall = static_cast<std::uint32_t>(w);
          c.overlap_m = overlap;
          c.normal = pl.normal;
          c.point_m = x - dist * pl.normal;
          c.wall_velocity_m_s = pl.velocity_m_s;
          out.push_back(c);
        }
      }
    }
  }
  std::vector<Plane>& planes() { return planes_; }

 private:
  std::vector<Plane> planes_;
};

// Inner surface of the cylinder of radius R about the y axis through the origin, rotating at
// omega about +y (wall id 0), plus optional flat frictionless-or-not end planes y = +-L/2 (ids 1, 2).
class CylinderWall final : public WallContactSource {
 public:
  CylinderWall(double radius_m, double half_length_m, double omega_rad_s)
      : R_(radius_m), half_L_(half_length_m), omega_(omega_rad_s) {}
  void find_contacts(const ParticleState& ps, double range, std::vector<WallContact>& out) override {
    out.clear();
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const Eigen::Vector3d x = ps.position(i);
      const double rho = std::hypot(x.x(), x.z());
      const double ov = ps.radius[i] - (R_ - rho);
      if (ov > -range && rho > 0.0) {
        WallContact c;
        c.particle = static_cast<std::uint32_t>(i);
        c.wall = 0;
        c.overlap_m = ov;
        c.normal = Eigen::Vector3d(-x.x() / rho, 0.0, -x.z() / rho);
        c.point_m = Eigen::Vector3d(x.x() * R_ / rho, x.y(), x.z() * R_ / rho);
        c.wall_velocity_m_s = Eigen::Vector3d(0.0, omega_, 0.0).cross(c.point_m);
        out.push_back(c);
      }
      if (half_L_ > 0.0) {
        for (int side = 0; side < 2; ++side) {
          const double sgn = side == 0 ? 1.0 : -1.0;  // wall 1 at y=-L/2 (normal +y), wall 2 at +L/2
          const double dist = sgn * x.y() + half_L_;
          const double ovp = ps.radius[i] - dist;
          if (ovp > -range) {
            WallContact c;
            c.particle = static_cast<std::uint32_t>(i);
            c.wall = static_cast<std::uint32_t>(1 + side);
            c.overlap_m = ovp;
            c.normal = Eigen::Vector3d(0.0, sgn, 0.0);
            c.point_m = Eigen::Vector3d(x.x(), -sgn * half_L_, x.z());
            c.wall_velocity_m_s = Eigen::Vector3d(0.0, omega_, 0.0).cross(c.point_m);
            out.push_back(c);
          }
        }
      }
    }
  }

 private:
  double R_, half_L_, omega_;
};

// A frictionless, non-cohesive, elastic material (e = 1).
inline Material elastic_frictionless(double K1_N_m = 1e4) {
  Material m;
  m.K1_N_m = K1_N_m;
  m.restitution = 1.0;
  m.mu_s_pp = m.mu_d_pp = m.mu_s_pw = m.mu_d_pw = 0.0;
  m.bond_number = 0.0;
  return m;
}

}  // namespace vgdr::particles::testing
