#include "particles/particle_state.h"

#include <cassert>
#include <numbers>

namespace vgdr::particles {

double sphere_mass(double radius_m, double density_kg_m3) {
  return 4.0 / 3.0 * std::numbers::pi * radius_m * radius_m * radius_m * density_kg_m3;
}

void ParticleState::add(const Eigen::Vector3d& p, double r, double density, const Eigen::Vector3d& v,
                        const Eigen::Vector3d& w) {
  assert(r > 0.0 && density > 0.0);
  const std::uint32_t new_id = next_id++;
  x.push_back(p.x()); y.push_back(p.y()); z.push_back(p.z());
  vx.push_back(v.x()); vy.push_back(v.y()); vz.push_back(v.z());
  wx.push_back(w.x()); wy.push_back(w.y()); wz.push_back(w.z());
  for (auto* a : {&fx, &fy, &fz, &tx, &ty, &tz}) a->push_back(0.0);
  const double m = sphere_mass(r, density);
  radius.push_back(r);
  mass.push_back(m);
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / sphere_inertia(m, r));
  id.push_back(new_id);
}

std::vector<std::vector<double>*> ParticleState::double_arrays() {
  return {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz,
          &radius, &mass, &inv_mass, &inv_inertia};
}
std::vector<const std::vector<double>*> ParticleState::double_arrays() const {
  return {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz,
          &radius, &mass, &inv_mass, &inv_inertia};
}

void ParticleState::permute(const std::vector<std::uint32_t>& order) {
  assert(order.size() == size());
  std::vector<double> tmp(size());
  for (auto* a : double_arrays()) {
    for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = (*a)[order[k]];
    a->swap(tmp);
  }
  std::vector<std::uint32_t> tmp_id(size());
  for (std::size_t k = 0; k < order.size(); ++k) tmp_id[k] = id[order[k]];
  id.swap(tmp_id);
}

void ParticleState::compact(const std::vector<std::uint8_t>& keep) {
  assert(keep.size() == size());
  for (auto* a : double_arrays()) {
    std::size_t out = 0;
    for (std::size_t k = 0; k < keep.size(); ++k)
      if (keep[k]) (*a)[out++] = (*a)[k];
    a->resize(out);
  }
  std::size_t out = 0;
  for (std::size_t k = 0; k < keep.size(); ++k)
    if (keep[k]) id[out++] = id[k];
  id.resize(out);
}

std::size_t ParticleState::memory_bytes() const {
  std::size_t bytes = id.capacity() * sizeof(std::uint32_t);
  for (const auto* a : double_arrays()) bytes += a->capacity() * sizeof(double);
  return bytes;
}

}  // namespace vgdr::particles
