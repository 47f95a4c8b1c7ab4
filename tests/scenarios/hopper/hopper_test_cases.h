// The validation cases of the hopper tests (hopper_validation_test.cpp, hopper_validation_slow_test.cpp):
// glass-bead-like spheres stated inline (so that a recalibration of the presets does not change what
// the tests check), a flat-bottomed silo 2.5 D + 2 d wide and a cone, and the line each run prints.
#pragma once
#include <cstdio>

#include "scenarios/hopper/hopper.h"

namespace vgdr::scenarios::hopper_cases {
namespace ph = particles::hopper;

// Glass-bead-like spheres stated inline (the values of scenarios/materials/glass_beads.toml on
// 2026-12-13): 2500 kg/m^3, K1 = 2000 N/m, e = 0.9, mu_pp = 0.3/0.25, no cohesion.
inline MaterialSpec glass_spheres(double mu_s_pw, double mu_d_pw) {
  MaterialSpec m;
  m.name = "glass_spheres_inline";
  m.dem.density_kg_m3 = 2500.0;
  m.dem.K1_N_m = 2000.0;
  m.dem.restitution = 0.9;
  m.dem.tangential_stiffness_ratio = 2.0 / 7.0;
  m.dem.mu_s_pp = 0.3;
  m.dem.mu_d_pp = 0.25;
  m.dem.mu_s_pw = mu_s_pw;
  m.dem.mu_d_pw = mu_d_pw;
  m.dem.bond_number = 0.0;
  m.dem.cohesion_range_m = 0.0;
  return m;
}

inline HopperScenario silo(double orifice_over_d, double bin_height_over_d, double discharge_time_s) {
  HopperScenario s;
  s.file = "silo";
  s.material = glass_spheres(0.3, 0.25);
  s.hopper.vessel = "flat_bottom";
  s.hopper.particle_diameter_m = 3e-3;
  s.hopper.orifice_over_d = orifice_over_d;
  s.hopper.top_diameter_over_d = 2.5 * orifice_over_d + 2.0;
  s.hopper.bin_height_over_d = bin_height_over_d;
  s.hopper.discharge_time_s = discharge_time_s;
  s.dem.timestep_s = 2e-5;
  s.dem.threads = 1;
  return s;
}

// Cones D = 6 d, top 14 d, bin 12 d, random fill, the silo's material and time step.
inline HopperScenario glass_cone(double wall_angle_deg) {
  HopperScenario s = silo(6.0, 12.0, 0.8);
  s.file = "cone";
  s.hopper.vessel = "cone";
  s.hopper.wall_angle_deg = wall_angle_deg;
  s.hopper.top_diameter_over_d = 14.0;
  s.hopper.fill = "random";
  return s;
}

inline void print_run(const char* what, const HopperScenario& s, const HopperRunResult& r) {
  std::printf("%s: D/d %.3g, N %zu, fill %.1f d, rho_b %.0f (interior %.0f) kg/m^3, rate %.4g kg/s, Beverloo(xRT) %.4g "
              "kg/s, ratio %.3f, regime %s, wall/core %.3f, stagnant %.3f, discharged %.3f, end %.2f s, wall %.1f s\n",
              what, s.hopper.orifice_over_d, r.initial_particles, r.fill_height_m / s.hopper.particle_diameter_m,
              r.bulk_density_kg_m3, r.interior_bulk_density_kg_m3, r.stats.steady_rate_kg_s, r.beverloo_rate_kg_s,
              r.stats.steady_rate_kg_s / r.beverloo_rate_kg_s, ph::regime_code(r.stats.regime), r.stats.wall_to_core_speed_ratio,
              r.stats.stagnant_fraction, r.stats.discharged_fraction, r.samples.back().time_s, r.wall_time_s);
  std::printf("  plain Beverloo %.4g kg/s, Rose-Tanaka factor %.3f\n", r.beverloo_flat_rate_kg_s,
              r.beverloo_rate_kg_s / r.beverloo_flat_rate_kg_s);
}

}  // namespace vgdr::scenarios::hopper_cases
