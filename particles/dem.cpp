#include "particles/dem.h"

#include <omp.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>

#include "particles/timestep.h"

namespace vgdr::particles {
namespace {

[[noreturn]] void fail(const char* prefix, const char* field, double v, const std::string& allowed) {
  std::ostringstream os;
  os.precision(17);
  os << prefix << '.' << field << " = " << v << " is invalid: must be " << allowed;
  throw std::invalid_argument(os.str());
}

std::string vec_str(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os.precision(9);
  os << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
  return os.str();
}

constexpr char kMagic[8] = {'V', 'G', 'D', 'R', 'D', 'E', 'M', '\0'};
constexpr std::uint32_t kVersion = 3;  // 2: contact diagnostics of the last step; 3: chunk boundaries

template <class T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void get(std::istream& in, T& v) {
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!in) throw std::runtime_error("DemEngine::load: truncated checkpoint stream");
}
template <class T>
void put_vec(std::ostream& o, const std::vector<T>& v) {
  put(o, static_cast<std::uint64_t>(v.size()));
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <class T>
void get_vec(std::istream& in, std::vector<T>& v) {
  std::uint64_t n = 0;
  get(in, n);
  if (n > (std::uint64_t{1} << 34) / sizeof(T)) throw std::runtime_error("DemEngine::load: corrupt array size");
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw std::runtime_error("DemEngine::load: truncated checkpoint stream");
}
void put_v3(std::ostream& o, const Eigen::Vector3d& v) { put(o, v.x()); put(o, v.y()); put(o, v.z()); }
void get_v3(std::istream& in, Eigen::Vector3d& v) { get(in, v.x()); get(in, v.y()); get(in, v.z()); }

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

inline std::uint64_t wall_key(std::uint32_t particle, std::uint32_t wall) {
  return (std::uint64_t{particle} << 32) | wall;
}

}  // namespace

void validate(const DemParams& p, const char* prefix) {
  if (!(p.timestep_s > 0.0) || !std::isfinite(p.timestep_s)) fail(prefix, "timestep_s", p.timestep_s, "finite and > 0");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(p.gravity_m_s2[a])) fail(prefix, "gravity_m_s2", p.gravity_m_s2[a], "finite");
  if (!(p.skin_m > 0.0) || !std::isfinite(p.skin_m)) fail(prefix, "skin_m", p.skin_m, "finite and > 0");
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(p.domain_lo_m[a])) fail(prefix, "domain_lo_m", p.domain_lo_m[a], "finite");
    if (!(p.domain_hi_m[a] > p.domain_lo_m[a]) || !std::isfinite(p.domain_hi_m[a]))
      fail(prefix, "domain_hi_m", p.domain_hi_m[a], "finite and > domain_lo_m in every component");
  }
  if (!(p.timestep_safety_fraction > 0.0 && p.timestep_safety_fraction <= 1.0))
    fail(prefix, "timestep_safety_fraction", p.timestep_safety_fraction, "in (0, 1]");
  if (p.num_threads < 0 || p.num_threads > 256) fail(prefix, "num_threads", p.num_threads, "in [0, 256]");
}

DemEngine::DemEngine(const Material& material, const DemParams& params, ParticleState particles)
    : material_(material), params_(params), p_(std::move(particles)) {
  chunks_ = params_.num_threads > 0 ? params_.num_threads : std::max(1, omp_get_max_threads());
  params_.num_threads = chunks_;
  check_setup();
  configure_grid();
}

void DemEngine::check_setup() const {
  validate(material_);
  validate(params_);
  const std::size_t n = p_.size();
  for (const auto* a : p_.double_arrays())
    if (a->size() != n) throw std::invalid_argument("particles: SoA arrays have different lengths");
  if (p_.id.size() != n) throw std::invalid_argument("particles: id array has a different length");
  double r_min = std::numeric_limits<double>::infinity(), r_max = 0.0, m_min = r_min;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(p_.radius[i] > 0.0) || !std::isfinite(p_.radius[i])) {
      std::ostringstream os;
      os << "particles.radius of particle " << p_.id[i] << " = " << p_.radius[i] << " is invalid: must be > 0";
      throw std::invalid_argument(os.str());
    }
    if (!(p_.mass[i] > 0.0) || !(p_.inv_inertia[i] >= 0.0) || !std::isfinite(p_.inv_mass[i]) ||
        !std::isfinite(p_.inv_inertia[i])) {
      std::ostringstream os;
      os << "particles.mass of particle " << p_.id[i] << " = " << p_.mass[i] << " is invalid: must be > 0";
      throw std::invalid_argument(os.str());
    }
    const Eigen::Vector3d x = p_.position(i);
    for (int a = 0; a < 3; ++a) {
      const bool periodic_axis = params_.periodic_y && a == 1;
      const bool inside = periodic_axis ? (x[a] >= params_.domain_lo_m[a] && x[a] < params_.domain_hi_m[a])
                                        : (x[a] >= params_.domain_lo_m[a] && x[a] <= params_.domain_hi_m[a]);
      if (!inside) {
        std::ostringstream os;
        os << "particles: particle " << p_.id[i] << " at " << vec_str(x) << " is outside the domain box "
           << vec_str(params_.domain_lo_m) << " .. " << vec_str(params_.domain_hi_m);
        throw std::invalid_argument(os.str());
      }
    }
    r_min = std::min(r_min, p_.radius[i]);
    r_max = std::max(r_max, p_.radius[i]);
    m_min = std::min(m_min, p_.mass[i]);
  }
  if (n > 0 && material_.cohesion_range_m > r_min) {
    fail("material", "cohesion_range_m", material_.cohesion_range_m,
         "<= the smallest particle radius (" + std::to_string(r_min) + " m)");
  }
  if (params_.periodic_y && n > 0) {
    const double cut = 2.0 * r_max + material_.cohesion_range_m + params_.skin_m;
    const double L = params_.domain_hi_m.y() - params_.domain_lo_m.y();
    if (L < 2.0 * cut) {
      fail("dem", "domain_hi_m", params_.domain_hi_m.y(),
           "such that the periodic length along y >= 2 x (2 r_max + cohesion range + skin) = " +
               std::to_string(2.0 * cut) + " m (minimum image)");
    }
  }
  if (n > 0) {
    const double K2 = unloading_stiffness(material_.K1_N_m, material_.restitution);
    const double dt_crit = critical_timestep(material_.K1_N_m, K2, m_min);
    const double dt_max = params_.timestep_safety_fraction * dt_crit;
    if (params_.timestep_s > dt_max && !params_.allow_unsafe_timestep) {
      fail("dem", "timestep_s", params_.timestep_s,
           "<= timestep_safety_fraction x critical_timestep = " + std::to_string(params_.timestep_safety_fraction) +
               " x " + std::to_string(dt_crit) + " s (lightest mass " + std::to_string(m_min) +
               " kg, K2 = " + std::to_string(K2) + " N/m); set allow_unsafe_timestep to override");
    }
  }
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

void DemEngine::rebuild_neighbor_list() {
  const std::size_t n = p_.size();
  // 1. Active pair histories keyed by (lower id, higher id); tangential force is that on the lower id.
  struct Saved {
    std::uint64_t key;
    PairHistory h;
    std::uint8_t sliding;
  };
  std::vector<Saved> saved;
  if (list_.offsets.size() == n + 1) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t k = list_.offsets[i]; k < list_.offsets[i + 1]; ++k) {
        if (pair_hist_[k].max_overlap_m == 0.0) continue;
        const std::uint32_t j = list_.neighbors[k];
        const std::uint32_t a = p_.id[i], b = p_.id[j];
        PairHistory h = pair_hist_[k];
        if (a > b) { h.tx = -h.tx; h.ty = -h.ty; h.tz = -h.tz; }
        saved.push_back({a < b ? wall_key(a, b) : wall_key(b, a), h, pair_sliding_[k]});
      }
    }
    std::sort(saved.begin(), saved.end(), [](const Saved& l, const Saved& r) { return l.key < r.key; });
  }
  // 2. Spatial sort (cell order) for locality; remap wall histories to the new indices.
  const std::vector<std::uint32_t> order = cell_sort_order(p_, grid_);
  p_.permute(order);
  if (wall_hint_permuted_) {  // compose with the permutation not yet reported to the walls
    std::vector<std::uint32_t> composed(n);
    for (std::size_t k = 0; k < n; ++k) composed[k] = wall_hint_order_[order[k]];
    wall_hint_order_.swap(composed);
  } else {
    wall_hint_order_ = order;
    wall_hint_permuted_ = true;
  }
  if (wrapped_.size() == n) {
    std::vector<std::uint8_t> w(n);
    for (std::size_t k = 0; k < n; ++k) w[k] = wrapped_[order[k]];
    wrapped_.swap(w);
  }
  std::vector<std::uint32_t> new_index(n);
  for (std::size_t k = 0; k < n; ++k) new_index[order[k]] = static_cast<std::uint32_t>(k);
  for (auto& h : wall_hist_prev_) h.particle = new_index[h.particle];
  std::stable_sort(wall_hist_prev_.begin(), wall_hist_prev_.end(), [](const WallHistory& l, const WallHistory& r) {
    return wall_key(l.particle, l.wall) < wall_key(r.particle, r.wall);
  });
  // 3. New list; histories matched by pair identity.
  build_half_list(p_, grid_, material_.cohesion_range_m + params_.skin_m, list_);
  pair_hist_.assign(list_.pair_count(), PairHistory{0.0, 0.0, 0.0, 0.0});
  pair_sliding_.assign(list_.pair_count(), 0);
  if (!saved.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t k = list_.offsets[i]; k < list_.offsets[i + 1]; ++k) {
        const std::uint32_t a = p_.id[i], b = p_.id[list_.neighbors[k]];
        const std::uint64_t key = a < b ? wall_key(a, b) : wall_key(b, a);
        const auto it = std::lower_bound(saved.begin(), saved.end(), key,
                                         [](const Saved& s, std::uint64_t v) { return s.key < v; });
        if (it == saved.end() || it->key != key) continue;
        PairHistory h = it->h;
        if (a > b) { h.tx = -h.tx; h.ty = -h.ty; h.tz = -h.tz; }
        pair_hist_[k] = h;
        pair_sliding_[k] = it->sliding;
      }
    }
  }
  x_ref_ = p_.x;
  y_ref_ = p_.y;
  z_ref_ = p_.z;
  compute_chunk_rows();
  partition_chunks();
  list_valid_ = true;
  ++builds_;
}

void DemEngine::compute_chunk_rows() {
  const std::size_t n = p_.size();
  chunk_row_begin_.assign(static_cast<std::size_t>(chunks_) + 1, 0);
  chunk_row_begin_[static_cast<std::size_t>(chunks_)] = static_cast<std::uint32_t>(n);
  if (chunks_ == 1) return;  // one chunk holds every row: no work estimate needed
  // Work of row i in units of one list entry out of range: its entries + 2 (per-particle overhead)
  // + kContactExtra per entry that was in contact at the last step (its history carried over) + kWall
  // per wall contact of the last step. The weights are an estimate, not a fit: the one-thread profile
  // of the 20,000-particle drum gives ~111 ns of pair forces per row for ~2.2 contacts and ~3.5 entries
  // out of range, i.e. ~45 ns per contact if an entry out of range costs ~3 ns (assumed); a wall
  // contact is given the same weight. Checked with chunk timers: counting entries alone (contacts and
  // walls as 1 and 2) left the second of two chunks 28 % slower than the first in the 3,600-particle
  // drum, these weights 3 %. Boundaries by cumulative work. wall_hist_prev_ is sorted by particle
  // (rebuild_neighbor_list re-sorts it).
  constexpr double kContactExtra = 14.0, kWall = 15.0;
  std::vector<double> work_before(n + 1, 0.0);  // cumulative work of rows < i
  std::size_t k = 0;
  for (std::size_t r = 0; r < n; ++r) {
    std::size_t walls_r = 0, contacts_r = 0;
    while (k < wall_hist_prev_.size() && wall_hist_prev_[k].particle == r) ++k, ++walls_r;
    for (std::uint32_t e = list_.offsets[r]; e < list_.offsets[r + 1]; ++e)
      contacts_r += pair_hist_[e].max_overlap_m != 0.0 ? 1u : 0u;
    work_before[r + 1] = work_before[r] + double(list_.offsets[r + 1] - list_.offsets[r]) + 2.0 +
                         kContactExtra * double(contacts_r) + kWall * double(walls_r);
  }
  const double total = work_before[n];
  std::size_t i = 0;
  for (int c = 1; c < chunks_; ++c) {
    const double target = total * c / chunks_;
    while (i < n && work_before[i] < target) ++i;
    chunk_row_begin_[static_cast<std::size_t>(c)] = static_cast<std::uint32_t>(i);
  }
}

void DemEngine::partition_chunks() {
  const std::size_t n = p_.size();
  chunk_write_end_.assign(static_cast<std::size_t>(chunks_), 0);
  for (int c = 0; c < chunks_; ++c) {
    const std::uint32_t b = chunk_row_begin_[static_cast<std::size_t>(c)];
    const std::uint32_t e = chunk_row_begin_[static_cast<std::size_t>(c) + 1];
    std::uint32_t w = e;
    for (std::uint32_t r = b; r < e; ++r)
      for (std::uint32_t k = list_.offsets[r]; k < list_.offsets[r + 1]; ++k) w = std::max(w, list_.neighbors[k] + 1);
    chunk_write_end_[static_cast<std::size_t>(c)] = w;
  }
  buffers_.resize(static_cast<std::size_t>(chunks_));
  for (int c = 1; c < chunks_; ++c) buffers_[static_cast<std::size_t>(c)].assign(6 * n, 0.0);
  chunk_wall_loads_.resize(static_cast<std::size_t>(chunks_));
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

void DemEngine::match_wall_histories() {
  const std::size_t m = wall_contacts_.size();
  wall_hist_.resize(m);
  std::size_t ip = 0;
  const std::size_t np = wall_hist_prev_.size();
  std::vector<std::uint8_t> used;
  for (std::size_t k = 0; k < m;) {
    const std::uint64_t key = wall_key(wall_contacts_[k].particle, wall_contacts_[k].wall);
    std::size_t k2 = k + 1;
    while (k2 < m && wall_key(wall_contacts_[k2].particle, wall_contacts_[k2].wall) == key) ++k2;
    while (ip < np && wall_key(wall_hist_prev_[ip].particle, wall_hist_prev_[ip].wall) < key) ++ip;
    std::size_t ip2 = ip;
    while (ip2 < np && wall_key(wall_hist_prev_[ip2].particle, wall_hist_prev_[ip2].wall) == key) ++ip2;
    // Matched flags of the previous contacts: a bit mask for the usual handful, a vector beyond 64.
    const std::size_t n_prev = ip2 - ip;
    std::uint64_t used_bits = 0;
    if (n_prev > 64) used.assign(n_prev, 0);
    const auto is_used = [&](std::size_t o) { return n_prev > 64 ? used[o] != 0 : ((used_bits >> o) & 1u) != 0; };
    const auto set_used = [&](std::size_t o) {
      if (n_prev > 64) used[o] = 1;
      else used_bits |= std::uint64_t{1} << o;
    };
    for (std::size_t q = k; q < k2; ++q) {
      const WallContact& c = wall_contacts_[q];
      WallHistory h{c.particle, c.wall, 0.0, 0.0, 0.0, 0.0, c.normal.x(), c.normal.y(), c.normal.z(), 0};
      double best = 0.5;  // same contact if the normal turned by less than 60 degrees
      std::size_t best_idx = ip2;
      for (std::size_t o = ip; o < ip2; ++o) {
        const WallHistory& prev = wall_hist_prev_[o];
        if (is_used(o - ip) || prev.max_overlap_m == 0.0) continue;
        const double dot = prev.nx * c.normal.x() + prev.ny * c.normal.y() + prev.nz * c.normal.z();
        if (dot > best) { best = dot; best_idx = o; }
      }
      if (best_idx < ip2) {
        set_used(best_idx - ip);
        const WallHistory& prev = wall_hist_prev_[best_idx];
        h.tx = prev.tx; h.ty = prev.ty; h.tz = prev.tz;
        h.max_overlap_m = prev.max_overlap_m;
        h.sliding = prev.sliding;
      }
      wall_hist_[q] = h;
    }
    ip = ip2;
    k = k2;
  }
}

namespace {

// The assembled contact law of a material for one contact type: the given friction, cohesion on
// when the cohesive kernel runs (well width `range_m`, depth K |g| per kg of the cohesion mass).
ContactLaw material_contact_law(const Material& m, double K2_N_m, double set_factor, const FrictionParams& friction,
                                bool cohesive, double range_m, double g_mag_m_s2) {
  ContactLaw law;
  law.K1_N_m = m.K1_N_m;
  law.K2_N_m = K2_N_m;
  law.set_factor = set_factor;
  law.friction = friction;
  law.cohesion = cohesive;
  law.cohesion_range_m = range_m;
  law.well_depth_per_kg_N_kg = m.bond_number * g_mag_m_s2;
  return law;
}

}  // namespace

template <bool Cohesive, bool PeriodicY>
void DemEngine::pair_forces(int chunk, double* f[6], ChunkStats& s) {
  const double* __restrict x = p_.x.data();
  const double* __restrict y = p_.y.data();
  const double* __restrict z = p_.z.data();
  const double* __restrict vx = p_.vx.data();
  const double* __restrict vy = p_.vy.data();
  const double* __restrict vz = p_.vz.data();
  const double* __restrict wx = p_.wx.data();
  const double* __restrict wy = p_.wy.data();
  const double* __restrict wz = p_.wz.data();
  const double* __restrict rad = p_.radius.data();
  const double* __restrict mass = p_.mass.data();
  double* __restrict fx = f[0];
  double* __restrict fy = f[1];
  double* __restrict fz = f[2];
  double* __restrict tx = f[3];
  double* __restrict ty = f[4];
  double* __restrict tz = f[5];
  const std::uint32_t* __restrict off = list_.offsets.data();
  const std::uint32_t* __restrict nbr = list_.neighbors.data();
  PairHistory* __restrict hist = pair_hist_.data();
  std::uint8_t* __restrict sliding = pair_sliding_.data();

  const double range = Cohesive ? material_.cohesion_range_m : 0.0;
  const ContactLaw law = material_contact_law(material_, K2_N_m_, set_factor_,
                                              FrictionParams{kT_N_m_, material_.mu_s_pp, material_.mu_d_pp},
                                              Cohesive, range, g_mag_);
  const double dt = slip_dt_;
  const double L = params_.domain_hi_m.y() - params_.domain_lo_m.y(), half_L = 0.5 * L;

  std::size_t contacts = 0, cohesive = 0, slide = 0;
  double max_ov = 0.0;
  const std::uint32_t rb = chunk_row_begin_[static_cast<std::size_t>(chunk)];
  const std::uint32_t re = chunk_row_begin_[static_cast<std::size_t>(chunk) + 1];
  for (std::uint32_t i = rb; i < re; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i], ri = rad[i];
    const Eigen::Vector3d vi(vx[i], vy[i], vz[i]), wi(wx[i], wy[i], wz[i]);
    Eigen::Vector3d fi = Eigen::Vector3d::Zero(), ti = Eigen::Vector3d::Zero();
    for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
      const std::uint32_t j = nbr[k];
      double dy = yi - y[j];
      if constexpr (PeriodicY) {
        if (dy > half_L) dy -= L;
        else if (dy < -half_L) dy += L;
      }
      const Eigen::Vector3d d(xi - x[j], dy, zi - z[j]);
      const double r2 = d.squaredNorm();
      const double rj = rad[j];
      const double rsum = ri + rj;
      const double cut = rsum + range;
      PairHistory& h = hist[k];
      if (r2 >= cut * cut) {
        if (h.max_overlap_m != 0.0) { h = PairHistory{0.0, 0.0, 0.0, 0.0}; sliding[k] = 0; }
        continue;
      }
      const double dist = std::sqrt(r2);
      ContactInput in;
      in.overlap_m = rsum - dist;
      in.normal = d * (1.0 / dist);  // from j to i
      in.slip_dt_s = dt;
      if constexpr (Cohesive) in.cohesion_mass_kg = pair_cohesion_mass(mass[i], mass[j]);
      // Lever arms to the contact point at the middle of the overlap: a_i + a_j = dist, so the pair
      // exerts no net torque about any point (angular momentum is conserved exactly).
      double ai = 0.0, aj = 0.0;
      if (in.overlap_m > 0.0) {
        ai = ri - 0.5 * in.overlap_m;
        aj = rj - 0.5 * in.overlap_m;
        const Eigen::Vector3d vj(vx[j], vy[j], vz[j]), wj(wx[j], wy[j], wz[j]);
        in.relative_velocity_m_s = (vi - vj) - (ai * wi + aj * wj).cross(in.normal);
      }
      const ContactForce cf =
          contact_force(law, in, ContactHistory{Eigen::Vector3d(h.tx, h.ty, h.tz), h.max_overlap_m, sliding[k] != 0});
      const ContactHistory& after = cf.history;
      h = PairHistory{after.tangential_force_N.x(), after.tangential_force_N.y(), after.tangential_force_N.z(),
                      after.max_overlap_m};
      sliding[k] = after.sliding ? 1 : 0;
      cohesive += cf.cohesive ? 1u : 0u;
      if (!cf.acts) continue;
      if (cf.touching) {
        ++contacts;
        if (in.overlap_m > max_ov * rsum) max_ov = in.overlap_m / rsum;  // divides only when the maximum grows
        slide += after.sliding ? 1u : 0u;
      }
      const Eigen::Vector3d& fpair = cf.force_N;
      const Eigen::Vector3d& tpair_unit = cf.torque_per_lever_N;
      fi += fpair;
      ti += ai * tpair_unit;
      fx[j] -= fpair.x(); fy[j] -= fpair.y(); fz[j] -= fpair.z();
      tx[j] += aj * tpair_unit.x(); ty[j] += aj * tpair_unit.y(); tz[j] += aj * tpair_unit.z();
    }
    fx[i] += fi.x(); fy[i] += fi.y(); fz[i] += fi.z();
    tx[i] += ti.x(); ty[i] += ti.y(); tz[i] += ti.z();
  }
  s.pair_contacts += contacts;
  s.cohesive_pairs += cohesive;
  s.sliding += slide;
  s.max_overlap = std::max(s.max_overlap, max_ov);
}

template <bool Cohesive>
void DemEngine::wall_forces(int chunk, double* f[6], ChunkStats& s, std::vector<WallLoad>& loads) {
  const ContactLaw material_law = material_contact_law(
      material_, K2_N_m_, set_factor_, FrictionParams{kT_N_m_, material_.mu_s_pw, material_.mu_d_pw}, Cohesive,
      material_.cohesion_range_m, g_mag_);
  const double dt = slip_dt_;
  const std::uint32_t kb = chunk_wall_begin_[static_cast<std::size_t>(chunk)];
  const std::uint32_t ke = chunk_wall_begin_[static_cast<std::size_t>(chunk) + 1];
  for (std::uint32_t k = kb; k < ke; ++k) {
    const WallContact& c = wall_contacts_[k];
    WallHistory& h = wall_hist_[k];
    const std::uint32_t i = c.particle;
    const double ri = p_.radius[i];
    ContactLaw law = material_law;
    if (c.wall < wall_mu_s_.size() && !std::isnan(wall_mu_s_[c.wall])) {
      law.friction.mu_static = wall_mu_s_[c.wall];
      law.friction.mu_dynamic = wall_mu_d_[c.wall];
    }
    ContactInput in;
    in.overlap_m = c.overlap_m;
    in.normal = c.normal;
    in.slip_dt_s = dt;
    if constexpr (Cohesive) in.cohesion_mass_kg = p_.mass[i];
    if (c.overlap_m > 0.0) {
      const Eigen::Vector3d vi(p_.vx[i], p_.vy[i], p_.vz[i]), wi(p_.wx[i], p_.wy[i], p_.wz[i]);
      in.relative_velocity_m_s = vi - ri * wi.cross(c.normal) - c.wall_velocity_m_s;
    }
    const ContactForce cf =
        contact_force(law, in, ContactHistory{Eigen::Vector3d(h.tx, h.ty, h.tz), h.max_overlap_m, h.sliding != 0});
    const ContactHistory& after = cf.history;
    h.tx = after.tangential_force_N.x(); h.ty = after.tangential_force_N.y(); h.tz = after.tangential_force_N.z();
    h.max_overlap_m = after.max_overlap_m;
    h.sliding = after.sliding ? 1 : 0;
    s.cohesive_walls += cf.cohesive ? 1u : 0u;
    if (!cf.acts) continue;
    if (cf.touching) {
      ++s.wall_contacts;
      if (c.overlap_m > s.max_overlap * (2.0 * ri)) s.max_overlap = c.overlap_m / (2.0 * ri);
      s.sliding += after.sliding ? 1u : 0u;
    }
    const Eigen::Vector3d& F = cf.force_N;
    const Eigen::Vector3d T = ri * cf.torque_per_lever_N;
    f[0][i] += F.x(); f[1][i] += F.y(); f[2][i] += F.z();
    f[3][i] += T.x(); f[4][i] += T.y(); f[5][i] += T.z();
    WallLoad& L = loads[c.wall];
    L.force_N -= F;
    L.moment_origin_N_m -= c.point_m.cross(F);
  }
}

void DemEngine::compute_forces(WallContactSource& walls) {
  const std::size_t n = p_.size();
  ParticleMotionHint hint;
  hint.source = hint_identity_.token.get();
  hint.call = ++wall_calls_;
  hint.previous_call = wall_hint_continuous_ ? hint.call - 1 : 0;
  hint.max_displacement_m = wall_hint_displacement_m_;
  // remove_particles() clears the pending permutation, so a pending one is always of the current n.
  assert(!wall_hint_permuted_ || wall_hint_order_.size() == n);
  hint.order = wall_hint_permuted_ ? wall_hint_order_.data() : nullptr;
  hint.jumped = params_.periodic_y && wrapped_.size() == n ? wrapped_.data() : nullptr;
  hint.box_lo_m = params_.domain_lo_m;
  hint.box_hi_m = params_.domain_hi_m;
  walls.find_contacts_hinted(p_, material_.cohesion_range_m, wall_contacts_, hint);
  wall_hint_continuous_ = true;
  wall_hint_displacement_m_ = 0.0;
  wall_hint_permuted_ = false;
  const auto by_key = [](const WallContact& a, const WallContact& b) {
    return wall_key(a.particle, a.wall) < wall_key(b.particle, b.wall);
  };
  if (!std::is_sorted(wall_contacts_.begin(), wall_contacts_.end(), by_key))
    std::stable_sort(wall_contacts_.begin(), wall_contacts_.end(), by_key);
  std::uint32_t max_wall = 0;
  for (const auto& c : wall_contacts_) {
    if (c.particle >= n) {
      throw std::invalid_argument("WallContactSource returned a contact for particle index " +
                                  std::to_string(c.particle) + " >= particle count " + std::to_string(n));
    }
    max_wall = std::max(max_wall, c.wall + 1);
  }
  if (wall_loads_.size() < max_wall) {
    wall_loads_.resize(max_wall);
    wall_load_sums_.resize(max_wall);
  }
  match_wall_histories();
  chunk_wall_begin_.assign(static_cast<std::size_t>(chunks_) + 1, 0);
  for (int c = 1; c <= chunks_; ++c) {
    const std::uint32_t row = chunk_row_begin_[static_cast<std::size_t>(c)];
    const auto it = std::lower_bound(wall_contacts_.begin(), wall_contacts_.end(), row,
                                     [](const WallContact& wc, std::uint32_t r) { return wc.particle < r; });
    chunk_wall_begin_[static_cast<std::size_t>(c)] = static_cast<std::uint32_t>(it - wall_contacts_.begin());
  }
  chunk_wall_begin_[static_cast<std::size_t>(chunks_)] = static_cast<std::uint32_t>(wall_contacts_.size());

  std::vector<ChunkStats> stats(static_cast<std::size_t>(chunks_), ChunkStats{0, 0, 0, 0, 0, 0.0});
  const bool cohesive = cohesive_kernel();
  const bool periodic = params_.periodic_y;
  auto run_chunk = [&](int c) {
    const auto cu = static_cast<std::size_t>(c);
    double* f[6];
    std::uint32_t zero_begin = 0, zero_end = static_cast<std::uint32_t>(n);
    if (c == 0) {
      f[0] = p_.fx.data(); f[1] = p_.fy.data(); f[2] = p_.fz.data();
      f[3] = p_.tx.data(); f[4] = p_.ty.data(); f[5] = p_.tz.data();
    } else {
      for (int a = 0; a < 6; ++a) f[a] = buffers_[cu].data() + static_cast<std::size_t>(a) * n;
      zero_begin = chunk_row_begin_[cu];
      zero_end = chunk_write_end_[cu];
    }
    for (int a = 0; a < 6; ++a) std::fill(f[a] + zero_begin, f[a] + zero_end, 0.0);
    auto& loads = chunk_wall_loads_[cu];
    loads.assign(wall_loads_.size(), WallLoad{});
    if (cohesive) {
      if (periodic) pair_forces<true, true>(c, f, stats[cu]);
      else pair_forces<true, false>(c, f, stats[cu]);
      wall_forces<true>(c, f, stats[cu], loads);
    } else {
      if (periodic) pair_forces<false, true>(c, f, stats[cu]);
      else pair_forces<false, false>(c, f, stats[cu]);
      wall_forces<false>(c, f, stats[cu], loads);
    }
  };
  if (chunks_ == 1) {
    run_chunk(0);
  } else {
    // The chunk decomposition (not the team) fixes the result, so small systems run the chunks
    // serially: OpenMP fork/join would cost more than the work.
    const bool par = use_threads();
    if (par) {
#pragma omp parallel for num_threads(chunks_) schedule(static, 1)
      for (int c = 0; c < chunks_; ++c) run_chunk(c);
    } else {
      for (int c = 0; c < chunks_; ++c) run_chunk(c);
    }
    // Fixed-order reduction: F = F_0 + F_1 + ... + F_{chunks-1}.
    for (int c = 1; c < chunks_; ++c) {
      const auto cu = static_cast<std::size_t>(c);
      const std::size_t b = chunk_row_begin_[cu], e = chunk_write_end_[cu];
      double* dst[6] = {p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data()};
      const double* src = buffers_[cu].data();
      for_ranges(par, e - b, [&](std::size_t lo, std::size_t hi, int) {
        for (int a = 0; a < 6; ++a) {
          const double* sa = src + static_cast<std::size_t>(a) * n + b;
          double* da = dst[a] + b;
          for (std::size_t i = lo; i < hi; ++i) da[i] += sa[i];
        }
      });
    }
  }
  ContactDiagnostics d;
  for (std::size_t w = 0; w < wall_loads_.size(); ++w) wall_loads_[w] = WallLoad{};
  for (int c = 0; c < chunks_; ++c) {
    const auto& s = stats[static_cast<std::size_t>(c)];
    d.pair_contacts += s.pair_contacts;
    d.wall_contacts += s.wall_contacts;
    d.cohesive_pair_contacts += s.cohesive_pairs;
    d.cohesive_wall_contacts += s.cohesive_walls;
    d.sliding_contacts += s.sliding;
    d.max_overlap_over_diameter = std::max(d.max_overlap_over_diameter, s.max_overlap);
    const auto& loads = chunk_wall_loads_[static_cast<std::size_t>(c)];
    for (std::size_t w = 0; w < wall_loads_.size(); ++w) {
      wall_loads_[w].force_N += loads[w].force_N;
      wall_loads_[w].moment_origin_N_m += loads[w].moment_origin_N_m;
    }
  }
  d.coordination_number = n > 0 ? 2.0 * double(d.pair_contacts) / double(n) : 0.0;
  diag_ = d;
  peak_overlap_ = std::max(peak_overlap_, d.max_overlap_over_diameter);
  std::swap(wall_hist_, wall_hist_prev_);
  forces_valid_ = true;
}

template <class F>
void DemEngine::for_ranges(bool par, std::size_t n, F&& f) const {
  if (!par) {
    f(std::size_t{0}, n, 0);
    return;
  }
#pragma omp parallel num_threads(chunks_)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    f(n * t / nt, n * (t + 1) / nt, static_cast<int>(t));
  }
}

namespace {

struct DriftConstants {
  double dt, lox, loy, loz, hix, hiy, hiz, ylo, yhi, L, skin_half2;
};

// v += (F/m + g) hdt, w += T/I hdt over rows [b, e) (restrict parameters so that GCC vectorises it).
void half_kick_rows(std::size_t b, std::size_t e, double hdt, double gx, double gy, double gz,
                    double* __restrict vx, double* __restrict vy, double* __restrict vz, double* __restrict wx,
                    double* __restrict wy, double* __restrict wz, const double* __restrict fx,
                    const double* __restrict fy, const double* __restrict fz, const double* __restrict tx,
                    const double* __restrict ty, const double* __restrict tz, const double* __restrict inv_m,
                    const double* __restrict inv_I) {
  for (std::size_t i = b; i < e; ++i) {
    const double im = inv_m[i], iI = inv_I[i];
    vx[i] += (fx[i] * im + gx) * hdt;
    vy[i] += (fy[i] * im + gy) * hdt;
    vz[i] += (fz[i] * im + gz) * hdt;
    wx[i] += tx[i] * iI * hdt;
    wy[i] += ty[i] * iI * hdt;
    wz[i] += tz[i] * iI * hdt;
  }
}

void half_kick(ParticleState& p, std::size_t b, std::size_t e, double hdt, const Eigen::Vector3d& g) {
  half_kick_rows(b, e, hdt, g.x(), g.y(), g.z(), p.vx.data(), p.vy.data(), p.vz.data(), p.wx.data(), p.wy.data(),
                 p.wz.data(), p.fx.data(), p.fy.data(), p.fz.data(), p.tx.data(), p.ty.data(), p.tz.data(),
                 p.inv_mass.data(), p.inv_inertia.data());
}

// x += v dt over rows [b, e) (wrapped in y if periodic), the domain check and the list-displacement
// check. ok becomes 0 if a row left the domain or went non-finite; rebuild 1 if a row moved more than
// skin/2 since the last list build (reference positions xr, yr, zr).
template <bool Periodic>
void drift_rows(std::size_t b, std::size_t e, const DriftConstants& k, double* __restrict x, double* __restrict y,
                double* __restrict z, const double* __restrict vx, const double* __restrict vy,
                const double* __restrict vz, const double* __restrict wx, const double* __restrict wy,
                const double* __restrict wz, const double* __restrict xr, const double* __restrict yr,
                const double* __restrict zr, std::uint8_t* __restrict wrapped, int& ok_out, int& rebuild_out,
                double& max_v2_out) {
  const double dt = k.dt, L = k.L, half_L = 0.5 * k.L, ylo = k.ylo, yhi = k.yhi;
  const double big = std::numeric_limits<double>::max();
  int ok = 1, rebuild = 0;
  double max_v2 = 0.0;
  for (std::size_t i = b; i < e; ++i) {
    const double xx = x[i] + vx[i] * dt, zz = z[i] + vz[i] * dt;
    double yy = y[i] + vy[i] * dt;
    max_v2 = std::max(max_v2, vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
    if constexpr (Periodic) {
      const bool wrap = (yy >= yhi) | (yy < ylo);
      wrapped[i] = wrap ? 1 : 0;
      yy = yy >= yhi ? yy - L : (yy < ylo ? yy + L : yy);
    }
    x[i] = xx; y[i] = yy; z[i] = zz;
    // NaN fails every comparison; a non-finite spin makes the sum non-finite.
    const bool in_y = Periodic ? ((yy >= ylo) & (yy < yhi)) : ((yy >= k.loy) & (yy <= k.hiy));
    const bool inside = (xx >= k.lox) & (xx <= k.hix) & (zz >= k.loz) & (zz <= k.hiz) & in_y &
                        (std::abs(wx[i] + wy[i] + wz[i]) <= big);
    ok &= inside ? 1 : 0;
    double dy = yy - yr[i];
    if constexpr (Periodic) dy = dy > half_L ? dy - L : (dy < -half_L ? dy + L : dy);
    const double dx = xx - xr[i], dz = zz - zr[i];
    rebuild |= (dx * dx + dy * dy + dz * dz > k.skin_half2) ? 1 : 0;
  }
  ok_out &= ok;
  rebuild_out |= rebuild;
  max_v2_out = std::max(max_v2_out, max_v2);
}

}  // namespace

void DemEngine::step(WallContactSource& walls) {
  const std::size_t n = p_.size();
  if (!list_valid_) rebuild_neighbor_list();
  if (!forces_valid_) {
    slip_dt_ = 0.0;  // a pure evaluation at the current state: histories are not advanced
    compute_forces(walls);
  }
  const double dt = params_.timestep_s, hdt = 0.5 * dt;
  const Eigen::Vector3d g = params_.gravity_m_s2;
  const double ylo = params_.domain_lo_m.y(), yhi = params_.domain_hi_m.y(), L = yhi - ylo;
  const Eigen::Vector3d lo = params_.domain_lo_m, hi = params_.domain_hi_m;
  const bool periodic = params_.periodic_y;
  const double skin_half2 = 0.25 * params_.skin_m * params_.skin_m;
  const bool par = use_threads();
  std::vector<int> ok_t(static_cast<std::size_t>(chunks_), 1), rebuild_t(static_cast<std::size_t>(chunks_), 0);
  std::vector<double> max_v2_t(static_cast<std::size_t>(chunks_), 0.0);
  if (periodic) wrapped_.resize(n);
  auto kick_drift = [&](std::size_t b, std::size_t e, int t) {
    half_kick(p_, b, e, hdt, g);
    const DriftConstants k{dt, lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z(), ylo, yhi, L, skin_half2};
    int ok = 1, rebuild = 0;
    double max_v2 = 0.0;
    if (periodic) {
      drift_rows<true>(b, e, k, p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(), p_.vy.data(), p_.vz.data(),
                       p_.wx.data(), p_.wy.data(), p_.wz.data(), x_ref_.data(), y_ref_.data(), z_ref_.data(),
                       wrapped_.data(), ok, rebuild, max_v2);
    } else {
      drift_rows<false>(b, e, k, p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(), p_.vy.data(), p_.vz.data(),
                        p_.wx.data(), p_.wy.data(), p_.wz.data(), x_ref_.data(), y_ref_.data(), z_ref_.data(),
                        nullptr, ok, rebuild, max_v2);
    }
    ok_t[static_cast<std::size_t>(t)] &= ok;
    rebuild_t[static_cast<std::size_t>(t)] |= rebuild;
    max_v2_t[static_cast<std::size_t>(t)] = std::max(max_v2_t[static_cast<std::size_t>(t)], max_v2);
  };
  for_ranges(par, n, kick_drift);
  int ok = 1, rebuild = 0;
  double max_v2 = 0.0;
  for (int t = 0; t < chunks_; ++t) {
    ok &= ok_t[static_cast<std::size_t>(t)];
    rebuild |= rebuild_t[static_cast<std::size_t>(t)];
    max_v2 = std::max(max_v2, max_v2_t[static_cast<std::size_t>(t)]);
  }
  // |x_new - x_old| = |v| dt to rounding (a few ulp of |x| <= 1e3 m and of |v| dt); wraps are flagged.
  // A non-finite speed leaves the bound non-finite, which the walls treat as no guarantee.
  wall_hint_displacement_m_ += std::sqrt(max_v2) * dt * (1.0 + 1e-12) + 1e-12;
  ++step_;
  time_s_ = double(step_) * dt;
  if (!ok) report_bad_state();
  if (rebuild) rebuild_neighbor_list();
  slip_dt_ = dt;
  compute_forces(walls);
  auto kick = [&](std::size_t b, std::size_t e, int) { half_kick(p_, b, e, hdt, g); };
  for_ranges(par, n, kick);
  for (std::size_t w = 0; w < wall_loads_.size(); ++w) {
    wall_load_sums_[w].force_N += wall_loads_[w].force_N;
    wall_load_sums_[w].moment_origin_N_m += wall_loads_[w].moment_origin_N_m;
  }
  ++accumulated_steps_;
}

void DemEngine::run(std::size_t steps, WallContactSource& walls) {
  for (std::size_t s = 0; s < steps; ++s) step(walls);
}

void DemEngine::report_bad_state() const {
  const Eigen::Vector3d lo = params_.domain_lo_m, hi = params_.domain_hi_m;
  const double dt = params_.timestep_s;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Eigen::Vector3d x = p_.position(i), v = p_.velocity(i), w = p_.angular_velocity(i);
    std::ostringstream os;
    os.precision(9);
    if (!x.allFinite() || !v.allFinite() || !w.allFinite()) {
      os << "DEM run stopped at step " << step_ << ": particle " << p_.id[i] << " has a non-finite state (x = "
         << vec_str(x) << ", v = " << vec_str(v) << ", omega = " << vec_str(w)
         << "); likely cause: time step " << dt << " s too large for the contact stiffness, or overlapping "
         << "initial positions producing huge forces";
      throw DemRunError(os.str(), p_.id[i], step_);
    }
    bool inside = x.x() >= lo.x() && x.x() <= hi.x() && x.z() >= lo.z() && x.z() <= hi.z() &&
                  x.y() >= lo.y() && (params_.periodic_y ? x.y() < hi.y() : x.y() <= hi.y());
    if (!inside) {
      os << "DEM run stopped at step " << step_ << ": particle " << p_.id[i] << " escaped the domain box "
         << vec_str(lo) << " .. " << vec_str(hi) << " at x = " << vec_str(x) << " with v = " << vec_str(v)
         << " (|v| dt = " << v.norm() * dt << " m); likely cause: a gap or a wrong normal in a wall mesh, "
         << "a wall missing from the contact source, stiffness K1 too low for the load (deep overlaps), "
         << "a time step too large, or a domain box smaller than the vessel";
      throw DemRunError(os.str(), p_.id[i], step_);
    }
  }
  throw DemRunError("DEM run stopped at step " + std::to_string(step_) + ": invalid state", 0, step_);
}

void DemEngine::reset_wall_load_accumulators() {
  for (auto& s : wall_load_sums_) s = WallLoad{};
  accumulated_steps_ = 0;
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

void DemEngine::save(std::ostream& o) const {
  o.write(kMagic, sizeof kMagic);
  put(o, kVersion);
  const Material& m = material_;
  for (const double v : {m.density_kg_m3, m.K1_N_m, m.restitution, m.tangential_stiffness_ratio, m.mu_s_pp, m.mu_d_pp,
                         m.mu_s_pw, m.mu_d_pw, m.bond_number, m.cohesion_range_m})
    put(o, v);
  const DemParams& p = params_;
  put(o, p.timestep_s);
  put_v3(o, p.gravity_m_s2);
  put(o, p.skin_m);
  put_v3(o, p.domain_lo_m);
  put_v3(o, p.domain_hi_m);
  put(o, static_cast<std::uint8_t>(p.periodic_y));
  put(o, p.timestep_safety_fraction);
  put(o, static_cast<std::uint8_t>(p.allow_unsafe_timestep));
  put(o, static_cast<std::int32_t>(p.num_threads));
  put(o, static_cast<std::uint8_t>(p.force_cohesive_kernel));
  for (const auto* a : p_.double_arrays()) put_vec(o, *a);
  put_vec(o, p_.id);
  put(o, p_.next_id);
  put_vec(o, list_.offsets);
  put_vec(o, list_.neighbors);
  put_vec(o, pair_hist_);
  put_vec(o, pair_sliding_);
  put_vec(o, x_ref_);
  put_vec(o, y_ref_);
  put_vec(o, z_ref_);
  put(o, static_cast<std::uint8_t>(list_valid_));
  put(o, static_cast<std::uint8_t>(forces_valid_));
  put(o, static_cast<std::uint64_t>(wall_hist_prev_.size()));
  for (const auto& w : wall_hist_prev_) {
    put(o, w.particle); put(o, w.wall);
    for (const double v : {w.tx, w.ty, w.tz, w.max_overlap_m, w.nx, w.ny, w.nz}) put(o, v);
    put(o, w.sliding);
  }
  put(o, static_cast<std::uint64_t>(wall_loads_.size()));
  for (std::size_t k = 0; k < wall_loads_.size(); ++k) {
    put_v3(o, wall_loads_[k].force_N); put_v3(o, wall_loads_[k].moment_origin_N_m);
    put_v3(o, wall_load_sums_[k].force_N); put_v3(o, wall_load_sums_[k].moment_origin_N_m);
  }
  put_vec(o, wall_mu_s_);
  put_vec(o, wall_mu_d_);
  put(o, accumulated_steps_);
  put(o, peak_overlap_);
  put(o, step_);
  put(o, time_s_);
  put(o, static_cast<std::uint64_t>(builds_));
  put(o, diag_);  // so diagnostics read right after load() equal those of the uninterrupted run
  // The chunk boundaries fix the force summation order; they depend on the wall contacts at the last
  // list build, which a loaded engine cannot recompute.
  put_vec(o, chunk_row_begin_);
  if (!o) throw std::runtime_error("DemEngine::save: write failed");
}

DemEngine DemEngine::load(std::istream& in) {
  char magic[sizeof kMagic];
  in.read(magic, sizeof magic);
  if (!in || std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw std::runtime_error("DemEngine::load: not a vgdr DEM checkpoint (bad magic)");
  std::uint32_t version = 0;
  get(in, version);
  if (version != kVersion)
    throw std::runtime_error("DemEngine::load: checkpoint version " + std::to_string(version) +
                             " is not supported (expected " + std::to_string(kVersion) + ")");
  DemEngine e;
  Material& m = e.material_;
  for (double* v : {&m.density_kg_m3, &m.K1_N_m, &m.restitution, &m.tangential_stiffness_ratio, &m.mu_s_pp,
                    &m.mu_d_pp, &m.mu_s_pw, &m.mu_d_pw, &m.bond_number, &m.cohesion_range_m})
    get(in, *v);
  DemParams& p = e.params_;
  std::uint8_t b = 0;
  std::int32_t i32 = 0;
  get(in, p.timestep_s);
  get_v3(in, p.gravity_m_s2);
  get(in, p.skin_m);
  get_v3(in, p.domain_lo_m);
  get_v3(in, p.domain_hi_m);
  get(in, b); p.periodic_y = b != 0;
  get(in, p.timestep_safety_fraction);
  get(in, b); p.allow_unsafe_timestep = b != 0;
  get(in, i32); p.num_threads = i32;
  get(in, b); p.force_cohesive_kernel = b != 0;
  for (auto* a : e.p_.double_arrays()) get_vec(in, *a);
  get_vec(in, e.p_.id);
  get(in, e.p_.next_id);
  get_vec(in, e.list_.offsets);
  get_vec(in, e.list_.neighbors);
  get_vec(in, e.pair_hist_);
  get_vec(in, e.pair_sliding_);
  get_vec(in, e.x_ref_);
  get_vec(in, e.y_ref_);
  get_vec(in, e.z_ref_);
  get(in, b); const bool list_valid = b != 0;
  get(in, b); const bool forces_valid = b != 0;
  std::uint64_t nw = 0;
  get(in, nw);
  e.wall_hist_prev_.resize(nw);
  for (auto& w : e.wall_hist_prev_) {
    get(in, w.particle); get(in, w.wall);
    for (double* v : {&w.tx, &w.ty, &w.tz, &w.max_overlap_m, &w.nx, &w.ny, &w.nz}) get(in, *v);
    get(in, w.sliding);
  }
  get(in, nw);
  e.wall_loads_.resize(nw);
  e.wall_load_sums_.resize(nw);
  for (std::size_t k = 0; k < nw; ++k) {
    get_v3(in, e.wall_loads_[k].force_N); get_v3(in, e.wall_loads_[k].moment_origin_N_m);
    get_v3(in, e.wall_load_sums_[k].force_N); get_v3(in, e.wall_load_sums_[k].moment_origin_N_m);
  }
  get_vec(in, e.wall_mu_s_);
  get_vec(in, e.wall_mu_d_);
  get(in, e.accumulated_steps_);
  get(in, e.peak_overlap_);
  get(in, e.step_);
  get(in, e.time_s_);
  std::uint64_t builds = 0;
  get(in, builds);
  e.builds_ = builds;
  get(in, e.diag_);
  std::vector<std::uint32_t> saved_rows;
  get_vec(in, saved_rows);
  e.chunks_ = std::max(1, p.num_threads);
  const std::size_t n = e.p_.size();
  for (const auto* a : e.p_.double_arrays())
    if (a->size() != n) throw std::runtime_error("DemEngine::load: inconsistent particle arrays");
  if (list_valid && (e.list_.offsets.size() != n + 1 || e.pair_hist_.size() != e.list_.neighbors.size() ||
                     e.pair_sliding_.size() != e.list_.neighbors.size() || e.x_ref_.size() != n))
    throw std::runtime_error("DemEngine::load: inconsistent neighbour list");
  e.configure_grid();  // sets derived constants; marks the list invalid
  if (list_valid) {
    const bool rows_ok = saved_rows.size() == static_cast<std::size_t>(e.chunks_) + 1 && saved_rows.front() == 0 &&
                         saved_rows.back() == n && std::is_sorted(saved_rows.begin(), saved_rows.end());
    if (!rows_ok) throw std::runtime_error("DemEngine::load: inconsistent chunk boundaries");
    e.chunk_row_begin_ = saved_rows;
    e.partition_chunks();
    e.list_valid_ = true;
  }
  e.forces_valid_ = forces_valid;
  return e;
}

}  // namespace vgdr::particles
