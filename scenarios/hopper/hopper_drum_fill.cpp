#include "scenarios/hopper/hopper_drum_fill.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "particles/size_distribution.h"

namespace vgdr::scenarios {

void check_drum_bed_grains(const DrumBed& bed, const HopperSpec& h) {
  double dmin = std::numeric_limits<double>::infinity(), dmax = 0.0;
  for (const DrumBedGrain& g : bed.grains) {
    dmin = std::min(dmin, 2.0 * g.radius_m);
    dmax = std::max(dmax, 2.0 * g.radius_m);
  }
  const double d = h.particle_diameter_m;
  if (std::abs(dmin - d) <= kDrumBedDiameterTolerance * d && std::abs(dmax - d) <= kDrumBedDiameterTolerance * d) return;
  std::ostringstream os;
  os << "hopper.drum_bed_file = \"" << h.drum_bed_file << "\" (" << bed.file.string() << "): grain diameters "
     << format_number(dmin);
  if (dmax != dmin) os << " .. " << format_number(dmax);
  os << " m do not match hopper.particle_diameter_m = " << format_number(d) << " m (allowed: every grain within "
     << format_number(100.0 * kDrumBedDiameterTolerance) << " %, a monodisperse bed of that diameter)";
  throw std::invalid_argument(os.str());
}

void check_drum_bed_material(const DrumBed& bed, const MaterialSpec& material, const HopperSpec& h) {
  const std::string recorded = bed.material();
  if (recorded.empty() || recorded == material.name) return;
  std::ostringstream os;
  os << "hopper.drum_bed_file = \"" << h.drum_bed_file << "\" (" << bed.file.string() << ") is a bed of material \""
     << recorded << "\", but the hopper's material is \"" << material.name
     << "\" (the drum-bed fill needs the drum run's material: set [material] preset = \"" << recorded << "\")";
  throw std::invalid_argument(os.str());
}

namespace {

struct Block {
  std::vector<std::uint32_t> grains;  // indices into the input
  std::vector<Eigen::Vector3d> local; // centre relative to the cell: x, y about the cell centre,
                                      // z above the cell bottom (in [0, b))
};

// Whether a sphere of radius r at p lies inside the vessel with `margin` to every wall, the gate
// plane z = 0 and the lid z = top (the lattice fill's test).
bool sphere_inside(const HopperSpec& h, const Eigen::Vector3d& p, double r, double margin, double hc, double top) {
  if (p.z() < r + margin || p.z() > top - r - margin) return false;
  const double rho = std::hypot(p.x(), p.y());
  return hopper_wall_distance_m(h, rho, p.z()) >= r + margin &&
         hopper_wall_distance_m(h, rho, std::min(p.z(), hc)) >= r + margin;
}

}  // namespace

DrumBedTransfer transfer_drum_bed(const std::vector<DrumBedGrain>& grains, const HopperSpec& h, std::size_t target) {
  if (grains.empty()) throw std::invalid_argument("transfer_drum_bed: no grains");
  validate(h);
  DrumBedTransfer out;
  out.target = target;
  const double d = h.particle_diameter_m;
  const double b = h.drum_bed_block_over_d * d;
  const double gap = 0.05 * d, margin = 0.05 * d;
  out.block_edge_m = b;

  // 1. Cells of the drum bed.
  double lo[3] = {grains[0].x_m, grains[0].y_m, grains[0].z_m}, hi[3] = {lo[0], lo[1], lo[2]};
  double rmax = 0.0;
  for (const DrumBedGrain& g : grains) {
    const double c[3] = {g.x_m, g.y_m, g.z_m};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], c[k]);
      hi[k] = std::max(hi[k], c[k]);
    }
    rmax = std::max(rmax, g.radius_m);
  }
  const double span_y = hi[1] - lo[1];
  const bool whole_y = span_y < 2.0 * b;
  const int nx = static_cast<int>(std::floor((hi[0] - lo[0]) / b)) + 1;
  const int nz = static_cast<int>(std::floor((hi[2] - lo[2]) / b)) + 1;
  const int ny = whole_y ? 1 : static_cast<int>(std::floor(span_y / b));
  const double by = whole_y ? std::max(span_y, 1e-12) : span_y / ny;
  auto index = [](double c, double l, double size, int n) {
    return std::clamp(static_cast<int>(std::floor((c - l) / size)), 0, n - 1);
  };
  std::unordered_map<std::int64_t, Block> cells;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const DrumBedGrain& g = grains[i];
    const int ix = index(g.x_m, lo[0], b, nx), iy = index(g.y_m, lo[1], by, ny), iz = index(g.z_m, lo[2], b, nz);
    const std::int64_t key = (static_cast<std::int64_t>(iz) * ny + iy) * nx + ix;
    Block& c = cells[key];
    c.grains.push_back(static_cast<std::uint32_t>(i));
    c.local.emplace_back(g.x_m - (lo[0] + (ix + 0.5) * b), g.y_m - (lo[1] + (iy + 0.5) * by), g.z_m - (lo[2] + iz * b));
  }
  out.cells = cells.size();
  std::size_t fullest = 0;
  for (const auto& [key, c] : cells) fullest = std::max(fullest, c.grains.size());
  std::vector<std::int64_t> keys;
  for (const auto& [key, c] : cells)
    if (4 * c.grains.size() >= 3 * fullest) keys.push_back(key);
  std::sort(keys.begin(), keys.end());  // deterministic order before the seeded shuffle
  std::vector<const Block*> blocks;
  for (std::int64_t k : keys) blocks.push_back(&cells.at(k));
  out.blocks = blocks.size();

  // 2. Layers of block footprints over the vessel's cross-section.
  const double px = b + gap;
  const double py = whole_y ? span_y + 2.0 * rmax + gap : by + gap;
  const double pz = b + gap;
  const double hc = hopper_cone_height_m(h);
  const double top = hc + h.bin_height_over_d * d;
  const double R_top = 0.5 * h.top_diameter_over_d * d, R0 = 0.5 * h.orifice_over_d * d;
  const double tan_a = std::tan(h.wall_angle_deg * std::numbers::pi / 180.0);
  auto radius_at = [&](double z) { return (is_flat_bottom(h) || z >= hc) ? R_top : R0 + std::max(0.0, z) / tan_a; };

  particles::Rng rng(static_cast<std::uint64_t>(h.seed) ^ 0xd3a5b1e5c0ffee11ULL);
  std::vector<std::size_t> order;
  std::size_t cursor = 0;
  auto next_block = [&]() -> const Block& {
    if (cursor == order.size()) {  // (re)shuffle: Fisher-Yates
      order.resize(blocks.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.next_u64() % i]);
      cursor = 0;
    }
    return *blocks[order[cursor++]];
  };

  // Spatial hash of the accepted grains (cell = 2 rmax) for the seam test.
  const double hcell = 2.0 * rmax;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> hash;
  auto hkey = [&](int a, int c, int e) {
    return (static_cast<std::int64_t>(e) * 1000003LL + c) * 1000003LL + a;
  };
  auto hcoord = [&](double v) { return static_cast<int>(std::floor(v / hcell)); };
  auto conflicts = [&](const Eigen::Vector3d& p, double r, std::uint32_t placement) {
    const int a = hcoord(p.x()), c = hcoord(p.y()), e = hcoord(p.z());
    for (int i = a - 1; i <= a + 1; ++i)
      for (int j = c - 1; j <= c + 1; ++j)
        for (int k = e - 1; k <= e + 1; ++k) {
          const auto it = hash.find(hkey(i, j, k));
          if (it == hash.end()) continue;
          for (std::uint32_t q : it->second) {
            if (out.placement[q] == placement) continue;
            const double s = r + out.radii_m[q];
            if ((out.centres_m[q] - p).squaredNorm() < s * s) return true;
          }
        }
    return false;
  };

  for (int layer = 0; out.centres_m.size() < target; ++layer) {
    const double zb = 0.5 * d + margin + layer * pz;
    if (zb > top - 0.5 * d - margin) break;  // the vessel is full
    const double R_layer = radius_at(std::min(zb + b, top));
    const double sx = (layer % 2) ? 0.5 * px : 0.0, sy = (layer % 2) ? 0.5 * py : 0.0;
    const int I = static_cast<int>(std::ceil(R_top / px)) + 1, J = static_cast<int>(std::ceil(R_top / py)) + 1;
    struct Spot { double x, y; };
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
    const std::size_t layer_begin = out.centres_m.size();
    for (const Spot& spot : spots) {
      const Block& blk = next_block();
      const double turn = rng.uniform() < 0.5 ? 1.0 : -1.0;  // 0 or 180 deg about the vertical
      const auto pid = static_cast<std::uint32_t>(out.placements++);
      for (std::size_t g = 0; g < blk.grains.size(); ++g) {
        const std::uint32_t src = blk.grains[g];
        const double r = grains[src].radius_m;
        const Eigen::Vector3d p(spot.x + turn * blk.local[g].x(), spot.y + turn * blk.local[g].y(), zb + blk.local[g].z());
        if (!sphere_inside(h, p, r, margin, hc, top)) {
          ++out.dropped_at_walls;
          continue;
        }
        if (conflicts(p, r, pid)) {
          ++out.dropped_at_seams;
          continue;
        }
        const auto q = static_cast<std::uint32_t>(out.centres_m.size());
        out.centres_m.push_back(p);
        out.radii_m.push_back(r);
        out.source_grain.push_back(src);
        out.placement.push_back(pid);
        hash[hkey(hcoord(p.x()), hcoord(p.y()), hcoord(p.z()))].push_back(q);
      }
    }
    if (out.centres_m.size() > target) {  // keep the lowest grains of this layer: a flat top
      std::vector<std::size_t> idx(out.centres_m.size() - layer_begin);
      for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = layer_begin + i;
      std::stable_sort(idx.begin(), idx.end(),
                       [&](std::size_t u, std::size_t v) { return out.centres_m[u].z() < out.centres_m[v].z(); });
      idx.resize(target - layer_begin);
      std::sort(idx.begin(), idx.end());
      out.dropped_above_target = out.centres_m.size() - target;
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
  }
  return out;
}

}  // namespace vgdr::scenarios
