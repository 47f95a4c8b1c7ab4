// Hopper validation runs: a short Beverloo discharge of a flat-bottomed silo at D/d = 6, and the
// mass-flow / funnel-flow pair of scenarios/hopper_mass_flow.toml and hopper_funnel_flow.toml.
// The material is stated inline (glass-bead-like spheres, K = 0) so that a recalibration of the
// presets does not change what these tests check. The longer validations (Beverloo table, cones
// against Rose-Tanaka) are documented commands in docs/hopper.md.
#include "scenarios/hopper/hopper.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

namespace vgdr::scenarios {
namespace {
namespace fs = std::filesystem;
namespace ph = particles::hopper;

// Glass-bead-like spheres stated inline (the values of scenarios/materials/glass_beads.toml on
// 2026-12-13): 2500 kg/m^3, K1 = 2000 N/m, e = 0.9, mu_pp = 0.3/0.25, no cohesion.
MaterialSpec glass_spheres(double mu_s_pw, double mu_d_pw) {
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

HopperScenario silo(double orifice_over_d, double bin_height_over_d, double discharge_time_s) {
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

void print_run(const char* what, const HopperScenario& s, const HopperRunResult& r) {
  std::printf("%s: D/d %.3g, N %zu, fill %.1f d, rho_b %.0f (interior %.0f) kg/m^3, rate %.4g kg/s, Beverloo(xRT) %.4g "
              "kg/s, ratio %.3f, regime %s, wall/core %.3f, stagnant %.3f, discharged %.3f, end %.2f s, wall %.1f s\n",
              what, s.hopper.orifice_over_d, r.initial_particles, r.fill_height_m / s.hopper.particle_diameter_m,
              r.bulk_density_kg_m3, r.interior_bulk_density_kg_m3, r.stats.steady_rate_kg_s, r.beverloo_rate_kg_s,
              r.stats.steady_rate_kg_s / r.beverloo_rate_kg_s, ph::regime_code(r.stats.regime), r.stats.wall_to_core_speed_ratio,
              r.stats.stagnant_fraction, r.stats.discharged_fraction, r.samples.back().time_s, r.wall_time_s);
}

// Short Beverloo check (the full table at D/d = 6, 8, 10 is a documented command: docs/hopper.md): a
// flat-bottomed silo 2.5 D + 2 d = 17 d wide, random fill settling ~9 d deep, 0.5 s of discharge.
// Steady rate = least-squares slope of m(t) between 20 % and 80 % of the discharged mass;
// Beverloo with C = 0.58, k = 1.5 and the interior bulk density of the settled fill.
TEST(HopperBeverloo, FlatBottomSiloAtDOverDSixWithinFifteenPercent) {
  HopperScenario s = silo(6.0, 18.0, 0.5);
  s.hopper.fill = "random";
  const HopperRunResult r = simulate_hopper(s);
  print_run("beverloo-short", s, r);
  EXPECT_EQ(r.stats.regime, ph::HopperRegime::funnel_flow);  // a flat bottom keeps corner stagnant zones
  ASSERT_GT(r.beverloo_rate_kg_s, 0.0);
  EXPECT_DOUBLE_EQ(r.beverloo_rate_kg_s, r.beverloo_flat_rate_kg_s);
  // Random packing: interior solid fraction between random loose and random close packing.
  EXPECT_GT(r.interior_bulk_density_kg_m3 / 2500.0, 0.55);
  EXPECT_LT(r.interior_bulk_density_kg_m3 / 2500.0, 0.66);
  EXPECT_NEAR(r.stats.steady_rate_kg_s / r.beverloo_rate_kg_s, 1.0, 0.15);
}

// Mass flow vs funnel flow (scenarios/hopper_mass_flow.toml, hopper_funnel_flow.toml; the funnel
// case is shortened to 0.35 s of discharge here). Both agree with the Jenike expectation.
TEST(HopperRegimes, SteepSmoothConeIsMassFlowShallowRoughIsFunnelFlow) {
  const fs::path dir = fs::path(VGDR_SOURCE_DIR) / "scenarios";
  HopperScenario mf = load_hopper_scenario(dir / "hopper_mass_flow.toml");
  // The files state the material inline; check the values this test relies on.
  ASSERT_DOUBLE_EQ(mf.material.dem.mu_d_pw, 0.05);
  ASSERT_DOUBLE_EQ(mf.material.dem.bond_number, 0.0);
  const HopperRunResult a = simulate_hopper(mf);
  print_run("mass-flow", mf, a);
  EXPECT_TRUE(a.jenike.mass_flow);
  EXPECT_EQ(a.stats.regime, ph::HopperRegime::mass_flow);
  EXPECT_GT(a.stats.wall_to_core_speed_ratio, 0.7);
  EXPECT_LT(a.stats.stagnant_fraction, 0.05);

  HopperScenario ff = load_hopper_scenario(dir / "hopper_funnel_flow.toml");
  ASSERT_DOUBLE_EQ(ff.material.dem.mu_d_pw, 0.8);
  ASSERT_DOUBLE_EQ(ff.material.dem.bond_number, 0.0);
  ff.hopper.discharge_time_s = 0.35;
  const HopperRunResult b = simulate_hopper(ff);
  print_run("funnel-flow", ff, b);
  EXPECT_FALSE(b.jenike.mass_flow);
  EXPECT_EQ(b.stats.regime, ph::HopperRegime::funnel_flow);
  EXPECT_LT(b.stats.wall_to_core_speed_ratio, 0.4);
  EXPECT_FALSE(b.stats.arched_at_end);
}

}  // namespace
}  // namespace vgdr::scenarios
