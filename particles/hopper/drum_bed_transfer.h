// The hopper fill from a drum bed: the grains of a drum bed at the end of a drum run moved rigidly,
// block by block, into the hopper vessel, so that the cohesive clusters and the loose packing the
// tumbling left are carried over (docs/hopper.md "Fill from a drum-discharged bed"). Pure and
// deterministic in the seed; the DEM settling (with cohesion on) is particles::settle_bed.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "particles/hopper/vessel.h"

namespace vgdr::particles::hopper {

// One grain of the drum bed: centre in the drum frame (drum axis y, z up), m, and radius, m (> 0).
struct SourceGrain {
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
  double radius_m = 0.0;
};

// What the transfer did (counts; reported in a hopper run's summary.json).
struct DrumBedTransferCounts {
  std::size_t cells = 0;                    // non-empty cells the drum bed was cut into
  std::size_t blocks = 0;                   // of those, the full ones used as blocks
  std::size_t placements = 0;               // blocks placed (a block is reused when needed)
  std::size_t dropped_at_walls = 0;         // grains of placed blocks outside the vessel or within
                                            // 0.05 d of a wall, the gate or the lid
  std::size_t dropped_at_seams = 0;         // grains overlapping a grain of another placed block
  std::size_t dropped_above_target = 0;     // grains of the last layer above the target count
  std::size_t target = 0;                   // the count asked for
  double block_edge_m = 0.0;                // block edge in x and z
};

// The result of the transfer: sphere centres in the hopper frame (z up, orifice plane z = 0, axis z).
struct DrumBedTransfer {
  std::vector<Eigen::Vector3d> centres_m;
  std::vector<double> radii_m;              // the drum grains' radii, unchanged
  std::vector<std::uint32_t> source_grain;  // index of each placed grain in the input
  std::vector<std::uint32_t> placement;     // which placed block it belongs to (0, 1, ...)
  DrumBedTransferCounts counts;
};

// Moves a drum bed into the vessel `g` (pure, deterministic in `seed`):
//  1. cuts the bed (drum frame, z up) into cells of edge b = block_edge_m in x and z; along the
//     drum axis y a cell spans the whole bed if its length is below 2 b, else it is cut into equal
//     pieces of length >= b. Cells holding at least 75 % of the grains of the fullest cell are the
//     blocks (the cells cut by the drum wall or the free surface are left out);
//  2. stacks blocks in horizontal layers of height b + 0.05 d from the gate up, each layer a grid of
//     block footprints (pitch b + 0.05 d in x; in y the cell length + 0.05 d, or, for a cell spanning
//     the whole bed, the bed's centre span + 2 r_max + 0.05 d; odd layers offset by half a pitch)
//     covering the vessel's cross-section; blocks are drawn from a seeded shuffle of the blocks,
//     reshuffled when all were used, each turned by 0 or 180 deg about the vertical (seeded). Only
//     translations and that half-turn: distances within a block are kept exactly, and so is the
//     orientation relative to gravity;
//  3. drops a grain whose sphere would come within 0.05 d of a wall, the gate (z = 0) or the lid
//     (sphere_inside_vessel), or overlap a grain of another placed block (at the seams between blocks);
//  4. stops at `target_count` grains, keeping the lowest grains of the last layer (flat top), or when
//     the vessel is full (then fewer grains).
// Preconditions (std::invalid_argument otherwise): grains not empty; block_edge_m > 0.
DrumBedTransfer transfer_drum_bed(const std::vector<SourceGrain>& grains, const HopperGeometry& g, double block_edge_m,
                                  std::uint64_t seed, std::size_t target_count);

}  // namespace vgdr::particles::hopper
