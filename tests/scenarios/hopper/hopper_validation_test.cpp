// Hopper validation runs: a short Beverloo discharge of a flat-bottomed silo at D/d = 6, cones of 45,
// 60, 75 deg against Beverloo x Rose-Tanaka (docs/hopper.md "Cones"), and the mass-flow / funnel-flow
// pair of scenarios/hopper_mass_flow.toml and hopper_funnel_flow.toml. The Beverloo table at
// D/d = 6, 8, 10 (longer runs) is hopper_validation_slow_test.cpp.
#include "scenarios/hopper/hopper.h"
#include "tests/scenarios/hopper/hopper_test_cases.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

namespace vgdr::scenarios {
namespace {
namespace fs = std::filesystem;
namespace ph = particles::hopper;
using namespace hopper_cases;

// Short Beverloo check (the full table at D/d = 6, 8, 10: hopper_validation_slow_test.cpp): a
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

// Cones against Beverloo x Rose-Tanaka (phi_d = 45 deg). Documented (docs/hopper.md): DEM /
// (Beverloo x F) = 1.02 (45 deg, F = 1), 1.08 (60 deg), 1.26 (75 deg, mass flow); 5-9 s each.
TEST(HopperRoseTanaka, Cone45DegMatchesBeverloo) {
  const HopperScenario s = glass_cone(45.0);
  const HopperRunResult r = simulate_hopper(s);
  print_run("cone 45 deg", s, r);
  EXPECT_DOUBLE_EQ(r.beverloo_rate_kg_s, r.beverloo_flat_rate_kg_s);  // theta = 90 - phi_d: F = 1
  EXPECT_NEAR(r.stats.steady_rate_kg_s / r.beverloo_rate_kg_s, 1.0, 0.15);
}

TEST(HopperRoseTanaka, Cone60DegMatchesBeverlooTimesRoseTanaka) {
  const HopperScenario s = glass_cone(60.0);
  const HopperRunResult r = simulate_hopper(s);
  print_run("cone 60 deg", s, r);
  EXPECT_NEAR(r.beverloo_rate_kg_s / r.beverloo_flat_rate_kg_s, ph::rose_tanaka_factor(30.0), 1e-12);
  EXPECT_NEAR(r.stats.steady_rate_kg_s / r.beverloo_rate_kg_s, 1.0, 0.15);
  EXPECT_GT(r.stats.steady_rate_kg_s, 1.1 * r.beverloo_flat_rate_kg_s);  // faster than the flat-bottom law
}

TEST(HopperRoseTanaka, Cone75DegIsMassFlowAboveBeverlooTimesRoseTanaka) {
  const HopperScenario s = glass_cone(75.0);
  const HopperRunResult r = simulate_hopper(s);
  print_run("cone 75 deg", s, r);
  EXPECT_EQ(r.stats.regime, ph::HopperRegime::mass_flow);
  const double ratio = r.stats.steady_rate_kg_s / r.beverloo_rate_kg_s;
  EXPECT_GT(ratio, 1.1);  // the steep cone discharges faster than Rose-Tanaka predicts
  EXPECT_LT(ratio, 1.45);
}

}  // namespace
}  // namespace vgdr::scenarios
