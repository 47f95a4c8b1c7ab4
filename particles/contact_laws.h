// Contact laws of the cohesive DEM (Faqih et al. 2006, Sec. 4): Walton–Braun latching spring
// (normal), Walton's incrementally slipping friction (tangential) and square-well cohesion.
// Each law is a stateless kernel: the contact history goes in, the new history comes out.
// SI units throughout. Formulas and the paper's wording: docs/dem-model.md.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace vgdr::particles {

// Particle material and the four friction coefficients of the paper. One material per bed.
struct Material {
  double density_kg_m3 = 2500.0;           // solid density of the grains, > 0
  double K1_N_m = 2000.0;                  // loading (compression) stiffness K1, > 0
  double restitution = 0.9;                // e = sqrt(K1/K2), in (0, 1]; sets K2 = K1/e^2
  double tangential_stiffness_ratio = 2.0 / 7.0;  // k_T / K1, in (0, 1]
  double mu_s_pp = 0.5;                    // particle–particle static friction, >= 0
  double mu_d_pp = 0.4;                    // particle–particle dynamic friction, 0 <= mu_d <= mu_s
  double mu_s_pw = 0.5;                    // particle–wall static friction, >= 0
  double mu_d_pw = 0.4;                    // particle–wall dynamic friction, 0 <= mu_d <= mu_s
  double bond_number = 0.0;                // K = F_cohes/(m g), >= 0 (paper: 0..90)
  double cohesion_range_m = 0.0;           // square-well width as a surface gap, 0 = contact only;
                                           // 0 <= range <= smallest particle radius (checked by the engine)
};
// The well depth is K m |g| with g the engine's gravity vector (DemParams::gravity_m_s2).

// Throws std::invalid_argument naming the field (e.g. "material.restitution"), the value and the
// allowed range. `prefix` is prepended to the field names ("material" by default).
void validate(const Material& material, const char* prefix = "material");

// K2 from K1 and the restitution coefficient: K2 = K1 / e^2 (since e = sqrt(K1/K2)).
// Preconditions: K1 > 0, 0 < e <= 1 (throws std::invalid_argument otherwise).
double unloading_stiffness(double K1_N_m, double restitution);

// e = sqrt(K1/K2).
inline double restitution_from_stiffness(double K1_N_m, double K2_N_m) { return std::sqrt(K1_N_m / K2_N_m); }

// Normal: Walton–Braun latching spring.
struct NormalForce {
  double force_N = 0.0;       // repulsive elastic force magnitude, >= 0
  double max_overlap_m = 0.0;  // history: largest overlap alpha_max of this contact so far
};

// F = K1 alpha while loading beyond alpha_max; F = K2 (alpha - alpha0) on recovery and on reloading
// below the K1 line, alpha0 = alpha_max (1 - K1/K2) the permanent set. Equivalent closed form:
//   alpha_max' = max(alpha_max, alpha);  F = max(0, min(K1 alpha, K2 (alpha - alpha0(alpha_max')))).
// overlap_m <= 0 (separated) returns {0, 0}: the history is reset. Preconditions: 0 < K1 <= K2.
inline NormalForce latching_spring_force(double overlap_m, double max_overlap_m, double K1_N_m,
                                         double K2_N_m) {
  if (!(overlap_m > 0.0)) return {0.0, 0.0};
  const double alpha_max = std::max(max_overlap_m, overlap_m);
  const double alpha0 = alpha_max * (1.0 - K1_N_m / K2_N_m);
  const double f = std::min(K1_N_m * overlap_m, K2_N_m * (overlap_m - alpha0));
  return {std::max(0.0, f), alpha_max};
}

// Same law with the permanent-set factor (1 - K1/K2) precomputed (hot loop; identical result to
// latching_spring_force when set_factor == 1 - K1/K2 computed the same way).
inline NormalForce latching_spring_force_fast(double overlap_m, double max_overlap_m, double K1_N_m,
                                              double K2_N_m, double set_factor) {
  const double alpha_max = std::max(max_overlap_m, overlap_m);
  const double alpha0 = alpha_max * set_factor;
  const double f = std::min(K1_N_m * overlap_m, K2_N_m * (overlap_m - alpha0));
  return {std::max(0.0, f), alpha_max};
}

// Tangential: Walton's incrementally slipping friction.
struct TangentialForce {
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();  // history: tangential force on particle i
  bool sliding = false;                                // history: contact is slipping
};

struct FrictionParams {
  double stiffness_N_m = 0.0;  // k_T
  double mu_static = 0.0;      // limit to start slipping: |T| > mu_s F_N
  double mu_dynamic = 0.0;     // |T| = mu_d F_N while slipping; mu_d <= mu_s
};

// Below this tilt (sin^2 of the angle between the stored force and the new plane) the rescale factor
// 1/sqrt(1 - tilt) is taken from its series 1 + tilt/2 + 3 tilt^2/8, whose truncation error
// (5/16 tilt^3 < 4e-19 relative) is below double rounding: no square root on the hot path. A contact's
// normal turns by ~|v_t| dt / d per step, so tilt ~ 1e-7 even at 0.1 m/s sliding with dt = 1e-5 s.
inline constexpr double kSeriesRescaleMaxTilt = 1e-6;

// The stored tangential force rotated with the contact plane: projected onto the plane normal to the
// new unit normal `n` and rescaled to its previous magnitude. Zero stays zero; a force normal to the
// new plane is lost. Precondition: |n| = 1 (to rounding).
inline Eigen::Vector3d rotate_onto_tangent_plane(const Eigen::Vector3d& force_N, const Eigen::Vector3d& n) {
  const double mag2 = force_N.squaredNorm();
  if (mag2 == 0.0) return force_N;
  const double normal_part = force_N.dot(n);
  const Eigen::Vector3d projected = force_N - normal_part * n;
  const double tilt = normal_part * normal_part / mag2;
  if (tilt < kSeriesRescaleMaxTilt) return projected * (1.0 + tilt * (0.5 + 0.375 * tilt));
  const double proj2 = projected.squaredNorm();
  if (proj2 == 0.0) return Eigen::Vector3d::Zero();  // history normal to the new plane: lost
  return projected * std::sqrt(mag2 / proj2);
}

// One step of the incrementally slipping model, for the force on particle i:
//   T' = rotate(T, n) - k_T ds  (ds: tangential displacement of i relative to j over the step)
//   sticking: if |T'| > mu_s F_N  -> start sliding, T = mu_d F_N T'/|T'|; else T = T'.
//   sliding : if |T'| > mu_d F_N  -> keep sliding, T = mu_d F_N T'/|T'|;
//             else (slip stopped or reversed: the spring no longer loads the limit) -> stick, T = T'.
// `normal_force_N` is the total compressive contact force F_N (>= 0; see docs/dem-model.md for how
// cohesion enters it). `slip_increment_m` must lie in the tangent plane of `n`.
inline TangentialForce incremental_slip_force(const TangentialForce& history, const Eigen::Vector3d& n,
                                              const Eigen::Vector3d& slip_increment_m,
                                              double normal_force_N, const FrictionParams& p) {
  const Eigen::Vector3d trial = rotate_onto_tangent_plane(history.force_N, n) - p.stiffness_N_m * slip_increment_m;
  const double trial2 = trial.squaredNorm();
  const double limit = (history.sliding ? p.mu_dynamic : p.mu_static) * normal_force_N;
  if (trial2 > limit * limit) {
    const double slide_limit = p.mu_dynamic * normal_force_N;
    return {trial * (slide_limit / std::sqrt(trial2)), true};
  }
  return {trial, false};
}

// Cohesion: square well.
// Whether the surface gap is within the well: overlap_m > -range_m (range 0: only while overlapping).
inline bool in_square_well(double overlap_m, double range_m) { return overlap_m > -range_m; }

// Attractive normal force magnitude: `well_depth_N` (= K m g) while the surface gap is within the
// well (in_square_well), else 0.
inline double square_well_cohesion_force(double overlap_m, double range_m, double well_depth_N) {
  return in_square_well(overlap_m, range_m) ? well_depth_N : 0.0;
}

// Mass entering K m g for a pair of unequal particles: the lighter particle's mass (K is then the
// ratio of the bond to the weight of the particle it can hold up). For a wall, the particle's own mass.
inline double pair_cohesion_mass(double mass_i_kg, double mass_j_kg) { return std::min(mass_i_kg, mass_j_kg); }


// Per-contact-type constants of the assembled contact law (one for particle–particle contacts, one
// per wall friction for particle–wall contacts). SI units.
struct ContactLaw {
  double K1_N_m = 0.0;         // loading stiffness, > 0
  double K2_N_m = 0.0;         // unloading stiffness, >= K1
  double set_factor = 0.0;     // 1 - K1/K2 (permanent-set factor of latching_spring_force_fast)
  FrictionParams friction;     // k_T, mu_s, mu_d of this contact type
  bool cohesion = false;       // square well on (the contact acts inside the well even when apart)
  double cohesion_range_m = 0.0;      // square-well width as a surface gap, >= 0
  double well_depth_per_kg_N_kg = 0.0;  // K |g|: the well depth is this times ContactInput::cohesion_mass_kg
};

// History of one contact, carried from step to step (zero for a new or separated contact).
struct ContactHistory {
  Eigen::Vector3d tangential_force_N = Eigen::Vector3d::Zero();  // tangential force on particle i
  double max_overlap_m = 0.0;  // largest overlap so far (latching spring), 0 while apart
  bool sliding = false;        // the tangential force is at the dynamic limit
};

// The geometry and kinematics of one contact between particle i and a particle j or a wall.
struct ContactInput {
  double overlap_m = 0.0;  // r_i + r_j - distance (pair) or r_i - distance to the wall; < 0: surface gap
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, from j (or the wall) towards i
  // Velocity of i's surface relative to j's (or the wall's) at the contact point, m/s. Read only
  // while overlapping; its normal part is ignored.
  Eigen::Vector3d relative_velocity_m_s = Eigen::Vector3d::Zero();
  double slip_dt_s = 0.0;         // time over which the tangential slip accumulates, s (0: re-evaluation)
  double cohesion_mass_kg = 0.0;  // mass m of K m g: pair_cohesion_mass for pairs, the particle's for walls
};

struct ContactForce {
  // false: apart and outside the well (or no cohesion): no force at all; the history is reset.
  bool acts = false;
  bool touching = false;   // overlap_m > 0
  bool cohesive = false;   // the square well pulls (inside the well with a well depth > 0)
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();  // on particle i; the partner gets -force_N
  // T x n: the torque on i is lever_i * this, on j lever_j * this (N; levers in m).
  Eigen::Vector3d torque_per_lever_N = Eigen::Vector3d::Zero();
  ContactHistory history;  // the contact's history after this evaluation
};

// The contact force of one particle–particle or particle–wall contact (LAMMPS GRANULAR style: plain
// inputs, plain outputs, no engine state). Overlapping: latching spring F_N, incremental slip T over
// ds = (v_rel - (v_rel.n) n) dt, force (F_N - F_c) n + T with F_c the square-well cohesion. Apart:
// -F_c n inside the well, nothing outside; the history is reset. Preconditions: |normal| = 1,
// 0 < K1 <= K2, law.friction as in incremental_slip_force. Always inlined: the engine's contact loops
// run it millions of times a second (GCC would otherwise call it out of line from some of them).
[[gnu::always_inline]] inline ContactForce contact_force(const ContactLaw& law, const ContactInput& in, const ContactHistory& before) {
  ContactForce out;
  const Eigen::Vector3d& n = in.normal;
  double fc = 0.0;
  if (law.cohesion) {
    fc = square_well_cohesion_force(in.overlap_m, law.cohesion_range_m, law.well_depth_per_kg_N_kg * in.cohesion_mass_kg);
    out.cohesive = fc > 0.0;
  }
  if (!(in.overlap_m > 0.0)) {
    out.acts = law.cohesion && in_square_well(in.overlap_m, law.cohesion_range_m);
    if (out.acts) out.force_N = -fc * n;
    return out;
  }
  out.acts = true;
  out.touching = true;
  const NormalForce nf =
      latching_spring_force_fast(in.overlap_m, before.max_overlap_m, law.K1_N_m, law.K2_N_m, law.set_factor);
  const Eigen::Vector3d& vrel = in.relative_velocity_m_s;
  const Eigen::Vector3d ds = (vrel - vrel.dot(n) * n) * in.slip_dt_s;
  const TangentialForce tf =
      incremental_slip_force({before.tangential_force_N, before.sliding}, n, ds, nf.force_N, law.friction);
  out.force_N = (nf.force_N - fc) * n + tf.force_N;
  out.torque_per_lever_N = tf.force_N.cross(n);
  out.history = ContactHistory{tf.force_N, nf.max_overlap_m, tf.sliding};
  return out;
}

}  // namespace vgdr::particles
