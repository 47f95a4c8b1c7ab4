// Hopper validation: the Jenike conical mass-flow boundary (formula limits and values), the
// flat-bottomed silo (geometry, [hopper] checks), a short Beverloo discharge at D/d = 6, and the
// mass-flow / funnel-flow pair of scenarios/hopper_mass_flow.toml and hopper_funnel_flow.toml.
// The material is stated inline (glass-bead-like spheres, K = 0) so that a recalibration of the
// presets does not change what these tests check. Longer validations are DISABLED_ tests, run as
// documented in docs/hopper.md.
#include "scenarios/hopper/hopper.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

namespace vgdr::scenarios {
namespace {
namespace fs = std::filesystem;

constexpr double kDeg = std::numbers::pi / 180.0;

// ---- Jenike --------------------------------------------------------------------------------------

TEST(HopperJenike, ConicalBoundaryFormulaValuesAndLimits) {
  // delta = 30 deg: (1 - 1/2) / (2 * 1/2) = 1/2, acos = 60 deg -> theta_c = 60 - phi_w exactly.
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(30.0, 10.0), 50.0, 1e-12);
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(30.0, 0.0), 60.0, 1e-12);
  // delta = asin(1/3): the acos argument is 1 -> theta_c = 90 - phi_w.
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(std::asin(1.0 / 3.0) / kDeg, 20.0), 70.0, 1e-6);
  // Hand-evaluated: delta = 40, phi_w = 20: sin 40 = 0.642788, arg = 0.277862, acos = 73.8674 deg,
  // theta_c = 90 - 36.9337 - 20 = 33.066; delta = 50, phi_w = 20: 29.392.
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(40.0, 20.0), 33.066, 1e-3);
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(50.0, 20.0), 29.392, 1e-3);
  // As delta -> 90 the argument -> 0, acos -> 90 deg: theta_c -> 45 - phi_w.
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(89.999, 5.0), 40.0, 1e-3);
  // Rougher walls make the boundary steeper (smaller theta_c), one degree per degree of phi_w.
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(45.0, 15.0) - jenike_conical_mass_flow_half_angle_deg(45.0, 25.0),
              10.0, 1e-12);
  EXPECT_THROW(jenike_conical_mass_flow_half_angle_deg(15.0, 10.0), std::invalid_argument);  // arg > 1
  EXPECT_THROW(jenike_conical_mass_flow_half_angle_deg(40.0, -1.0), std::invalid_argument);
  EXPECT_THROW(jenike_conical_mass_flow_half_angle_deg(40.0, 90.0), std::invalid_argument);
}

TEST(HopperJenike, ExpectationUsesTheSlidingWallFrictionAndTheHalfAngle) {
  HopperSpec h;
  h.wall_angle_deg = 75.0;  // half-angle 15 deg
  h.effective_friction_angle_deg = 30.0;
  particles::Material m;
  m.mu_s_pw = 0.1;
  m.mu_d_pw = 0.1;
  JenikeExpectation j = jenike_expectation(h, m);
  EXPECT_NEAR(j.wall_friction_angle_deg, std::atan(0.1) / kDeg, 1e-12);
  EXPECT_NEAR(j.mass_flow_half_angle_deg, 60.0 - std::atan(0.1) / kDeg, 1e-12);
  EXPECT_NEAR(j.half_angle_from_vertical_deg, 15.0, 1e-12);
  EXPECT_TRUE(j.mass_flow);
  h.wall_angle_deg = 35.0;  // half-angle 55 deg
  m.mu_s_pw = 0.8;
  m.mu_d_pw = 0.8;          // phi_w = 38.66 deg -> theta_c = 21.3 deg
  j = jenike_expectation(h, m);
  EXPECT_NEAR(j.mass_flow_half_angle_deg, 60.0 - std::atan(0.8) / kDeg, 1e-12);
  EXPECT_FALSE(j.mass_flow);
  h.vessel = "flat_bottom";
  h.bin_height_over_d = 10.0;
  m.mu_d_pw = 0.0;
  j = jenike_expectation(h, m);
  EXPECT_NEAR(j.half_angle_from_vertical_deg, 90.0, 1e-12);
  EXPECT_FALSE(j.mass_flow);
}

// ---- Flat-bottomed silo geometry and checks -------------------------------------------------------

TEST(HopperFlatBottom, GeometryHelpers) {
  HopperSpec h;
  h.vessel = "flat_bottom";
  h.particle_diameter_m = 3e-3;
  h.orifice_over_d = 6.0;
  h.top_diameter_over_d = 17.0;
  h.bin_height_over_d = 20.0;
  EXPECT_NO_THROW(validate(h));
  EXPECT_TRUE(is_flat_bottom(h));
  EXPECT_EQ(hopper_cone_height_m(h), 0.0);
  EXPECT_EQ(hopper_half_angle_from_vertical_deg(h), 90.0);
  // Corner section: (R_top - R0) = 5.5 d.
  EXPECT_NEAR(hopper_measurement_section_top_m(h), 5.5 * 3e-3, 1e-15);
  // Side-wall distance is R_top - rho at every height above the bottom.
  EXPECT_NEAR(hopper_wall_distance_m(h, 0.01, 1e-3), 0.0255 - 0.01, 1e-15);
  EXPECT_EQ(rose_tanaka_factor(hopper_half_angle_from_vertical_deg(h)), 1.0);
  h.bin_height_over_d = 0.0;  // a flat bottom needs a bin
  try {
    validate(h);
    ADD_FAILURE() << "accepted a flat bottom without a bin";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hopper.bin_height_over_d = 0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("flat_bottom"), std::string::npos) << e.what();
  }
  h.vessel = "pyramid";
  EXPECT_THROW(validate(h), std::invalid_argument);
}

fs::path scenario_file(const std::string& body) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("vgdr-hopper-val-" + std::to_string(rd()));
  fs::create_directories(dir);
  const fs::path f = dir / "h.toml";
  std::ofstream(f) << body;
  return f;
}

TEST(HopperFlatBottom, ScenarioKeysAreCheckedAndNamed) {
  fs::path f = scenario_file("[hopper]\nvessel = \"flat_bottom\"\nbin_height_over_d = 0.0\n[material]\npreset = \"glass_beads\"\n");
  try {
    (void)load_hopper_scenario(f);
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("hopper.bin_height_over_d"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("h.toml"), std::string::npos) << e.what();
  }
  fs::remove_all(f.parent_path());
  f = scenario_file("[hopper]\nvessel = \"silo\"\n[material]\npreset = \"glass_beads\"\n");
  try {
    (void)load_hopper_scenario(f);
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("vessel"), std::string::npos) << e.what();
  }
  fs::remove_all(f.parent_path());
}

// ---- DEM runs ------------------------------------------------------------------------------------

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
              r.stats.steady_rate_kg_s / r.beverloo_rate_kg_s, regime_code(r.stats.regime), r.stats.wall_to_core_speed_ratio,
              r.stats.stagnant_fraction, r.stats.discharged_fraction, r.samples.back().time_s, r.wall_time_s);
}

// Short Beverloo check (the full table at D/d = 6, 8, 10 is DISABLED_BeverlooFlatBottomTable): a
// flat-bottomed silo 2.5 D + 2 d = 17 d wide, random fill settling ~9 d deep, 0.5 s of discharge.
// Steady rate = least-squares slope of m(t) between 20 % and 80 % of the discharged mass;
// Beverloo with C = 0.58, k = 1.5 and the interior bulk density of the settled fill.
TEST(HopperBeverloo, FlatBottomSiloAtDOverDSixWithinFifteenPercent) {
  HopperScenario s = silo(6.0, 18.0, 0.5);
  s.hopper.fill = "random";
  const HopperRunResult r = simulate_hopper(s);
  print_run("beverloo-short", s, r);
  EXPECT_EQ(r.stats.regime, HopperRegime::funnel_flow);  // a flat bottom keeps corner stagnant zones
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
  EXPECT_EQ(a.stats.regime, HopperRegime::mass_flow);
  EXPECT_GT(a.stats.wall_to_core_speed_ratio, 0.7);
  EXPECT_LT(a.stats.stagnant_fraction, 0.05);

  HopperScenario ff = load_hopper_scenario(dir / "hopper_funnel_flow.toml");
  ASSERT_DOUBLE_EQ(ff.material.dem.mu_d_pw, 0.8);
  ASSERT_DOUBLE_EQ(ff.material.dem.bond_number, 0.0);
  ff.hopper.discharge_time_s = 0.35;
  const HopperRunResult b = simulate_hopper(ff);
  print_run("funnel-flow", ff, b);
  EXPECT_FALSE(b.jenike.mass_flow);
  EXPECT_EQ(b.stats.regime, HopperRegime::funnel_flow);
  EXPECT_LT(b.stats.wall_to_core_speed_ratio, 0.4);
  EXPECT_FALSE(b.stats.arched_at_end);
}

// Documented validation (docs/hopper.md): Beverloo at D/d = 6, 8, 10 from a flat-bottomed silo
// 2.5 D + 2 d wide. --gtest_also_run_disabled_tests --gtest_filter='*BeverlooFlatBottomTable*'
TEST(HopperValidation, DISABLED_BeverlooFlatBottomTable) {
  const double bins[] = {23.0, 26.0, 28.0}, times[] = {0.8, 0.8, 0.6};
  int i = 0;
  for (double dd : {6.0, 8.0, 10.0}) {
    HopperScenario s = silo(dd, bins[i], times[i]);
    s.hopper.fill = "random";
    const HopperRunResult r = simulate_hopper(s);
    print_run("beverloo", s, r);
    EXPECT_NEAR(r.stats.steady_rate_kg_s / r.beverloo_rate_kg_s, 1.0, 0.15);
    ++i;
  }
}

// Documented comparison (docs/hopper.md): cones of 45, 60, 75 deg against Beverloo x Rose-Tanaka.
// --gtest_also_run_disabled_tests --gtest_filter='*ConeRoseTanakaTable*'
TEST(HopperValidation, DISABLED_ConeRoseTanakaTable) {
  for (double angle : {45.0, 60.0, 75.0}) {
    HopperScenario s;
    s.file = "cone";
    s.material = glass_spheres(0.3, 0.25);
    s.hopper.wall_angle_deg = angle;
    s.hopper.particle_diameter_m = 3e-3;
    s.hopper.orifice_over_d = 6.0;
    s.hopper.top_diameter_over_d = 14.0;
    s.hopper.bin_height_over_d = 12.0;
    s.hopper.fill = "random";
    s.hopper.discharge_time_s = 0.8;
    s.dem.timestep_s = 2e-5;
    s.dem.threads = 1;
    const HopperRunResult r = simulate_hopper(s);
    print_run("cone", s, r);
    std::printf("cone %g deg: Rose-Tanaka factor %.3f, rate / plain Beverloo %.3f\n", angle,
                rose_tanaka_factor(hopper_half_angle_from_vertical_deg(s.hopper)),
                r.stats.steady_rate_kg_s / r.beverloo_flat_rate_kg_s);
  }
}

}  // namespace
}  // namespace vgdr::scenarios
