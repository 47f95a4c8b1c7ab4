// Compiled with -ffp-contract=off (particles/CMakeLists.txt): a fused multiply-add would round once
// where contact_force rounds twice, and the batch would no longer match it bit for bit.
#include "particles/contact_batch.h"

#include <cmath>

// GCC builds one clone of the batch loop per instruction set and picks the best one for the CPU at
// load time (an ifunc). Left out under clang and the sanitizers (baseline SSE2 only).
#if defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) && defined(__x86_64__)
#define VGDR_BATCH_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define VGDR_BATCH_CLONES
#endif

namespace vgdr::particles {
namespace {

// a . b as Eigen evaluates it for Vector3d (its reduction order): (ax bx + ay by) + az bz.
inline double dot3(double ax, double ay, double az, double bx, double by, double bz) {
  return (ax * bx + ay * by) + az * bz;
}

}  // namespace

VGDR_BATCH_CLONES void gather_contact_batch(const PairGatherSource& src, const std::uint32_t* __restrict i,
                                            const std::uint32_t* __restrict j, const std::uint32_t* __restrict k,
                                            ContactBatch& b) {
  const std::size_t n = b.count;
  const double* __restrict vx = src.vx;
  const double* __restrict vy = src.vy;
  const double* __restrict vz = src.vz;
  const double* __restrict wx = src.wx;
  const double* __restrict wy = src.wy;
  const double* __restrict wz = src.wz;
  const double* __restrict mass = src.mass;
  const PairListHistory* __restrict hist = src.history;
#pragma omp simd
  for (std::size_t e = 0; e < n; ++e) {
    const std::uint32_t a = i[e], c = j[e], q = k[e];
    b.vx[e] = vx[a] - vx[c];
    b.vy[e] = vy[a] - vy[c];
    b.vz[e] = vz[a] - vz[c];
    b.wix[e] = wx[a];
    b.wiy[e] = wy[a];
    b.wiz[e] = wz[a];
    b.wjx[e] = wx[c];
    b.wjy[e] = wy[c];
    b.wjz[e] = wz[c];
    b.htx[e] = hist[q].tx;
    b.hty[e] = hist[q].ty;
    b.htz[e] = hist[q].tz;
    b.hmax[e] = hist[q].max_overlap_m;
  }
  if (src.cohesive) {
#pragma omp simd
    for (std::size_t e = 0; e < n; ++e) b.cohesion_mass[e] = pair_cohesion_mass(mass[i[e]], mass[j[e]]);
  } else {
    for (std::size_t e = 0; e < n; ++e) b.cohesion_mass[e] = 0.0;
  }
  const std::uint8_t* __restrict sliding = src.sliding;
  for (std::size_t e = 0; e < n; ++e) b.hsliding[e] = sliding[k[e]] != 0 ? 1.0 : 0.0;
}

VGDR_BATCH_CLONES void evaluate_contact_batch(const ContactLaw& law, double slip_dt_s, ContactBatch& b) {
  const std::size_t n = b.count;
  const double K1 = law.K1_N_m, K2 = law.K2_N_m, set = law.set_factor;
  const double kT = law.friction.stiffness_N_m, mu_s = law.friction.mu_static, mu_d = law.friction.mu_dynamic;
  const double cohesion = law.cohesion ? 1.0 : 0.0, range = law.cohesion_range_m;
  const double depth_per_kg = law.well_depth_per_kg_N_kg;
#pragma omp simd
  for (std::size_t e = 0; e < n; ++e) {
    // Geometry (the pair loop): unit normal from j to i, overlap, lever arms to the contact point at
    // the middle of the overlap: a_i + a_j = dist, so the pair exerts no net torque about any point
    // (angular momentum is conserved exactly).
    const double dist = std::sqrt(b.r2[e]);
    const double ov = (b.ri[e] + b.rj[e]) - dist;
    const double inv = 1.0 / dist;
    const double nx = b.dx[e] * inv, ny = b.dy[e] * inv, nz = b.dz[e] * inv;
    const bool touch = ov > 0.0;
    const double ai = touch ? b.ri[e] - 0.5 * ov : 0.0;
    const double aj = touch ? b.rj[e] - 0.5 * ov : 0.0;
    // Relative surface velocity (v_i - v_j) - (a_i w_i + a_j w_j) x n.
    const double lx = ai * b.wix[e] + aj * b.wjx[e], ly = ai * b.wiy[e] + aj * b.wjy[e],
                 lz = ai * b.wiz[e] + aj * b.wjz[e];
    const double vrx = b.vx[e] - (ly * nz - lz * ny), vry = b.vy[e] - (lz * nx - lx * nz),
                 vrz = b.vz[e] - (lx * ny - ly * nx);
    // Square-well cohesion.
    const bool in_well = ov > -range;
    const bool pulls = (cohesion != 0.0) & in_well;  // bitwise: no branch in the loop
    const double fc = pulls ? depth_per_kg * b.cohesion_mass[e] : 0.0;
    // Latching spring (latching_spring_force_fast): std::max / std::min as ternaries of the same compare.
    const double amax = b.hmax[e] < ov ? ov : b.hmax[e];
    const double alpha0 = amax * set;
    const double f_load = K1 * ov, f_unload = K2 * (ov - alpha0);
    const double f_min = f_unload < f_load ? f_unload : f_load;
    const double FN = 0.0 < f_min ? f_min : 0.0;
    // Slip increment ds = (v_rel - (v_rel . n) n) dt.
    const double vn = dot3(vrx, vry, vrz, nx, ny, nz);
    const double dsx = (vrx - vn * nx) * slip_dt_s, dsy = (vry - vn * ny) * slip_dt_s,
                 dsz = (vrz - vn * nz) * slip_dt_s;
    // Stored tangential force rotated onto the new tangent plane (rotate_onto_tangent_plane).
    const double tx = b.htx[e], ty = b.hty[e], tz = b.htz[e];
    const double mag2 = dot3(tx, ty, tz, tx, ty, tz);
    const double np = dot3(tx, ty, tz, nx, ny, nz);
    const double px = tx - np * nx, py = ty - np * ny, pz = tz - np * nz;
    const double tilt = np * np / mag2;
    const double proj2 = dot3(px, py, pz, px, py, pz);
    const double series = 1.0 + tilt * (0.5 + 0.375 * tilt);
    const double exact = std::sqrt(mag2 / proj2);
    const bool use_series = tilt < kSeriesRescaleMaxTilt;
    const double scale = use_series ? series : exact;
    const bool keep = mag2 == 0.0;                  // no stored force: it stays as it is
    const bool lost = (!use_series) & (proj2 == 0.0);  // stored force normal to the new plane: +0
    const double rx = keep ? tx : (lost ? 0.0 : px * scale), ry = keep ? ty : (lost ? 0.0 : py * scale),
                 rz = keep ? tz : (lost ? 0.0 : pz * scale);
    // Incremental slip (incremental_slip_force).
    const double trx = rx - kT * dsx, try_ = ry - kT * dsy, trz = rz - kT * dsz;
    const double trial2 = dot3(trx, try_, trz, trx, try_, trz);
    const double limit = (b.hsliding[e] != 0.0 ? mu_d : mu_s) * FN;
    const bool slides = trial2 > limit * limit;
    const double slide_scale = (mu_d * FN) / std::sqrt(trial2);
    const double Tx = slides ? trx * slide_scale : trx, Ty = slides ? try_ * slide_scale : try_,
                 Tz = slides ? trz * slide_scale : trz;
    // Assembly: touching (F_N - F_c) n + T; apart -F_c n inside the well, nothing outside.
    const double s = FN - fc;
    const bool acts = touch | pulls;
    const double mfc = -fc;
    b.fx[e] = touch ? s * nx + Tx : (acts ? mfc * nx : 0.0);
    b.fy[e] = touch ? s * ny + Ty : (acts ? mfc * ny : 0.0);
    b.fz[e] = touch ? s * nz + Tz : (acts ? mfc * nz : 0.0);
    b.tux[e] = touch ? Ty * nz - Tz * ny : 0.0;
    b.tuy[e] = touch ? Tz * nx - Tx * nz : 0.0;
    b.tuz[e] = touch ? Tx * ny - Ty * nx : 0.0;
    b.htx[e] = touch ? Tx : 0.0;
    b.hty[e] = touch ? Ty : 0.0;
    b.htz[e] = touch ? Tz : 0.0;
    b.hmax[e] = touch ? amax : 0.0;
    b.hsliding[e] = (touch & slides) ? 1.0 : 0.0;
    b.ai[e] = ai;
    b.aj[e] = aj;
    b.overlap[e] = ov;
    b.acts[e] = acts ? 1.0 : 0.0;
    b.touching[e] = touch ? 1.0 : 0.0;
    b.cohesive[e] = fc > 0.0 ? 1.0 : 0.0;
  }
}

}  // namespace vgdr::particles
