// The Verlet half list rebuild with its contact histories carried over by pair identity, and the
// split of the rows into work chunks.
#include "particles/dem.h"

#include <algorithm>
#include <vector>

#include "particles/dem/engine_internal.h"

namespace vgdr::particles {

using dem_detail::wall_key;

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
  build_half_list(p_, grid_, material_.cohesion_range_m + params_.skin_m, list_, use_threads() ? chunks_ : 1);
  pair_hist_.assign(list_.pair_count(), PairHistory{0.0, 0.0, 0.0, 0.0});
  pair_sliding_.assign(list_.pair_count(), 0);
  if (!saved.empty()) {
    // Rows are independent: each writes only its own entries' histories.
#pragma omp parallel for num_threads(chunks_) schedule(static) if (use_threads())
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

}  // namespace vgdr::particles
