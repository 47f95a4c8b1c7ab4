// Filling a hopper vessel (particles/hopper/vessel.h) with monodisperse spheres of diameter d before
// settling: an offset square lattice or random sequential insertion. Pure and deterministic in the
// seed; the settling itself is particles::settle_bed (particles/bed_preparation.h).
#pragma once
#include <cstddef>
#include <cstdint>

#include "particles/hopper/vessel.h"
#include "particles/particle_state.h"

namespace vgdr::particles::hopper {

enum class FillKind {
  lattice,   // offset square lattice (settles to an ordered, BCT-like bed)
  random,    // random sequential insertion (settles to a random packing)
  drum_bed,  // the grains of a drum bed moved block by block (particles/hopper/drum_bed_transfer.h)
};

// Lattice sites (spacing 1.1 d, odd layers offset by half a spacing, jitter +-0.04 d per axis) whose
// sphere lies 0.05 d clear of the side walls, from the gate up; the lowest max_particles sites (0: all).
ParticleState lattice_fill(const HopperGeometry& g, double density_kg_m3, std::uint64_t seed,
                           std::size_t max_particles = 0);

// Random sequential insertion: uniform candidate centres in the vessel's bounding cylinder, kept if
// the sphere lies inside the vessel with 0.05 d margin (sphere_inside_vessel) and 0.05 d clear of every
// kept sphere, until the kept volume reaches solid_fraction (in (0, 0.4)) of the vessel volume or
// 200 x the target count of candidates was tried. Sorted bottom up; the lowest max_particles (0: all).
ParticleState random_fill(const HopperGeometry& g, double density_kg_m3, double solid_fraction, std::uint64_t seed,
                          std::size_t max_particles = 0);

}  // namespace vgdr::particles::hopper
