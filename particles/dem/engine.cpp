// DemEngine set-up, material and gravity changes, particle removal and the observers (masses,
// energies, state hash, memory).
#include "particles/dem.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "particles/dem/engine_internal.h"

namespace vgdr::particles {

using dem_detail::fail;

DemEngine::DemEngine(const Material& material, const DemParams& params, ParticleState particles)
    : material_(material), params_(params), p_(std::move(particles)) {
  chunks_ = params_.num_threads > 0 ? params_.num_threads : std::max(1, omp_get_max_threads());
  params_.num_threads = chunks_;
  check_setup();
  configure_grid();
}

void DemEngine::configure_grid() {
  K2_N_m_ = unloading_stiffness(material_.K1_N_m, material_.restitution);
  set_factor_ = 1.0 - material_.K1_N_m / K2_N_m_;
  kT_N_m_ = material_.tangential_stiffness_ratio * material_.K1_N_m;
  g_mag_ = params_.gravity_m_s2.norm();
  double r_max = 0.0;
  for (const double r : p_.radius) r_max = std::max(r_max, r);
  if (r_max == 0.0) r_max = params_.skin_m;
  const double cell = 2.0 * r_max + material_.cohesion_range_m + params_.skin_m;
  grid_.configure(params_.domain_lo_m, params_.domain_hi_m, cell, params_.periodic_y);
  list_valid_ = false;
}

void DemEngine::set_material(const Material& material) {
  const Material old = material_;
  material_ = material;
  try {
    check_setup();
  } catch (...) {
    material_ = old;
    throw;
  }
  configure_grid();  // the cohesion range changes the list cutoff: rebuild at the next step
  forces_valid_ = false;
}

void DemEngine::set_wall_friction(std::uint32_t wall, double mu_s, double mu_d) {
  if (!(mu_s >= 0.0) || !std::isfinite(mu_s)) fail("wall_friction", "mu_static", mu_s, "finite and >= 0");
  if (!(mu_d >= 0.0 && mu_d <= mu_s)) fail("wall_friction", "mu_dynamic", mu_d, "in [0, mu_static]");
  if (wall_mu_s_.size() <= wall) {
    wall_mu_s_.resize(wall + 1, std::numeric_limits<double>::quiet_NaN());
    wall_mu_d_.resize(wall + 1, std::numeric_limits<double>::quiet_NaN());
  }
  wall_mu_s_[wall] = mu_s;
  wall_mu_d_[wall] = mu_d;
}

void DemEngine::set_gravity(const Eigen::Vector3d& gravity_m_s2) {
  if (!gravity_m_s2.allFinite()) throw std::invalid_argument("dem.gravity_m_s2 must be finite");
  params_.gravity_m_s2 = gravity_m_s2;
  g_mag_ = gravity_m_s2.norm();
}

void DemEngine::zero_velocities() {
  for (auto* a : {&p_.vx, &p_.vy, &p_.vz, &p_.wx, &p_.wy, &p_.wz}) std::fill(a->begin(), a->end(), 0.0);
}

void DemEngine::remove_particles(const std::vector<std::uint8_t>& keep) {
  if (keep.size() != p_.size()) throw std::invalid_argument("remove_particles: keep has the wrong size");
  wall_hint_continuous_ = false;  // the walls' per-particle state no longer lines up
  wall_hint_permuted_ = false;
  wrapped_.clear();
  std::vector<std::uint32_t> new_index(p_.size(), ~0u);
  std::uint32_t m = 0;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) new_index[i] = m++;
  // Compact the neighbour list with its histories (rows of removed particles and pairs with them go).
  if (list_valid_) {
    HalfNeighborList nl;
    std::vector<PairHistory> nh;
    std::vector<std::uint8_t> ns;
    nl.offsets.push_back(0);
    for (std::size_t i = 0; i < keep.size(); ++i) {
      if (!keep[i]) continue;
      for (std::uint32_t k = list_.offsets[i]; k < list_.offsets[i + 1]; ++k) {
        const std::uint32_t j = list_.neighbors[k];
        if (!keep[j]) continue;
        nl.neighbors.push_back(new_index[j]);
        nh.push_back(pair_hist_[k]);
        ns.push_back(pair_sliding_[k]);
      }
      nl.offsets.push_back(static_cast<std::uint32_t>(nl.neighbors.size()));
    }
    list_ = std::move(nl);
    pair_hist_ = std::move(nh);
    pair_sliding_ = std::move(ns);
  }
  std::vector<WallHistory> wh;
  for (const auto& h : wall_hist_prev_) {
    if (!keep[h.particle]) continue;
    wh.push_back(h);
    wh.back().particle = new_index[h.particle];
  }
  wall_hist_prev_ = std::move(wh);
  p_.compact(keep);
  if (!list_valid_) {
    list_ = {};
    pair_hist_.clear();
    pair_sliding_.clear();
  }
  // The compacted list keeps the surviving contacts; the rebuild at the next step re-keys them by id.
  list_valid_ = false;
  forces_valid_ = false;
}

void DemEngine::move_rigidly(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  constexpr double kOrthonormalTolerance = 1e-12;
  if (!R.allFinite() || !t.allFinite() ||
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > kOrthonormalTolerance ||
      R.determinant() < 0.0) {
    throw std::invalid_argument("move_rigidly: the rotation must be a finite proper orthonormal matrix and the "
                                "translation finite");
  }
  const Eigen::Vector3d ey = Eigen::Vector3d::UnitY();
  if (params_.periodic_y && (R.col(1) != ey || R.row(1).transpose() != ey || t.y() != 0.0)) {
    throw std::invalid_argument("move_rigidly: a periodic slice may only turn about and move across its y axis");
  }
  const std::size_t n = p_.size();
  const Eigen::Vector3d lo = params_.domain_lo_m, hi = params_.domain_hi_m;
  std::vector<Eigen::Vector3d> moved(n);
  for (std::size_t i = 0; i < n; ++i) {
    moved[i] = R * p_.position(i) + t;
    if ((moved[i].array() < lo.array()).any() || (moved[i].array() >= hi.array()).any()) {
      throw std::invalid_argument("move_rigidly: particle " + std::to_string(p_.id[i]) +
                                  " would leave the domain (dem.domain_lo_m / domain_hi_m)");
    }
  }
  const auto turn = [&R](double& x, double& y, double& z) {
    const Eigen::Vector3d v = R * Eigen::Vector3d(x, y, z);
    x = v.x();
    y = v.y();
    z = v.z();
  };
  for (std::size_t i = 0; i < n; ++i) {
    p_.x[i] = moved[i].x();
    p_.y[i] = moved[i].y();
    p_.z[i] = moved[i].z();
    turn(p_.vx[i], p_.vy[i], p_.vz[i]);
    turn(p_.wx[i], p_.wy[i], p_.wz[i]);
    turn(p_.fx[i], p_.fy[i], p_.fz[i]);
    turn(p_.tx[i], p_.ty[i], p_.tz[i]);
  }
  // The list's reference positions move too: the displacement since the last build, hence the list,
  // stays valid (pair distances are unchanged).
  for (std::size_t i = 0; i < x_ref_.size(); ++i) {
    const Eigen::Vector3d r = R * Eigen::Vector3d(x_ref_[i], y_ref_[i], z_ref_[i]) + t;
    x_ref_[i] = r.x();
    y_ref_[i] = r.y();
    z_ref_[i] = r.z();
  }
  for (PairHistory& h : pair_hist_) turn(h.tx, h.ty, h.tz);
  for (WallHistory& h : wall_hist_prev_) {
    turn(h.tx, h.ty, h.tz);
    turn(h.nx, h.ny, h.nz);
  }
  for (std::vector<WallLoad>* loads : {&wall_loads_, &wall_load_sums_}) {
    for (WallLoad& w : *loads) {
      w.force_N = R * w.force_N;
      w.moment_origin_N_m = R * w.moment_origin_N_m + t.cross(w.force_N);
    }
  }
  wall_hint_continuous_ = false;  // every particle jumped: the walls screen them all at the next call
}

void DemEngine::reset_wall_load_accumulators() {
  for (auto& s : wall_load_sums_) s = WallLoad{};
  accumulated_steps_ = 0;
}

std::vector<WallTouch> DemEngine::wall_touches() const {
  // wall_hist_prev_ holds the histories of the last evaluation (max_overlap_m > 0 exactly while the
  // contact overlaps) and is what save() keeps and reorderings renumber.
  std::vector<WallTouch> out;
  for (const WallHistory& h : wall_hist_prev_) {
    if (h.max_overlap_m > 0.0) out.push_back({h.particle, h.wall, h.sliding != 0});
  }
  return out;
}

double DemEngine::total_mass_kg() const {
  double m = 0.0;
  for (const double mi : p_.mass) m += mi;
  return m;
}

Eigen::Vector3d DemEngine::center_of_mass_m() const {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  double m = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    s += p_.mass[i] * p_.position(i);
    m += p_.mass[i];
  }
  return m > 0.0 ? Eigen::Vector3d(s / m) : Eigen::Vector3d::Zero();
}

double DemEngine::moment_of_inertia(const Eigen::Vector3d& point_m, const Eigen::Vector3d& direction) const {
  const Eigen::Vector3d u = direction.normalized();
  double I = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Eigen::Vector3d r = p_.position(i) - point_m;
    const Eigen::Vector3d perp = r - r.dot(u) * u;
    I += p_.mass[i] * (perp.squaredNorm() + 0.4 * p_.radius[i] * p_.radius[i]);
  }
  return I;
}

double DemEngine::translational_kinetic_energy_J() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) e += 0.5 * p_.mass[i] * p_.velocity(i).squaredNorm();
  return e;
}

double DemEngine::rotational_kinetic_energy_J() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (p_.inv_inertia[i] > 0.0) e += 0.5 / p_.inv_inertia[i] * p_.angular_velocity(i).squaredNorm();
  return e;
}

namespace {

// FNV-1a 64-bit hash (state_hash).
struct Fnv {
  std::uint64_t h = 1469598103934665603ULL;
  void bytes(const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) {
      h ^= b[k];
      h *= 1099511628211ULL;
    }
  }
  template <class T>
  void pod(const T& v) { bytes(&v, sizeof(T)); }
  template <class T>
  void vec(const std::vector<T>& v) { bytes(v.data(), v.size() * sizeof(T)); }
};

}  // namespace

std::uint64_t DemEngine::state_hash() const {
  Fnv h;
  for (const auto* a : {&p_.x, &p_.y, &p_.z, &p_.vx, &p_.vy, &p_.vz, &p_.wx, &p_.wy, &p_.wz, &p_.fx, &p_.fy,
                        &p_.fz, &p_.tx, &p_.ty, &p_.tz})
    h.vec(*a);
  h.vec(p_.id);
  h.vec(pair_hist_);
  h.vec(pair_sliding_);
  for (const auto& w : wall_hist_prev_) {
    h.pod(w.particle); h.pod(w.wall);
    h.pod(w.tx); h.pod(w.ty); h.pod(w.tz); h.pod(w.max_overlap_m);
    h.pod(w.sliding);
  }
  h.pod(step_);
  return h.h;
}

std::size_t DemEngine::memory_bytes() const {
  std::size_t b = p_.memory_bytes();
  b += (list_.offsets.capacity() + list_.neighbors.capacity()) * sizeof(std::uint32_t);
  b += pair_hist_.capacity() * sizeof(PairHistory) + pair_sliding_.capacity();
  b += (x_ref_.capacity() + y_ref_.capacity() + z_ref_.capacity()) * sizeof(double);
  for (const auto& buf : buffers_) b += buf.capacity() * sizeof(double);
  b += wall_contacts_.capacity() * sizeof(WallContact);
  b += (wall_hist_.capacity() + wall_hist_prev_.capacity()) * sizeof(WallHistory);
  return b;
}

}  // namespace vgdr::particles
