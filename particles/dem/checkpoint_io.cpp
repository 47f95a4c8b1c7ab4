// The engine's binary checkpoint: DemEngine::save and DemEngine::load (magic, version, every field
// needed to continue bit-identically).
#include "particles/dem.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vgdr::particles {

namespace {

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

}  // namespace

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
