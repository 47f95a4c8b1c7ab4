// Cell grid, spatial sort and Verlet half neighbour list (with skin) for the DEM engine.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "particles/particle_state.h"

namespace vgdr::particles {

// Uniform grid over the axis-aligned box [lo, hi]; optionally periodic along y with period
// hi.y - lo.y (positions must already be wrapped into [lo.y, hi.y)).
class CellGrid {
 public:
  // Preconditions: hi > lo componentwise, cell_size_m > 0. Throws std::invalid_argument if the grid
  // would exceed 2^26 cells.
  void configure(const Eigen::Vector3d& lo_m, const Eigen::Vector3d& hi_m, double cell_size_m, bool periodic_y);
  std::uint32_t cell_of(double x, double y, double z) const;
  std::uint32_t cell_count() const { return nx_ * ny_ * nz_; }
  // Distinct cells of the 3x3x3 stencil around `cell` (periodic in y if configured), ascending.
  void stencil(std::uint32_t cell, std::vector<std::uint32_t>& out) const;
  bool periodic_y() const { return periodic_y_; }
  double period_y_m() const { return period_y_; }

 private:
  Eigen::Vector3d lo_ = Eigen::Vector3d::Zero();
  double inv_cell_[3] = {1, 1, 1};
  std::uint32_t nx_ = 1, ny_ = 1, nz_ = 1;
  bool periodic_y_ = false;
  double period_y_ = 0.0;
};

// Permutation that sorts particles by cell (stable): new[k] = old[order[k]].
std::vector<std::uint32_t> cell_sort_order(const ParticleState& p, const CellGrid& grid);

// Half list in CSR form: neighbours of i are neighbors[offsets[i] .. offsets[i+1]), all j > i,
// ordered by the surface gap at build time, closest first (ties by j), so that the pairs in contact
// lead each row and the pair loop's in-range branch stays predictable. A pair is listed when
// |x_i - x_j| (minimum image in y if periodic) < r_i + r_j + extra_m (extra = cohesion range + skin).
struct HalfNeighborList {
  std::vector<std::uint32_t> offsets;
  std::vector<std::uint32_t> neighbors;
  std::size_t pair_count() const { return neighbors.size(); }
};

// Builds the list. threads > 1 builds contiguous row ranges on that many OpenMP threads; the list does
// not depend on it. Precondition: threads >= 1.
void build_half_list(const ParticleState& p, const CellGrid& grid, double extra_m, HalfNeighborList& out,
                     int threads = 1);

}  // namespace vgdr::particles
