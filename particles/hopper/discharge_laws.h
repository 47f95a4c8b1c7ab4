// Discharge-rate and flow-boundary laws of hoppers and silos (pure functions, SI units, angles in
// degrees as the literature states them).
#pragma once

namespace vgdr::particles::hopper {

// The empirical constants of Beverloo's law (Beverloo et al. 1961; Nedderman, "Statics and
// kinematics of granular materials", 1992, ch. 10: C 0.55-0.65, k 1.3-1.5 for spheres).
struct BeverlooCoefficients {
  double C = 0.58;  // discharge coefficient, dimensionless
  double k = 1.5;   // empty-annulus width in particle diameters, dimensionless
};

// Beverloo et al. (1961): W = C rho_b sqrt(g) (D - k d)^{5/2}, kg/s (0 if D <= k d).
// rho_b = bulk density, kg/m^3; D = orifice diameter, m; d = particle diameter, m; g in m/s^2 (the
// scenario's, dem.gravity_m_s2).
double beverloo_rate_kg_s(double bulk_density_kg_m3, double orifice_m, double particle_diameter_m,
                          double gravity_m_s2, const BeverlooCoefficients& coefficients = {});

// Rose & Tanaka (1959) hopper factor (tan theta tan phi_d)^-0.35 for theta < 90 - phi_d, else 1;
// theta = half-angle from the vertical, phi_d = stagnant-zone boundary angle from the horizontal, deg.
double rose_tanaka_factor(double half_angle_from_vertical_deg, double phi_d_deg = 45.0);

// Jenike mass-flow boundary for a CONICAL hopper, in the approximation of Arnold & McLean (1976)
// (Powder Technol. 13, 255-260) to Jenike's charts (Bulletin 123, 1964):
//   theta_c = 90 deg - 0.5 acos((1 - sin delta) / (2 sin delta)) - phi_w,
// theta_c = the largest half-angle from the vertical that gives mass flow, deg (may be <= 0: mass
// flow impossible); delta = effective angle of internal friction, phi_w = wall friction angle.
// Preconditions (std::invalid_argument otherwise): delta in [asin(1/3) = 19.47, 90) deg (the acos
// argument must be <= 1), phi_w in [0, 90) deg.
double jenike_conical_mass_flow_half_angle_deg(double effective_friction_angle_deg, double wall_friction_angle_deg);

// The Jenike expectation for one hopper: phi_w = atan(mu_d_pw) (the sliding particle-wall
// coefficient: Jenike's wall yield locus is measured in steady sliding), delta = the material's
// effective angle of internal friction. A flat bottom (half-angle 90) is never mass flow.
struct JenikeExpectation {
  double effective_friction_angle_deg = 0.0;  // delta, deg
  double wall_friction_angle_deg = 0.0;       // phi_w, deg
  double mass_flow_half_angle_deg = 0.0;      // theta_c, deg
  double half_angle_from_vertical_deg = 0.0;  // the hopper's theta, deg
  bool mass_flow = false;                     // theta < theta_c
};
// half_angle_from_vertical_deg: the hopper's (90 for a flat bottom, which is never mass flow).
JenikeExpectation jenike_expectation(double half_angle_from_vertical_deg, bool flat_bottom,
                                     double effective_friction_angle_deg, double mu_d_pw);

}  // namespace vgdr::particles::hopper
