// The contact force evaluation: per chunk the particle–particle and particle–wall loops, both
// calling contact_force (particles/contact_laws.h), then the fixed-order reduction and diagnostics.
#include "particles/dem.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "particles/contact_batch.h"
#include "particles/dem/engine_internal.h"

namespace vgdr::particles {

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

// A batch is evaluated early when fewer free slots than this remain, so that a row (2-3 contacts in a
// dense bed, rarely more than 10) seldom straddles two batches.
constexpr std::size_t kRowReserve = 16;

// Where each contact of a ContactBatch came from (list entry, partner, row), and the sums of the row
// that is still open when a batch is evaluated in the middle of it.
struct PairBatchRows {
  std::uint32_t k[ContactBatch::kCapacity];  // list entry of each batch contact
  std::uint32_t i[ContactBatch::kCapacity];  // its row particle
  std::uint32_t j[ContactBatch::kCapacity];  // its partner particle
  std::uint32_t row[ContactBatch::kCapacity];     // rows (or row parts) in the batch, in order
  std::uint32_t row_end[ContactBatch::kCapacity];  // one past each row part's last batch contact
  bool row_last[ContactBatch::kCapacity];          // the part ends its row (adds the row's sums)
  std::uint32_t rows = 0;
  Eigen::Vector3d fi = Eigen::Vector3d::Zero(), ti = Eigen::Vector3d::Zero();  // open row's sums
};

// Adds the evaluated batch's forces and histories (in row and entry order) and empties the batch.
template <class History>
void scatter_pair_batch(ContactBatch& b, PairBatchRows& r, double* f[6], History* __restrict hist,
                        std::uint8_t* __restrict sliding, std::size_t& contacts, std::size_t& cohesive,
                        std::size_t& slide, double& max_ov) {
  double* __restrict fx = f[0];
  double* __restrict fy = f[1];
  double* __restrict fz = f[2];
  double* __restrict tx = f[3];
  double* __restrict ty = f[4];
  double* __restrict tz = f[5];
  std::uint32_t e = 0;
  for (std::uint32_t q = 0; q < r.rows; ++q) {
    for (; e < r.row_end[q]; ++e) {
      const std::uint32_t k = r.k[e], j = r.j[e];
      hist[k] = History{b.htx[e], b.hty[e], b.htz[e], b.hmax[e]};
      sliding[k] = b.hsliding[e] != 0.0 ? 1 : 0;
      cohesive += b.cohesive[e] != 0.0 ? 1u : 0u;
      if (b.acts[e] == 0.0) continue;
      if (b.touching[e] != 0.0) {
        ++contacts;
        const double rsum = b.ri[e] + b.rj[e];
        if (b.overlap[e] > max_ov * rsum) max_ov = b.overlap[e] / rsum;  // divides only when the maximum grows
        slide += b.hsliding[e] != 0.0 ? 1u : 0u;
      }
      const Eigen::Vector3d fpair(b.fx[e], b.fy[e], b.fz[e]), tpair_unit(b.tux[e], b.tuy[e], b.tuz[e]);
      const double ai = b.ai[e], aj = b.aj[e];
      r.fi += fpair;
      r.ti += ai * tpair_unit;
      fx[j] -= fpair.x(); fy[j] -= fpair.y(); fz[j] -= fpair.z();
      tx[j] += aj * tpair_unit.x(); ty[j] += aj * tpair_unit.y(); tz[j] += aj * tpair_unit.z();
    }
    if (!r.row_last[q]) continue;
    const std::uint32_t i = r.row[q];
    fx[i] += r.fi.x(); fy[i] += r.fi.y(); fz[i] += r.fi.z();
    tx[i] += r.ti.x(); ty[i] += r.ti.y(); tz[i] += r.ti.z();
    r.fi = Eigen::Vector3d::Zero();
    r.ti = Eigen::Vector3d::Zero();
  }
  b.count = 0;
  r.rows = 0;
}

// List entries out of range collected for the history reset (their contact, if any, has ended).
struct ResetEntries {
  static constexpr std::size_t kCapacity = 256;
  std::uint32_t k[kCapacity];
  std::size_t n = 0;
};

// Clears the history of every collected entry that has one, and empties the collection.
template <class History>
void reset_ended_histories(ResetEntries& r, History* __restrict hist, std::uint8_t* __restrict sliding) {
  for (std::size_t e = 0; e < r.n; ++e) {
    const std::uint32_t k = r.k[e];
    if (hist[k].max_overlap_m != 0.0) { hist[k] = History{0.0, 0.0, 0.0, 0.0}; sliding[k] = 0; }
  }
  r.n = 0;
}

// The pair loop in batches: the list rows are walked in order and every entry in range goes into a
// ContactBatch (entries out of range get their history reset); a full batch is evaluated at once
// (evaluate_contact_batch, bit-identical to contact_force per contact) and its forces are then added in
// the order of one pass over the rows, so the sums are the same bytes as a contact-by-contact loop.
// The walk itself has no branch on the range test: each entry's geometry is written to the next free
// slot, which advances only for an entry in range (a branch there mispredicts at least once per row,
// where its entries in range end); the rest of a contact's inputs is gathered for the whole batch at
// once (gather_contact_batch).
template <bool Cohesive, bool PeriodicY>
void DemEngine::pair_forces(int chunk, double* f[6], ChunkStats& s) {
  const double* __restrict x = p_.x.data();
  const double* __restrict y = p_.y.data();
  const double* __restrict z = p_.z.data();
  const double* __restrict rad = p_.radius.data();
  const std::uint32_t* __restrict off = list_.offsets.data();
  const std::uint32_t* __restrict nbr = list_.neighbors.data();
  PairHistory* __restrict hist = pair_hist_.data();
  std::uint8_t* __restrict sliding = pair_sliding_.data();
  const PairGatherSource src{p_.vx.data(), p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(),
                             p_.mass.data(), hist, sliding, Cohesive};

  const double range = Cohesive ? material_.cohesion_range_m : 0.0;
  const ContactLaw law = material_contact_law(material_, K2_N_m_, set_factor_,
                                              FrictionParams{kT_N_m_, material_.mu_s_pp, material_.mu_d_pp},
                                              Cohesive, range, g_mag_);
  const double dt = slip_dt_;
  const double L = params_.domain_hi_m.y() - params_.domain_lo_m.y(), half_L = 0.5 * L;

  std::size_t contacts = 0, cohesive = 0, slide = 0;
  double max_ov = 0.0;
  ContactBatch b;  // on the stack: about 38 kB
  PairBatchRows rows;
  ResetEntries ended;
  std::size_t n = 0;  // contacts in the batch (b.count while the batch fills: kept in a register)
  const auto flush = [&] {
    b.count = n;
    gather_contact_batch(src, rows.i, rows.j, rows.k, b);
    evaluate_contact_batch(law, dt, b);
    scatter_pair_batch(b, rows, f, hist, sliding, contacts, cohesive, slide, max_ov);
    n = 0;
  };
  const std::uint32_t rb = chunk_row_begin_[static_cast<std::size_t>(chunk)];
  const std::uint32_t re = chunk_row_begin_[static_cast<std::size_t>(chunk) + 1];
  for (std::uint32_t i = rb; i < re; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i], ri = rad[i];
    const std::uint32_t k_end = off[i + 1];
    for (std::uint32_t k = off[i]; k < k_end; ++k) {
      if (n == ContactBatch::kCapacity) {  // the row continues in the next batch
        rows.row[rows.rows] = i;
        rows.row_end[rows.rows] = static_cast<std::uint32_t>(n);
        rows.row_last[rows.rows++] = false;
        flush();
      }
      if (ended.n == ResetEntries::kCapacity) reset_ended_histories(ended, hist, sliding);
      const std::uint32_t j = nbr[k];
      double dy = yi - y[j];
      if constexpr (PeriodicY) {
        if (dy > half_L) dy -= L;
        else if (dy < -half_L) dy += L;
      }
      const Eigen::Vector3d d(xi - x[j], dy, zi - z[j]);
      const double r2 = d.squaredNorm();
      const double rj = rad[j];
      const double cut = ri + rj + range;
      // A NaN distance cannot reach here: the drift's check stops the run before a non-finite position
      // gets to the forces. (`!(r2 >= cut * cut)`, the form that keeps a NaN in range, made the whole
      // one-thread step 10 % slower at 20,000 particles: docs/performance.md.)
      const bool in_range = r2 < cut * cut;
      // Written to the next free slot whether in range or not; only an entry in range keeps it.
      rows.k[n] = k;
      rows.i[n] = i;
      rows.j[n] = j;
      b.dx[n] = d.x(); b.dy[n] = d.y(); b.dz[n] = d.z(); b.r2[n] = r2;
      b.ri[n] = ri; b.rj[n] = rj;
      n += in_range ? 1u : 0u;
      ended.k[ended.n] = k;
      ended.n += in_range ? 0u : 1u;
    }
    rows.row[rows.rows] = i;
    rows.row_end[rows.rows] = static_cast<std::uint32_t>(n);
    rows.row_last[rows.rows++] = true;
    if (rows.rows == ContactBatch::kCapacity || n + kRowReserve > ContactBatch::kCapacity) flush();
  }
  flush();
  reset_ended_histories(ended, hist, sliding);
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

void DemEngine::compute_forces(WallContactSource& walls, bool reduce) {
  query_wall_contacts(walls);
  assign_wall_contacts_to_chunks();
  wall_hist_.resize(wall_contacts_.size());
  std::vector<ChunkStats> stats(static_cast<std::size_t>(chunks_), ChunkStats{0, 0, 0, 0, 0, 0.0});
  if (chunks_ == 1) {
    chunk_forces(0, stats[0]);
  } else {
    // The chunk decomposition (not the team) fixes the result, so small systems run the chunks
    // serially: OpenMP fork/join would cost more than the work.
    const bool par = use_threads();
    if (par) {
#pragma omp parallel for num_threads(chunks_) schedule(static, 1)
      for (int c = 0; c < chunks_; ++c) chunk_forces(c, stats[static_cast<std::size_t>(c)]);
    } else {
      for (int c = 0; c < chunks_; ++c) chunk_forces(c, stats[static_cast<std::size_t>(c)]);
    }
    if (reduce) for_chunk_rows(par, [&](std::size_t b, std::size_t e, int) { add_chunk_buffers(b, e); });
  }
  collect_contact_diagnostics(stats);
  std::swap(wall_hist_, wall_hist_prev_);
  forces_valid_ = true;
}

void DemEngine::chunk_forces(int c, ChunkStats& stats) {
  const std::size_t n = p_.size();
  const auto cu = static_cast<std::size_t>(c);
  double* f[6];
  double* total[6] = {p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data()};
  // Chunk 0 adds into the particle arrays over [0, chunk_write_end_[0]); the other chunks into their
  // buffers, and each zeroes the particle arrays' rows of its own beyond chunk 0's reach (the sum is
  // added there later by the thread that owns them, so no other core touches those cache lines).
  const std::uint32_t reach0 = chunks_ == 1 ? static_cast<std::uint32_t>(n) : chunk_write_end_[0];
  if (c == 0) {
    for (int a = 0; a < 6; ++a) f[a] = total[a];
    for (int a = 0; a < 6; ++a) std::fill(f[a], f[a] + reach0, 0.0);
  } else {
    for (int a = 0; a < 6; ++a) f[a] = buffers_[cu].data() + static_cast<std::size_t>(a) * n;
    for (int a = 0; a < 6; ++a) std::fill(f[a] + chunk_row_begin_[cu], f[a] + chunk_write_end_[cu], 0.0);
    const std::uint32_t own_lo = std::max(chunk_row_begin_[cu], reach0), own_hi = chunk_row_begin_[cu + 1];
    if (own_lo < own_hi)
      for (int a = 0; a < 6; ++a) std::fill(total[a] + own_lo, total[a] + own_hi, 0.0);
  }
  match_wall_histories(c);
  auto& loads = chunk_wall_loads_[cu];
  loads.assign(wall_loads_.size(), WallLoad{});
  const bool periodic = params_.periodic_y;
  if (cohesive_kernel()) {
    if (periodic) pair_forces<true, true>(c, f, stats);
    else pair_forces<true, false>(c, f, stats);
    wall_forces<true>(c, f, stats, loads);
  } else {
    if (periodic) pair_forces<false, true>(c, f, stats);
    else pair_forces<false, false>(c, f, stats);
    wall_forces<false>(c, f, stats, loads);
  }
}

void DemEngine::add_chunk_buffers(std::size_t begin, std::size_t end) {
  // Fixed-order reduction: F = F_0 + F_1 + ... + F_{chunks-1}, chunk c's buffer holding its rows and
  // the partners they reach, [chunk_row_begin_[c], chunk_write_end_[c]).
  const std::size_t n = p_.size();
  double* dst[6] = {p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data()};
  for (int c = 1; c < chunks_; ++c) {
    const auto cu = static_cast<std::size_t>(c);
    const std::size_t lo = std::max<std::size_t>(begin, chunk_row_begin_[cu]);
    const std::size_t hi = std::min<std::size_t>(end, chunk_write_end_[cu]);
    const double* src = buffers_[cu].data();
    for (int a = 0; a < 6; ++a) {
      const double* __restrict sa = src + static_cast<std::size_t>(a) * n;
      double* __restrict da = dst[a];
      for (std::size_t i = lo; i < hi; ++i) da[i] += sa[i];
    }
  }
}

void DemEngine::collect_contact_diagnostics(const std::vector<ChunkStats>& stats) {
  const std::size_t n = p_.size();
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
}

}  // namespace vgdr::particles
