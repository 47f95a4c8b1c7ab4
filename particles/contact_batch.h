// The particle–particle contact law of particles/contact_laws.h (contact_force, with the lever arms and
// the relative surface velocity of the pair loop) evaluated for a batch of contacts held as
// structure-of-arrays, so that the compiler runs several contacts per SIMD instruction (AVX-512, AVX2 or
// SSE2, chosen at run time). Every lane performs the very operations of contact_force in the same order,
// without fused multiply-adds (the file is compiled with -ffp-contract=off), so each contact's result is
// bit-identical to contact_force's: tests/particles/contact_batch_test.cpp checks that on random
// contacts. SI units; world frame.
#pragma once
#include <cstddef>
#include <cstdint>

#include "particles/contact_laws.h"

namespace vgdr::particles {

// One batch of particle pairs (i, j) in range of each other, i.e. |d| < r_i + r_j + cohesion range.
// Flags (sliding, touching, ...) are held as 0.0 / 1.0 so that every array has the same element type
// (a mixed-type loop does not vectorise).
struct ContactBatch {
  static constexpr std::size_t kCapacity = 128;  // measured: 32 / 64 / 128 / 256 / 512 -> 128 fastest (docs/performance.md)
  std::size_t count = 0;  // contacts in use, <= kCapacity

  // Inputs (filled by the caller for e < count).
  double dx[kCapacity], dy[kCapacity], dz[kCapacity];  // d = x_i - x_j (minimum image), m
  double r2[kCapacity];                                // |d|^2 as the pair loop computed it, m^2 (> 0)
  double ri[kCapacity], rj[kCapacity];                 // radii, m
  double vx[kCapacity], vy[kCapacity], vz[kCapacity];  // v_i - v_j, m/s
  double wix[kCapacity], wiy[kCapacity], wiz[kCapacity];  // angular velocity of i, rad/s
  double wjx[kCapacity], wjy[kCapacity], wjz[kCapacity];  // angular velocity of j, rad/s
  double cohesion_mass[kCapacity];                     // m of K m g (pair_cohesion_mass), kg
  // History in: tangential force on i [N], largest overlap [m], sliding flag (0 / 1).
  double htx[kCapacity], hty[kCapacity], htz[kCapacity], hmax[kCapacity], hsliding[kCapacity];

  // Outputs. History out replaces the history-in arrays (htx ... hsliding) in place.
  double fx[kCapacity], fy[kCapacity], fz[kCapacity];     // force on i (j gets -f), N
  double tux[kCapacity], tuy[kCapacity], tuz[kCapacity];  // torque per lever arm T x n, N
  double ai[kCapacity], aj[kCapacity];                    // lever arms of i and j, m (0 when apart)
  double overlap[kCapacity];                              // r_i + r_j - |d|, m
  double acts[kCapacity], touching[kCapacity], cohesive[kCapacity];  // ContactForce's flags, 0 / 1
};

// The history of one neighbour-list entry (a pair in range or not): tangential force on the list's i
// particle [N] and the largest overlap of the current contact [m] (0: none).
struct PairListHistory {
  double tx, ty, tz;
  double max_overlap_m;
};

// Where gather_contact_batch reads the per-particle (SoA, indexed by particle) and per-list-entry
// (indexed by entry) inputs of a batch. SI units, world frame.
struct PairGatherSource {
  const double* vx;  // velocity, m/s
  const double* vy;
  const double* vz;
  const double* wx;  // angular velocity, rad/s
  const double* wy;
  const double* wz;
  const double* mass;                // kg
  const PairListHistory* history;    // per list entry
  const std::uint8_t* sliding;       // per list entry: 1 while the contact slides
  bool cohesive = false;             // cohesion_mass = pair_cohesion_mass (else 0)
};

// Fills, for e < b.count, the inputs of contact e that follow from its particles i[e], j[e] and its
// list entry k[e]: v_i - v_j, w_i, w_j, the cohesion mass and the history in. The geometry inputs (dx,
// dy, dz, r2, ri, rj) are the caller's. One loop of indexed loads (gathers where the CPU has them);
// the same values the pair loop would copy one by one.
void gather_contact_batch(const PairGatherSource& src, const std::uint32_t* i, const std::uint32_t* j,
                          const std::uint32_t* k, ContactBatch& b);

// Evaluates contacts [0, b.count) of `b` with `law` (the particle–particle law, law.friction.mu_* of the
// pair) over the slip time `slip_dt_s`: for each, what the pair loop computes with contact_force.
// Preconditions: b.count <= kCapacity, every r2 > 0, as contact_force's.
void evaluate_contact_batch(const ContactLaw& law, double slip_dt_s, ContactBatch& b);

}  // namespace vgdr::particles
