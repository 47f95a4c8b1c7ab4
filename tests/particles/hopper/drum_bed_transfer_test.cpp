// The hopper fill from a drum bed: the block transfer (pure: distances within a block kept, every
// sphere inside the vessel clear of the walls, the target count reached, deterministic in the seed)
// on the committed drum bed tests/data/drum_bed_avicel_ph101.csv and on a synthetic cubic bed.
#include "particles/hopper/drum_bed_transfer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace vgdr::particles::hopper {
namespace {
namespace fs = std::filesystem;

// The committed drum bed (1080 grains of 3 mm Avicel PH101; tests/scenarios/hopper/hopper_drum_bed_test.cpp
// tests the file format): '#' lines, a header line, then x_m,y_m,z_m,radius_m rows.
const fs::path kBedFile = fs::path(VGDR_SOURCE_DIR) / "tests/data/drum_bed_avicel_ph101.csv";
constexpr double kBlockEdge = 4.0 * 3e-3;  // hopper.drum_bed_block_over_d = 4

std::vector<SourceGrain> read_bed(const fs::path& file) {
  std::ifstream in(file);
  std::vector<SourceGrain> grains;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::istringstream row(line);
    SourceGrain g;
    char comma = 0;
    row >> g.x_m >> comma >> g.y_m >> comma >> g.z_m >> comma >> g.radius_m;
    grains.push_back(g);
  }
  return grains;
}

VesselInDiameters small_vessel_in_diameters() {
  VesselInDiameters v;
  v.wall_angle_from_horizontal_deg = 60.0;
  v.particle_diameter_m = 3e-3;
  v.orifice_over_d = 6.0;
  v.top_diameter_over_d = 11.0;
  v.bin_height_over_d = 8.0;
  return v;
}
HopperGeometry small_vessel() { return HopperGeometry(small_vessel_in_diameters()); }

TEST(DrumBedTransfer, CommittedBedReads) { EXPECT_EQ(read_bed(kBedFile).size(), 1080u); }

// Checks the transfer's invariants (the properties stated in drum_bed_transfer.h).
void expect_valid_transfer(const DrumBedTransfer& t, const std::vector<SourceGrain>& src, const HopperGeometry& g) {
  const double top = g.vessel_top_m();
  ASSERT_EQ(t.centres_m.size(), t.radii_m.size());
  ASSERT_EQ(t.centres_m.size(), t.source_grain.size());
  ASSERT_EQ(t.centres_m.size(), t.placement.size());
  std::map<std::uint32_t, std::vector<std::size_t>> by_placement;
  for (std::size_t i = 0; i < t.centres_m.size(); ++i) {
    const Eigen::Vector3d& c = t.centres_m[i];
    const double r = t.radii_m[i], rho = std::hypot(c.x(), c.y());
    EXPECT_DOUBLE_EQ(r, src[t.source_grain[i]].radius_m);
    // Inside the vessel, clear of the cone/bin wall, the gate (z = 0) and the lid (z = top).
    EXPECT_GE(c.z(), r);
    EXPECT_LE(c.z(), top - r);
    EXPECT_GE(wall_distance_m(g, rho, c.z()), r) << i;
    by_placement[t.placement[i]].push_back(i);
  }
  // Within a placed block every distance is the drum bed's (rigid motion); between blocks no overlap.
  std::size_t pairs = 0;
  for (const auto& [pid, idx] : by_placement)
    for (std::size_t a = 0; a < idx.size(); ++a)
      for (std::size_t b = a + 1; b < idx.size(); ++b) {
        const SourceGrain& ga = src[t.source_grain[idx[a]]];
        const SourceGrain& gb = src[t.source_grain[idx[b]]];
        const double d_src = std::sqrt((ga.x_m - gb.x_m) * (ga.x_m - gb.x_m) + (ga.y_m - gb.y_m) * (ga.y_m - gb.y_m) +
                                       (ga.z_m - gb.z_m) * (ga.z_m - gb.z_m));
        EXPECT_NEAR((t.centres_m[idx[a]] - t.centres_m[idx[b]]).norm(), d_src, 1e-12);
        ++pairs;
      }
  EXPECT_GT(pairs, 1000u);
  for (std::size_t i = 0; i < t.centres_m.size(); ++i)
    for (std::size_t j = i + 1; j < t.centres_m.size(); ++j)
      if (t.placement[i] != t.placement[j]) {
        EXPECT_GE((t.centres_m[i] - t.centres_m[j]).norm(), t.radii_m[i] + t.radii_m[j]) << i << " " << j;
      }
}

TEST(DrumBedTransfer, TransferKeepsBlocksRigidInsideTheVesselAtTheTargetCount) {
  const std::vector<SourceGrain> bed = read_bed(kBedFile);
  const HopperGeometry g = small_vessel();
  const DrumBedTransfer t = transfer_drum_bed(bed, g, kBlockEdge, 1, 400);
  EXPECT_EQ(t.centres_m.size(), 400u);
  EXPECT_GT(t.counts.dropped_above_target, 0u);
  EXPECT_GT(t.counts.blocks, 5u);
  EXPECT_LT(t.counts.blocks, t.counts.cells);          // the cells cut by the drum wall or the free surface are left out
  EXPECT_GT(t.counts.placements, t.counts.blocks);     // blocks are reused
  EXPECT_GT(t.counts.dropped_at_walls, 0u);     // the cone cuts the lowest blocks
  EXPECT_DOUBLE_EQ(t.counts.block_edge_m, 4.0 * 3e-3);
  expect_valid_transfer(t, bed, g);
  // Deterministic in the seed, different for another seed.
  const DrumBedTransfer again = transfer_drum_bed(bed, g, kBlockEdge, 1, 400);
  EXPECT_EQ(again.centres_m, t.centres_m);
  const DrumBedTransfer other = transfer_drum_bed(bed, g, kBlockEdge, 2, 400);
  EXPECT_EQ(other.centres_m.size(), 400u);
  EXPECT_NE(other.source_grain, t.source_grain);
  expect_valid_transfer(other, bed, g);
}

TEST(DrumBedTransfer, VesselFullBeforeTheTargetStopsWithWhatFits) {
  const std::vector<SourceGrain> bed = read_bed(kBedFile);
  const HopperGeometry g = small_vessel();
  const DrumBedTransfer t = transfer_drum_bed(bed, g, kBlockEdge, 1, 100000);
  EXPECT_LT(t.centres_m.size(), 100000u);
  EXPECT_GT(t.centres_m.size(), 400u);
  EXPECT_EQ(t.counts.dropped_above_target, 0u);
  expect_valid_transfer(t, bed, g);
}

TEST(DrumBedTransfer, SyntheticCubicBedIsTiledAndFlippedRigidly) {
  // A simple cubic bed, spacing 1.02 d, 12 x 3 x 12 grains (a 'drum bed' of one material, any frame):
  // every cell is full, so every cell is a block, and the transfer stays rigid per block.
  const double d = 3e-3, s = 1.02 * d;
  std::vector<SourceGrain> src;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 12; ++k) src.push_back({0.1 + i * s, -0.004 + j * s, -0.05 + k * s, 0.5 * d});
  VesselInDiameters v = small_vessel_in_diameters();
  v.vessel = VesselKind::flat_bottom;
  v.top_diameter_over_d = 14.0;
  const HopperGeometry g(v);
  const DrumBedTransfer t = transfer_drum_bed(src, g, kBlockEdge, 1, 600);
  EXPECT_EQ(t.centres_m.size(), 600u);
  EXPECT_EQ(t.counts.cells, 9u);   // 3 x 3 cells of 4 x 3 x 4 grains in x-z, the whole y extent
  EXPECT_EQ(t.counts.blocks, 9u);  // all full
  expect_valid_transfer(t, src, g);
}

TEST(DrumBedTransfer, RejectsAnEmptyBedAndANonPositiveBlock) {
  EXPECT_THROW(transfer_drum_bed({}, small_vessel(), kBlockEdge, 1, 10), std::invalid_argument);
  EXPECT_THROW(transfer_drum_bed({{0, 0, 0, 1.5e-3}}, small_vessel(), 0.0, 1, 10), std::invalid_argument);
}

}  // namespace
}  // namespace vgdr::particles::hopper
