// Structure-of-arrays particle data of the DEM engine. SI units, world frame (z up, drum axis +y).
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vgdr::particles {

struct ParticleState {
  // Positions [m], velocities [m/s], angular velocities [rad/s].
  std::vector<double> x, y, z, vx, vy, vz, wx, wy, wz;
  // Contact forces [N] and torques [N m] of the last force evaluation (gravity not included).
  std::vector<double> fx, fy, fz, tx, ty, tz;
  std::vector<double> radius;       // [m], > 0
  std::vector<double> mass;         // [kg]
  std::vector<double> inv_mass;     // [1/kg]
  std::vector<double> inv_inertia;  // [1/(kg m^2)], sphere: I = 2/5 m r^2; 0 locks the rotation
  // Stable identity of each particle (insertion order); the engine reorders the arrays spatially.
  std::vector<std::uint32_t> id;
  std::uint32_t next_id = 0;  // id given to the next added particle (ids are never reused)

  std::size_t size() const { return x.size(); }

  // Appends a sphere of the given radius and density at rest (or with the given velocities);
  // the new particle gets id next_id. Preconditions: radius_m > 0, density > 0.
  void add(const Eigen::Vector3d& position_m, double radius_m, double density_kg_m3,
           const Eigen::Vector3d& velocity_m_s = Eigen::Vector3d::Zero(),
           const Eigen::Vector3d& angular_velocity_rad_s = Eigen::Vector3d::Zero());

  // new[k] = old[order[k]] for every array. `order` must be a permutation of 0..size()-1.
  void permute(const std::vector<std::uint32_t>& order);

  // Keeps the particles with keep[k] != 0 (in order); ids are kept.
  void compact(const std::vector<std::uint8_t>& keep);

  Eigen::Vector3d position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Eigen::Vector3d velocity(std::size_t i) const { return {vx[i], vy[i], vz[i]}; }
  Eigen::Vector3d angular_velocity(std::size_t i) const { return {wx[i], wy[i], wz[i]}; }
  Eigen::Vector3d force(std::size_t i) const { return {fx[i], fy[i], fz[i]}; }
  Eigen::Vector3d torque(std::size_t i) const { return {tx[i], ty[i], tz[i]}; }
  void set_velocity(std::size_t i, const Eigen::Vector3d& v) { vx[i] = v.x(); vy[i] = v.y(); vz[i] = v.z(); }
  void set_angular_velocity(std::size_t i, const Eigen::Vector3d& w) { wx[i] = w.x(); wy[i] = w.y(); wz[i] = w.z(); }

  // All double arrays, in a fixed order (serialisation, hashing, permutation).
  std::vector<std::vector<double>*> double_arrays();
  std::vector<const std::vector<double>*> double_arrays() const;
  // Bytes held by the arrays (capacity).
  std::size_t memory_bytes() const;
};

// Sphere mass [kg] and moment of inertia about a diameter [kg m^2].
double sphere_mass(double radius_m, double density_kg_m3);
inline double sphere_inertia(double mass_kg, double radius_m) { return 0.4 * mass_kg * radius_m * radius_m; }

}  // namespace vgdr::particles
