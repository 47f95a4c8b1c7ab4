// The particle–wall contacts of a force evaluation: the query with the motion hint, the matching of
// contact histories and the split over the work chunks.
#include "particles/dem.h"

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "particles/dem/engine_internal.h"

namespace vgdr::particles {

using dem_detail::wall_key;

void DemEngine::query_wall_contacts(WallContactSource& walls) {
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
}

void DemEngine::assign_wall_contacts_to_chunks() {
  chunk_wall_begin_.assign(static_cast<std::size_t>(chunks_) + 1, 0);
  for (int c = 1; c <= chunks_; ++c) {
    const std::uint32_t row = chunk_row_begin_[static_cast<std::size_t>(c)];
    const auto it = std::lower_bound(wall_contacts_.begin(), wall_contacts_.end(), row,
                                     [](const WallContact& wc, std::uint32_t r) { return wc.particle < r; });
    chunk_wall_begin_[static_cast<std::size_t>(c)] = static_cast<std::uint32_t>(it - wall_contacts_.begin());
  }
  chunk_wall_begin_[static_cast<std::size_t>(chunks_)] = static_cast<std::uint32_t>(wall_contacts_.size());
}

void DemEngine::match_wall_histories(int chunk) {
  const auto cu = static_cast<std::size_t>(chunk);
  const std::size_t m = chunk_wall_begin_[cu + 1];
  const std::uint32_t first_row = chunk_row_begin_[cu];
  // Histories are matched within one (particle, wall) key, so the chunk's rows see only theirs.
  std::size_t ip = static_cast<std::size_t>(
      std::lower_bound(wall_hist_prev_.begin(), wall_hist_prev_.end(), first_row,
                       [](const WallHistory& h, std::uint32_t r) { return h.particle < r; }) -
      wall_hist_prev_.begin());
  const std::size_t np = wall_hist_prev_.size();
  std::vector<std::uint8_t> used;
  for (std::size_t k = chunk_wall_begin_[cu]; k < m;) {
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

}  // namespace vgdr::particles
