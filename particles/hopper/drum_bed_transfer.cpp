#include "particles/hopper/drum_bed_transfer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "particles/size_distribution.h"

namespace vgdr::particles::hopper {
namespace {

struct Block {
  std::vector<std::uint32_t> grains;  // indices into the input
  std::vector<Eigen::Vector3d> local; // centre relative to the cell: x, y about the cell centre,
                                      // z above the cell bottom (in [0, b))
};

// Step 1: the drum bed cut into cells; the full ones are the blocks, in cell-key order.
struct BlockCut {
  std::size_t cells = 0;
  std::vector<Block> blocks;
  double span_y_m = 0.0;  // extent of the grain centres along the drum axis
  double cell_y_m = 0.0;  // cell length along the drum axis
  bool whole_y = false;   // a cell spans the whole bed along y
  double rmax_m = 0.0;    // largest grain radius
};

BlockCut cut_into_blocks(const std::vector<SourceGrain>& grains, double b) {
  BlockCut cut;
  double lo[3] = {grains[0].x_m, grains[0].y_m, grains[0].z_m}, hi[3] = {lo[0], lo[1], lo[2]};
  for (const SourceGrain& g : grains) {
    const double c[3] = {g.x_m, g.y_m, g.z_m};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], c[k]);
      hi[k] = std::max(hi[k], c[k]);
    }
    cut.rmax_m = std::max(cut.rmax_m, g.radius_m);
  }
  cut.span_y_m = hi[1] - lo[1];
  cut.whole_y = cut.span_y_m < 2.0 * b;
  const int nx = static_cast<int>(std::floor((hi[0] - lo[0]) / b)) + 1;
  const int nz = static_cast<int>(std::floor((hi[2] - lo[2]) / b)) + 1;
  const int ny = cut.whole_y ? 1 : static_cast<int>(std::floor(cut.span_y_m / b));
  const double by = cut.whole_y ? std::max(cut.span_y_m, 1e-12) : cut.span_y_m / ny;
  cut.cell_y_m = by;
  auto index = [](double c, double l, double size, int n) {
    return std::clamp(static_cast<int>(std::floor((c - l) / size)), 0, n - 1);
  };
  std::unordered_map<std::int64_t, Block> cells;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const SourceGrain& g = grains[i];
    const int ix = index(g.x_m, lo[0], b, nx), iy = index(g.y_m, lo[1], by, ny), iz = index(g.z_m, lo[2], b, nz);
    const std::int64_t key = (static_cast<std::int64_t>(iz) * ny + iy) * nx + ix;
    Block& c = cells[key];
    c.grains.push_back(static_cast<std::uint32_t>(i));
    c.local.emplace_back(g.x_m - (lo[0] + (ix + 0.5) * b), g.y_m - (lo[1] + (iy + 0.5) * by), g.z_m - (lo[2] + iz * b));
  }
  cut.cells = cells.size();
  std::size_t fullest = 0;
  for (const auto& [key, c] : cells) fullest = std::max(fullest, c.grains.size());
  std::vector<std::int64_t> keys;
  for (const auto& [key, c] : cells)
    if (4 * c.grains.size() >= 3 * fullest) keys.push_back(key);
  std::sort(keys.begin(), keys.end());  // deterministic order before the seeded shuffle
  for (std::int64_t k : keys) cut.blocks.push_back(cells.at(k));
  return cut;
}

// Step 2: the block footprints (centres) of one layer whose rectangle px x py comes within the
// vessel radius R_layer of the axis, nearest to the axis first.
struct Spot {
  double x, y;
};
std::vector<Spot> layer_spots(double R_top, double R_layer, double px, double py, bool odd_layer) {
  const double sx = odd_layer ? 0.5 * px : 0.0, sy = odd_layer ? 0.5 * py : 0.0;
  const int I = static_cast<int>(std::ceil(R_top / px)) + 1, J = static_cast<int>(std::ceil(R_top / py)) + 1;
  std::vector<Spot> spots;
  for (int i = -I; i <= I; ++i)
    for (int j = -J; j <= J; ++j) {
      const double X = i * px + sx, Y = j * py + sy;
      // Distance from the axis to the footprint rectangle.
      const double dx = std::max(0.0, std::abs(X) - 0.5 * px), dy = std::max(0.0, std::abs(Y) - 0.5 * py);
      if (std::hypot(dx, dy) < R_layer) spots.push_back({X, Y});
    }
  std::stable_sort(spots.begin(), spots.end(),
                   [](const Spot& u, const Spot& v) { return u.x * u.x + u.y * u.y < v.x * v.x + v.y * v.y; });
  return spots;
}

// Seeded block order: a Fisher-Yates shuffle of the blocks, reshuffled when all were used.
class BlockDeck {
 public:
  BlockDeck(std::size_t n, Rng& rng) : n_(n), rng_(rng) {}
  std::size_t next() {
    if (cursor_ == order_.size()) {
      order_.resize(n_);
      for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = i;
      for (std::size_t i = order_.size(); i > 1; --i) std::swap(order_[i - 1], order_[rng_.next_u64() % i]);
      cursor_ = 0;
    }
    return order_[cursor_++];
  }

 private:
  std::size_t n_;
  Rng& rng_;
  std::vector<std::size_t> order_;
  std::size_t cursor_ = 0;
};

// Step 3's seam test: spatial hash (cell = 2 r_max) of the accepted grains of `out`.
class SeamHash {
 public:
  SeamHash(const DrumBedTransfer& out, double rmax) : out_(out), cell_(2.0 * rmax) {}
  // Whether a sphere (p, r) of placement `placement` overlaps an accepted grain of another placement.
  bool conflicts(const Eigen::Vector3d& p, double r, std::uint32_t placement) const {
    const int a = coord(p.x()), c = coord(p.y()), e = coord(p.z());
    for (int i = a - 1; i <= a + 1; ++i)
      for (int j = c - 1; j <= c + 1; ++j)
        for (int k = e - 1; k <= e + 1; ++k) {
          const auto it = hash_.find(key(i, j, k));
          if (it == hash_.end()) continue;
          for (std::uint32_t q : it->second) {
            if (out_.placement[q] == placement) continue;
            const double s = r + out_.radii_m[q];
            if ((out_.centres_m[q] - p).squaredNorm() < s * s) return true;
          }
        }
    return false;
  }
  void add(const Eigen::Vector3d& p, std::uint32_t q) { hash_[key(coord(p.x()), coord(p.y()), coord(p.z()))].push_back(q); }

 private:
  static std::int64_t key(int a, int c, int e) { return (static_cast<std::int64_t>(e) * 1000003LL + c) * 1000003LL + a; }
  int coord(double v) const { return static_cast<int>(std::floor(v / cell_)); }
  const DrumBedTransfer& out_;
  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> hash_;
};

// Step 4: keeps the lowest grains of the last layer (from layer_begin on) so that `out` holds target.
void keep_lowest_of_last_layer(DrumBedTransfer& out, std::size_t layer_begin, std::size_t target) {
  std::vector<std::size_t> idx(out.centres_m.size() - layer_begin);
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = layer_begin + i;
  std::stable_sort(idx.begin(), idx.end(),
                   [&](std::size_t u, std::size_t v) { return out.centres_m[u].z() < out.centres_m[v].z(); });
  idx.resize(target - layer_begin);
  std::sort(idx.begin(), idx.end());
  out.counts.dropped_above_target = out.centres_m.size() - target;
  DrumBedTransfer kept = out;
  kept.centres_m.resize(layer_begin);
  kept.radii_m.resize(layer_begin);
  kept.source_grain.resize(layer_begin);
  kept.placement.resize(layer_begin);
  for (std::size_t i : idx) {
    kept.centres_m.push_back(out.centres_m[i]);
    kept.radii_m.push_back(out.radii_m[i]);
    kept.source_grain.push_back(out.source_grain[i]);
    kept.placement.push_back(out.placement[i]);
  }
  out = std::move(kept);
}

}  // namespace

DrumBedTransfer transfer_drum_bed(const std::vector<SourceGrain>& grains, const HopperGeometry& g, double b,
                                  std::uint64_t seed, std::size_t target) {
  if (grains.empty()) throw std::invalid_argument("transfer_drum_bed: no grains");
  if (!(b > 0.0)) throw std::invalid_argument("transfer_drum_bed: block_edge_m must be > 0");
  DrumBedTransfer out;
  out.counts.target = target;
  const double d = g.particle_diameter_m();
  const double gap = 0.05 * d, margin = 0.05 * d;
  out.counts.block_edge_m = b;
  const BlockCut cut = cut_into_blocks(grains, b);
  out.counts.cells = cut.cells;
  out.counts.blocks = cut.blocks.size();

  const double px = b + gap;
  const double py = cut.whole_y ? cut.span_y_m + 2.0 * cut.rmax_m + gap : cut.cell_y_m + gap;
  const double pz = b + gap;
  const double top = g.vessel_top_m();
  Rng rng(seed ^ 0xd3a5b1e5c0ffee11ULL);
  BlockDeck deck(cut.blocks.size(), rng);
  SeamHash seams(out, cut.rmax_m);
  for (int layer = 0; out.centres_m.size() < target; ++layer) {
    const double zb = 0.5 * d + margin + layer * pz;
    if (zb > top - 0.5 * d - margin) break;  // the vessel is full
    const double R_layer = radius_at_m(g, std::min(zb + b, top));
    const std::size_t layer_begin = out.centres_m.size();
    for (const Spot& spot : layer_spots(g.top_radius_m(), R_layer, px, py, layer % 2 != 0)) {
      const Block& blk = cut.blocks[deck.next()];
      const double turn = rng.uniform() < 0.5 ? 1.0 : -1.0;  // 0 or 180 deg about the vertical
      const auto pid = static_cast<std::uint32_t>(out.counts.placements++);
      for (std::size_t k = 0; k < blk.grains.size(); ++k) {
        const std::uint32_t src = blk.grains[k];
        const double r = grains[src].radius_m;
        const Eigen::Vector3d p(spot.x + turn * blk.local[k].x(), spot.y + turn * blk.local[k].y(), zb + blk.local[k].z());
        if (!sphere_inside_vessel(g, p, r, margin)) {
          ++out.counts.dropped_at_walls;
          continue;
        }
        if (seams.conflicts(p, r, pid)) {
          ++out.counts.dropped_at_seams;
          continue;
        }
        const auto q = static_cast<std::uint32_t>(out.centres_m.size());
        out.centres_m.push_back(p);
        out.radii_m.push_back(r);
        out.source_grain.push_back(src);
        out.placement.push_back(pid);
        seams.add(p, q);
      }
    }
    if (out.centres_m.size() > target) keep_lowest_of_last_layer(out, layer_begin, target);
  }
  return out;
}

}  // namespace vgdr::particles::hopper
