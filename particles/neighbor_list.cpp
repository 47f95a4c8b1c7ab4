#include "particles/neighbor_list.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace vgdr::particles {

void CellGrid::configure(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cell, bool periodic_y) {
  lo_ = lo;
  periodic_y_ = periodic_y;
  period_y_ = hi.y() - lo.y();
  std::uint32_t n[3];
  double total = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double len = hi[a] - lo[a];
    const double cells = std::max(1.0, std::floor(len / cell));
    total *= cells;
    if (total > double(1u << 26)) {
      std::ostringstream os;
      os << "CellGrid: the domain box needs more than 2^26 cells of " << cell << " m; shrink the box";
      throw std::invalid_argument(os.str());
    }
    n[a] = static_cast<std::uint32_t>(cells);
    inv_cell_[a] = cells / len;  // cells are >= cell_size_m
  }
  nx_ = n[0]; ny_ = n[1]; nz_ = n[2];
}

std::uint32_t CellGrid::cell_of(double x, double y, double z) const {
  auto idx = [](double v, double lo, double inv, std::uint32_t nmax) {
    const double c = std::floor((v - lo) * inv);
    if (!(c >= 0.0)) return std::uint32_t{0};
    return std::min(static_cast<std::uint32_t>(c), nmax - 1);
  };
  const std::uint32_t ix = idx(x, lo_.x(), inv_cell_[0], nx_);
  const std::uint32_t iy = idx(y, lo_.y(), inv_cell_[1], ny_);
  const std::uint32_t iz = idx(z, lo_.z(), inv_cell_[2], nz_);
  return (iz * ny_ + iy) * nx_ + ix;
}

void CellGrid::stencil(std::uint32_t cell, std::vector<std::uint32_t>& out) const {
  out.clear();
  const int ix = static_cast<int>(cell % nx_);
  const int iy = static_cast<int>((cell / nx_) % ny_);
  const int iz = static_cast<int>(cell / (nx_ * ny_));
  for (int dz = -1; dz <= 1; ++dz) {
    const int z = iz + dz;
    if (z < 0 || z >= int(nz_)) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      int y = iy + dy;
      if (periodic_y_) {
        y = (y + int(ny_)) % int(ny_);
      } else if (y < 0 || y >= int(ny_)) {
        continue;
      }
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = ix + dx;
        if (x < 0 || x >= int(nx_)) continue;
        out.push_back((std::uint32_t(z) * ny_ + std::uint32_t(y)) * nx_ + std::uint32_t(x));
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

std::vector<std::uint32_t> cell_sort_order(const ParticleState& p, const CellGrid& grid) {
  const std::size_t n = p.size();
  std::vector<std::uint32_t> cell(n), start(grid.cell_count() + 1, 0), order(n);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i] = grid.cell_of(p.x[i], p.y[i], p.z[i]);
    ++start[cell[i] + 1];
  }
  for (std::size_t c = 0; c < grid.cell_count(); ++c) start[c + 1] += start[c];
  for (std::size_t i = 0; i < n; ++i) order[start[cell[i]]++] = static_cast<std::uint32_t>(i);
  return order;
}

namespace {

// Particles grouped by cell: members[start[c] .. start[c+1]) are cell c's particles, ascending.
struct CellMembers {
  std::vector<std::uint32_t> cell, start, members;
};

CellMembers group_by_cell(const ParticleState& p, const CellGrid& grid) {
  const std::size_t n = p.size();
  const std::uint32_t ncell = grid.cell_count();
  CellMembers g;
  g.cell.resize(n);
  g.start.assign(ncell + 1, 0);
  g.members.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    g.cell[i] = grid.cell_of(p.x[i], p.y[i], p.z[i]);
    ++g.start[g.cell[i] + 1];
  }
  for (std::uint32_t c = 0; c < ncell; ++c) g.start[c + 1] += g.start[c];
  std::vector<std::uint32_t> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) g.members[fill[g.cell[i]]++] = static_cast<std::uint32_t>(i);
  return g;
}

// Rows [begin, end) of the half list: their neighbours appended to `neighbors`, and count[i - begin]
// the length of row i.
void build_rows(const ParticleState& p, const CellGrid& grid, const CellMembers& g, double extra_m,
                std::size_t begin, std::size_t end, std::vector<std::uint32_t>& neighbors,
                std::vector<std::uint32_t>& count) {
  const bool periodic = grid.periodic_y();
  const double L = grid.period_y_m(), half_L = 0.5 * L;
  std::vector<std::uint32_t> st;
  std::vector<std::pair<double, std::uint32_t>> row;  // (surface gap, j) of the current row
  std::uint32_t last_cell = ~0u;
  for (std::size_t i = begin; i < end; ++i) {
    if (g.cell[i] != last_cell) {
      grid.stencil(g.cell[i], st);
      last_cell = g.cell[i];
    }
    row.clear();
    const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ri = p.radius[i];
    for (const std::uint32_t c : st) {
      for (std::uint32_t k = g.start[c]; k < g.start[c + 1]; ++k) {
        const std::uint32_t j = g.members[k];
        if (j <= i) continue;
        const double dx = xi - p.x[j], dz = zi - p.z[j];
        double dy = yi - p.y[j];
        if (periodic) {
          if (dy > half_L) dy -= L;
          else if (dy < -half_L) dy += L;
        }
        const double rsum = ri + p.radius[j], cut = rsum + extra_m;
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 < cut * cut) row.emplace_back(std::sqrt(r2) - rsum, j);
      }
    }
    std::sort(row.begin(), row.end());
    for (const auto& e : row) neighbors.push_back(e.second);
    count[i - begin] = static_cast<std::uint32_t>(row.size());
  }
}

}  // namespace

void build_half_list(const ParticleState& p, const CellGrid& grid, double extra_m, HalfNeighborList& out,
                     int threads) {
  const std::size_t n = p.size();
  const CellMembers g = group_by_cell(p, grid);
  const auto parts = static_cast<std::size_t>(std::max(1, threads));
  std::vector<std::vector<std::uint32_t>> nbr(parts), count(parts);
  out.neighbors.clear();
#pragma omp parallel for num_threads(static_cast<int>(parts)) schedule(static, 1) if (parts > 1)
  for (std::size_t t = 0; t < parts; ++t) {
    const std::size_t b = n * t / parts, e = n * (t + 1) / parts;
    count[t].resize(e - b);
    build_rows(p, grid, g, extra_m, b, e, t == 0 ? out.neighbors : nbr[t], count[t]);
  }
  // Part 0 was built in place; the others are appended in order (rows in order: the serial list).
  out.offsets.assign(n + 1, 0);
  std::size_t total = 0;
  for (std::size_t t = 0; t < parts; ++t) {
    const std::size_t b = n * t / parts;
    for (std::size_t r = 0; r < count[t].size(); ++r) {
      total += count[t][r];
      out.offsets[b + r + 1] = static_cast<std::uint32_t>(total);
    }
  }
  out.neighbors.reserve(total);
  for (std::size_t t = 1; t < parts; ++t) out.neighbors.insert(out.neighbors.end(), nbr[t].begin(), nbr[t].end());
}

}  // namespace vgdr::particles
