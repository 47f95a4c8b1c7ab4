// The particle–particle contact law of particles/contact_laws.h (contact_force, with the lever arms and
// the relative surface velocity of the pair loop) evaluated for a batch of contacts held as
// structure-of-arrays, so that the compiler runs several contacts per SIMD instruction (AVX-512, AVX2 or
// SSE2, chosen at run time). Every lane performs the very operations of contact_force in the same order,
// without fused multiply-adds (the file is compiled with -ffp-contract=off), so each contact's result is
// bit-identical to contact_force's: tests/particles/contact_batch_test.cpp checks that on random
// contacts. SI units; world frame.
#pragma once
#include <cstddef>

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

// Evaluates contacts [0, b.count) of `b` with `law` (the particle–particle law, law.friction.mu_* of the
// pair) over the slip time `slip_dt_s`: for each, what the pair loop computes with contact_force.
// Preconditions: b.count <= kCapacity, every r2 > 0, as contact_force's.
void evaluate_contact_batch(const ContactLaw& law, double slip_dt_s, ContactBatch& b);

}  // namespace vgdr::particles
