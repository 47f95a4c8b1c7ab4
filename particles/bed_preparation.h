// Filling the drum: seeded lattice-with-jitter insertion in the drum cross-section and settling under
// gravity to the target fill. See docs/dem-model.md ("Bed preparation") for the fill definition.
#pragma once
#include <cstddef>
#include <cstdint>

#include "particles/bed.h"
#include "particles/contact_laws.h"
#include "particles/dem.h"
#include "particles/size_distribution.h"

namespace vgdr::particles {

struct BedPreparationParams {
  DrumGeometry drum;                 // drum about the world y axis, centred at the origin
  bool periodic_y = false;           // periodic slice along y instead of end caps (drum.end_caps ignored)
  SizeDistribution sizes;            // particle diameters
  double fill_fraction = 0.4;        // bulk volume of the settled bed / drum volume, in (0, 1)
  double packing_fraction = 0.6;     // solid fraction assumed for the settled bed, in (0, 0.74]
  std::uint64_t seed = 1;            // RNG seed for sizes and jitter
  double lattice_gap_fraction = 0.1;   // lattice spacing = d_max (1 + gap), >= 0
  double jitter_fraction = 0.05;       // uniform jitter +- fraction x d_max per axis, in [0, gap/2]
  double settle_ke_per_particle_J = 1e-10;  // settled when KE / N falls below this, > 0
  double min_settle_time_s = 0.05;   // settle at least this long, >= 0
  double max_settle_time_s = 3.0;    // give up (throw) after this, > min
  bool cohesion_during_fill = false;  // false: fill and settle with bond_number = 0, switch on after
};
void validate(const BedPreparationParams& p, const char* prefix = "bed");

// Particle count for the target fill: N = fill V_drum packing / <V_particle>, using the mean volume
// of the sampled size distribution (the radii are those sample_radii(sizes, N, seed) returns).
std::size_t particle_count_for_fill(const BedPreparationParams& p);
// The same count estimated from the mean volume of the first kCountEstimateSamples radii of
// sample_radii (O(kCountEstimateSamples), whatever the count): for bounding a fill before it is made.
inline constexpr std::size_t kCountEstimateSamples = 4096;
double particle_count_estimate(const BedPreparationParams& p);

// Lattice insertion (no overlaps): sites inside the drum, filled from the bottom up, each jittered; in a
// periodic slice each (x, z) column of sites has its own seeded phase along the axis (no axial planes).
// Throws std::invalid_argument if a particle is larger than the drum or the lattice cannot hold N.
ParticleState insert_particles(const BedPreparationParams& p, const Material& material);

struct BedPreparationReport {
  std::size_t particle_count = 0;
  double settle_time_s = 0.0;
  double ke_per_particle_J = 0.0;
  double solid_volume_m3 = 0.0;
  double nominal_fill_fraction = 0.0;  // solid_volume / (packing_fraction V_drum)
  double free_surface_height_m = 0.0;  // highest particle top (z + r) after settling
};

// Settling under gravity with the walls at rest: the bed runs in blocks of 5 ms (at least one step)
// until, after min_settle_time_s, the kinetic energy per particle falls below
// settle_ke_per_particle_J; then the velocities are zeroed and `material_after` is set (the fill may
// have settled with another material, e.g. cohesion off). The particle count must not change while
// settling. Throws std::runtime_error naming <key_prefix>.max_settle_time_s if the bed is not settled
// by max_settle_time_s.
struct SettleParams {
  double settle_ke_per_particle_J = 1e-10;  // J, > 0
  double min_settle_time_s = 0.05;          // s, >= 0
  double max_settle_time_s = 3.0;           // s, > min_settle_time_s
  const char* key_prefix = "bed";           // scenario section the three keys are read from
};
struct SettleReport {
  double settle_time_s = 0.0;      // engine time at the end of settling, s
  double ke_per_particle_J = 0.0;  // kinetic energy per particle at the last check, J
};
SettleReport settle_bed(Bed& bed, const SettleParams& p, const Material& material_after);

// Builds the drum walls and the engine (params.domain_* and periodic_y are set from the drum),
// inserts, settles with the drum at rest (velocities zeroed at the end) and switches the material's
// cohesion on. Throws std::runtime_error if the bed does not settle within max_settle_time_s.
Bed prepare_bed(const BedPreparationParams& p, const Material& material, DemParams dem,
                BedPreparationReport* report = nullptr);

}  // namespace vgdr::particles
