#include "particles/neighbor_list.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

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

void build_half_list(const ParticleState& p, const CellGrid& grid, double extra_m, HalfNeighborList& out) {
  const std::size_t n = p.size();
  const std::uint32_t ncell = grid.cell_count();
  std::vector<std::uint32_t> cell(n), start(ncell + 1, 0), members(n);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i] = grid.cell_of(p.x[i], p.y[i], p.z[i]);
    ++start[cell[i] + 1];
  }
  for (std::uint32_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) members[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
  }
  const bool periodic = grid.periodic_y();
  const double L = grid.period_y_m(), half_L = 0.5 * L;
  out.offsets.assign(n + 1, 0);
  out.neighbors.clear();
  std::vector<std::uint32_t> st;
  std::vector<std::pair<double, std::uint32_t>> row;  // (surface gap, j) of the current row
  std::uint32_t last_cell = ~0u;
  for (std::size_t i = 0; i < n; ++i) {
    if (cell[i] != last_cell) {
      grid.stencil(cell[i], st);
      last_cell = cell[i];
    }
    row.clear();
    const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ri = p.radius[i];
    for (const std::uint32_t c : st) {
      for (std::uint32_t k = start[c]; k < start[c + 1]; ++k) {
        const std::uint32_t j = members[k];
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
    for (const auto& e : row) out.neighbors.push_back(e.second);
    out.offsets[i + 1] = static_cast<std::uint32_t>(out.neighbors.size());
  }
}

}  // namespace vgdr::particles
