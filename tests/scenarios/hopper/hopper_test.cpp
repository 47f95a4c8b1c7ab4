// Hopper scenario: geometry helpers, Beverloo, the flow classification on constructed series, two
// short DEM discharges (cohesionless flows, strongly cohesive arches) and [hopper] validation.
#include "scenarios/hopper/hopper.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

namespace vgdr::scenarios {
namespace {
namespace fs = std::filesystem;

TEST(HopperGeometry, ConeHeightAndWallDistance) {
  HopperSpec h;
  h.wall_angle_deg = 60.0;
  h.particle_diameter_m = 2e-3;
  h.orifice_over_d = 5.0;
  h.top_diameter_over_d = 15.0;
  // (D_top - D)/2 tan 60 = 5 d sqrt(3).
  EXPECT_NEAR(hopper_cone_height_m(h), 5.0 * 2e-3 * std::sqrt(3.0), 1e-15);
  // On the axis at height z the perpendicular distance is (R(z) - 0) sin a, R(z) = R0 + z / tan a.
  const double a = 60.0 * std::numbers::pi / 180.0, z = 4e-3, R0 = 5e-3;
  EXPECT_NEAR(hopper_wall_distance_m(h, 0.0, z), (R0 + z / std::tan(a)) * std::sin(a), 1e-15);
  // On the wall: zero; outside: negative.
  EXPECT_NEAR(hopper_wall_distance_m(h, R0 + z / std::tan(a), z), 0.0, 1e-15);
  EXPECT_LT(hopper_wall_distance_m(h, R0 + z / std::tan(a) + 1e-3, z), 0.0);
  // Above the cone (bin): R_top - rho.
  EXPECT_NEAR(hopper_wall_distance_m(h, 0.01, hopper_cone_height_m(h) + 1e-3), 0.015 - 0.01, 1e-15);
}

TEST(HopperGeometry, DischargedBelowTheRemovalPlaneOrBesideTheVessel) {
  HopperSpec h;
  h.wall_angle_deg = 45.0;
  h.particle_diameter_m = 3e-3;
  h.orifice_over_d = 6.0;
  h.top_diameter_over_d = 14.0;
  h.removal_depth_over_d = 4.0;
  const double d = 3e-3, R_top = 7.0 * d, hc = hopper_cone_height_m(h);  // hc = 4 d tan 45 = 12 mm
  // Below the removal plane (-4 d): discharged anywhere.
  EXPECT_TRUE(hopper_particle_discharged(h, 0.0, 0.0, -4.0 * d - 1e-6));
  EXPECT_FALSE(hopper_particle_discharged(h, 0.0, 0.0, -4.0 * d + 1e-6));  // still falling
  // Inside the vessel: never.
  EXPECT_FALSE(hopper_particle_discharged(h, 0.0, 0.0, 0.5 * hc));
  EXPECT_FALSE(hopper_particle_discharged(h, R_top - 0.5 * d, 0.0, hc + d));
  // Beside the vessel below the cone top (flung sideways under the cone): discharged.
  EXPECT_TRUE(hopper_particle_discharged(h, 0.0, R_top + 1e-4, 0.5 * hc));
  EXPECT_TRUE(hopper_particle_discharged(h, R_top, R_top, -d));
  // Beside the bin above the cone top is not a discharge (that would be a wall failure, left to the
  // engine's escape check).
  EXPECT_FALSE(hopper_particle_discharged(h, R_top + 1e-4, 0.0, hc + d));
  // Flat bottom: the vessel's widest section starts at z = 0.
  h.vessel = "flat_bottom";
  EXPECT_TRUE(hopper_particle_discharged(h, R_top + 1e-4, 0.0, -1e-4));
  EXPECT_FALSE(hopper_particle_discharged(h, R_top + 1e-4, 0.0, 1e-4));
}

TEST(HopperBeverloo, AnalyticValuesAndRoseTanaka) {
  // W = 0.58 * 1500 * sqrt(9.81) * (0.02 - 1.5*0.002)^2.5
  EXPECT_NEAR(beverloo_rate_kg_s(1500.0, 0.02, 0.002), 0.58 * 1500.0 * std::sqrt(9.81) * std::pow(0.017, 2.5), 1e-12);
  EXPECT_EQ(beverloo_rate_kg_s(1500.0, 0.002, 0.002), 0.0);  // D <= k d
  EXPECT_EQ(rose_tanaka_factor(60.0, 45.0), 1.0);             // theta >= 90 - phi_d: flat-bottom rate
  // theta = 30, phi_d = 45: (tan 30 * 1)^-0.35 = 3^(0.175)
  EXPECT_NEAR(rose_tanaka_factor(30.0, 45.0), std::pow(3.0, 0.175), 1e-12);
}

// Constructed time series: uniform sampling at 10 ms, mass M = 1 kg.
std::vector<FlowSample> series(const std::vector<double>& mass, double wall, double core, double stagnant) {
  std::vector<FlowSample> s;
  for (std::size_t i = 0; i < mass.size(); ++i) s.push_back({0.01 * double(i), mass[i], wall, core, stagnant, stagnant});
  return s;
}
std::vector<double> ramp(int n, double rate_kg_per_sample, double start = 0.0) {
  std::vector<double> m;
  for (int i = 0; i < n; ++i) m.push_back(std::min(1.0, start + rate_kg_per_sample * i));
  return m;
}

ClassificationRule rule() {
  ClassificationRule r;
  r.initial_mass_kg = 1.0;
  r.arch_window_s = 0.1;
  r.empty_fraction = 0.05;
  r.mass_flow_velocity_ratio = 0.3;  // stated: these series test the rule, not the default threshold
  r.mass_flow_max_stagnant_fraction = 0.1;
  return r;
}

TEST(HopperClassification, MassFlowWhenWallsMoveWithTheCore) {
  const auto st = classify_hopper_flow(series(ramp(60, 0.02), 0.05, 0.1, 0.02), rule());
  EXPECT_EQ(st.regime, HopperRegime::mass_flow);
  EXPECT_NEAR(st.steady_rate_kg_s, 2.0, 1e-9);  // 0.02 kg per 10 ms
  EXPECT_NEAR(st.wall_to_core_speed_ratio, 0.5, 1e-12);
  EXPECT_EQ(st.stoppages, 0);
  EXPECT_NEAR(st.discharged_fraction, 1.0, 1e-12);
}

TEST(HopperClassification, FunnelFlowWithStagnantWalls) {
  auto st = classify_hopper_flow(series(ramp(60, 0.02), 0.01, 0.1, 0.02), rule());  // ratio 0.1
  EXPECT_EQ(st.regime, HopperRegime::funnel_flow);
  st = classify_hopper_flow(series(ramp(60, 0.02), 0.05, 0.1, 0.4), rule());  // ratio ok, 40 % stagnant
  EXPECT_EQ(st.regime, HopperRegime::funnel_flow);
}

TEST(HopperClassification, IntermittentWhenFlowStopsAndRestarts) {
  std::vector<double> m = ramp(20, 0.02);                   // to 0.38 kg
  for (int i = 0; i < 15; ++i) m.push_back(m.back());      // 150 ms pause > 100 ms window
  const double base = m.back();
  for (int i = 1; i <= 40; ++i) m.push_back(std::min(1.0, base + 0.02 * i));
  const auto st = classify_hopper_flow(series(m, 0.05, 0.1, 0.0), rule());
  EXPECT_EQ(st.regime, HopperRegime::intermittent);
  EXPECT_EQ(st.stoppages, 1);
  EXPECT_EQ(st.restarts, 1);
  EXPECT_FALSE(st.arched_at_end);
}

TEST(HopperClassification, RestartThenFinalPauseIsStillIntermittent) {
  std::vector<double> m = ramp(10, 0.02);
  for (int i = 0; i < 15; ++i) m.push_back(m.back());
  for (int i = 1; i <= 10; ++i) m.push_back(m.back() + 0.02);
  for (int i = 0; i < 30; ++i) m.push_back(m.back());  // ends in a pause with ~60 % left
  const auto st = classify_hopper_flow(series(m, 0.05, 0.1, 0.0), rule());
  EXPECT_EQ(st.regime, HopperRegime::intermittent);
  EXPECT_EQ(st.stoppages, 2);
  EXPECT_EQ(st.restarts, 1);
  EXPECT_TRUE(st.arched_at_end);
}

TEST(HopperClassification, ShortPauseIsNotAStoppage) {
  std::vector<double> m = ramp(20, 0.02);
  for (int i = 0; i < 5; ++i) m.push_back(m.back());  // 50 ms < window
  const double base = m.back();
  for (int i = 1; i <= 40; ++i) m.push_back(std::min(1.0, base + 0.02 * i));
  EXPECT_EQ(classify_hopper_flow(series(m, 0.05, 0.1, 0.0), rule()).stoppages, 0);
}

TEST(HopperClassification, NoFlowWithoutDischargeOrWhenFlowStopsForGood) {
  auto st = classify_hopper_flow(series(std::vector<double>(30, 0.0), 0.0, 0.0, 1.0), rule());
  EXPECT_EQ(st.regime, HopperRegime::no_flow);
  EXPECT_TRUE(st.arched_at_end);
  EXPECT_LT(st.first_discharge_time_s, 0.0);
  std::vector<double> m = ramp(10, 0.02);                   // 0.18 kg out, then an arch
  for (int i = 0; i < 30; ++i) m.push_back(m.back());
  st = classify_hopper_flow(series(m, 0.05, 0.1, 0.0), rule());
  EXPECT_EQ(st.regime, HopperRegime::no_flow);
  EXPECT_NEAR(st.discharged_fraction, 0.18, 1e-12);
  // Emptied and then nothing more to discharge is not an arch.
  m = ramp(80, 0.02);
  st = classify_hopper_flow(series(m, 0.05, 0.1, 0.0), rule());
  EXPECT_FALSE(st.arched_at_end);
  EXPECT_EQ(st.regime, HopperRegime::mass_flow);
}

HopperScenario small_hopper(const std::string& preset, double orifice_over_d) {
  HopperScenario s;
  s.file = "test";
  s.material = load_material_preset(preset);
  s.hopper.wall_angle_deg = 60.0;
  s.hopper.particle_diameter_m = 3e-3;
  s.hopper.orifice_over_d = orifice_over_d;
  s.hopper.top_diameter_over_d = 11.0;
  s.hopper.bin_height_over_d = 4.0;
  s.hopper.discharge_time_s = 1.0;
  s.hopper.max_settle_time_s = 1.0;
  s.dem.threads = 1;
  return s;
}

TEST(HopperRun, CohesionlessBedDischargesAtDOverDSix) {
  const HopperScenario s = small_hopper("glass_beads", 6.0);
  const HopperRunResult r = simulate_hopper(s);
  ASSERT_GT(r.initial_particles, 200u);
  ASSERT_LT(r.initial_particles, 900u);
  EXPECT_NE(r.stats.regime, HopperRegime::no_flow);
  EXPECT_FALSE(r.stats.arched_at_end);
  EXPECT_GT(r.stats.discharged_fraction, 0.9);
  EXPECT_GT(r.stats.steady_rate_kg_s, 0.0);
  // Order of magnitude check against Beverloo (the validation proper is docs/hopper.md's command).
  EXPECT_GT(r.stats.steady_rate_kg_s, 0.3 * r.beverloo_rate_kg_s);
  EXPECT_LT(r.stats.steady_rate_kg_s, 3.0 * r.beverloo_rate_kg_s);
  std::printf("cohesionless: N = %zu, rate %.4g kg/s, Beverloo %.4g kg/s, regime %s, ratio %.3f, stagnant %.3f, "
              "settle %.3f s, wall %.2f s\n",
              r.initial_particles, r.stats.steady_rate_kg_s, r.beverloo_rate_kg_s, regime_code(r.stats.regime),
              r.stats.wall_to_core_speed_ratio, r.stats.stagnant_fraction, r.settle_time_s, r.wall_time_s);
}

TEST(HopperRun, StronglyCohesiveBedArchesAtSmallOrifice) {
  HopperScenario s = small_hopper("glass_beads", 4.0);
  s.material.dem.bond_number = 80.0;
  s.hopper.stall_stop_s = 0.2;
  s.hopper.arch_window_s = 0.15;
  const HopperRunResult r = simulate_hopper(s);
  EXPECT_EQ(r.stats.regime, HopperRegime::no_flow);
  EXPECT_TRUE(r.stats.arched_at_end);
  EXPECT_LT(r.stats.discharged_fraction, 0.2);
  std::printf("cohesive: N = %zu, discharged %.3f, settle %.3f s, wall %.2f s\n", r.initial_particles,
              r.stats.discharged_fraction, r.settle_time_s, r.wall_time_s);
}

// The former "hopper escape" (tests/data/hopper_cohesive_sideways_discharge.toml, K = 52, 45 deg,
// D/d = 6): a cohesive clump that had left through the orifice was flung sideways under the cone and
// out of the domain box at step 33,511, which stopped the run. It is discharged material.
TEST(HopperRun, FormerEscapeReproducerRunsToTheEndAndArches) {
  const HopperScenario s =
      load_hopper_scenario(fs::path(VGDR_SOURCE_DIR) / "tests/data/hopper_cohesive_sideways_discharge.toml");
  // The clump's flight is one chaotic trajectory: since the neighbour rows are ordered by gap (a
  // different force summation order) this bed arches before any clump leaves, so the run no longer
  // shows the sideways discharge itself; the rule is tested exactly in
  // HopperGeometry.DischargedBelowTheRemovalPlaneOrBesideTheVessel. What stays testable here: the
  // reproducer runs to its end (it used to stop with an escaped particle) and classifies the arch.
  HopperScenario short_run = s;
  short_run.hopper.discharge_time_s = 0.25;
  HopperRunResult r;
  ASSERT_NO_THROW(r = simulate_hopper(short_run));
  EXPECT_EQ(r.stats.regime, HopperRegime::no_flow);
  EXPECT_LT(r.stats.discharged_fraction, 0.05);
  // The arch forms before any clump leaves: nothing is removed beside the vessel in this run.
  EXPECT_EQ(r.discharged_sideways, 0u);
  std::printf("former escape: N = %zu, discharged %.4f, sideways %zu\n", r.initial_particles,
              r.stats.discharged_fraction, r.discharged_sideways);
}

fs::path write_scenario(const std::string& hopper_lines) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("vgdr-hopper-" + std::to_string(rd()));
  fs::create_directories(dir);
  const fs::path f = dir / "h.toml";
  std::ofstream(f) << "[hopper]\n" << hopper_lines << "\n[material]\npreset = \"glass_beads\"\n";
  return f;
}

void expect_rejected(const std::string& lines, const std::string& key) {
  const fs::path f = write_scenario(lines);
  try {
    (void)load_hopper_scenario(f);
    ADD_FAILURE() << "accepted: " << lines;
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("h.toml"), std::string::npos) << e.what();
  }
  fs::remove_all(f.parent_path());
}

TEST(HopperScenarioFile, BadValuesNameTheKey) {
  expect_rejected("wall_angle_deg = 95.0", "hopper.wall_angle_deg");
  expect_rejected("orifice_over_d = -1.0", "hopper.orifice_over_d");
  expect_rejected("orifice_over_d = 10.0\ntop_diameter_over_d = 11.0", "hopper.top_diameter_over_d");
  expect_rejected("vibration_amplitude_m = 1e-4", "hopper.vibration_frequency_Hz");
  expect_rejected("orifce_over_d = 6.0", "orifce_over_d");
}

TEST(HopperScenarioFile, ExampleScenarioLoads) {
  const HopperScenario s = load_hopper_scenario(fs::path(VGDR_SOURCE_DIR) / "scenarios" / "hopper_flow.toml");
  EXPECT_EQ(s.material.name, "glass_beads");
  EXPECT_DOUBLE_EQ(s.hopper.orifice_over_d, 6.0);
}

}  // namespace
}  // namespace vgdr::scenarios

namespace vgdr::scenarios {
namespace {

fs::path small_scenario_file(const fs::path& dir, const std::string& extra) {
  fs::create_directories(dir);
  const fs::path f = dir / "small.toml";
  std::ofstream(f) << "[hopper]\nwall_angle_deg = 60.0\nparticle_diameter_m = 3e-3\norifice_over_d = 6.0\n"
                      "top_diameter_over_d = 11.0\nbin_height_over_d = 4.0\ndischarge_time_s = 1.0\n"
                      "stall_stop_s = 0.2\n" << extra << "\n[material]\npreset = \"glass_beads\"\n[dem]\nthreads = 1\n";
  return f;
}

TEST(HopperCommand, RunHopperWritesTheResultsFolder) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("vgdr-hopper-run-" + std::to_string(rd()));
  const fs::path f = small_scenario_file(dir, "vtk_interval_s = 0.1");
  ASSERT_EQ(run_hopper(f, dir / "out", true), 0);
  std::ifstream csv(dir / "out" / "discharge.csv");
  std::string line;
  int rows = -1;
  double last_mass = 0.0;
  while (std::getline(csv, line)) {
    if (rows >= 0) last_mass = std::stod(line.substr(line.find(',') + 1));
    ++rows;
  }
  EXPECT_GT(rows, 10);
  std::ifstream js(dir / "out" / "summary.json");
  const std::string text((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"regime\""), std::string::npos);
  EXPECT_EQ(text.find("\"regime\": \"NF\""), std::string::npos) << text;
  EXPECT_GT(last_mass, 0.0);
  EXPECT_TRUE(fs::exists(dir / "out" / "vtk" / "particles_000000.vtk"));
  EXPECT_TRUE(fs::exists(dir / "out" / "discharge.dat"));
  EXPECT_TRUE(fs::exists(dir / "out" / "velocity_map.dat"));
  // A bad scenario is exit code 2 and leaves no folder.
  const fs::path bad = small_scenario_file(dir / "bad", "removal_depth_over_d = 0.5");
  EXPECT_EQ(run_hopper(bad, dir / "bad_out", true), 2);
  EXPECT_FALSE(fs::exists(dir / "bad_out"));
  fs::remove_all(dir);
}

TEST(HopperCommand, MatrixCohesionlessFlowsWhereCohesiveArches) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("vgdr-hopper-matrix-" + std::to_string(rd()));
  const fs::path f = small_scenario_file(dir, "max_particles = 250");
  // 0.5 in -> D/d = 4 (particle_diameters_per_inch = 8). Glass beads (K = 0) flow through it;
  // Avicel PH101 (its preset K, lattice fill) arches: the paper's trend of Table 4 at one hopper.
  ASSERT_EQ(run_hopper_matrix({"glass_beads", "avicel_ph101"}, {60.0}, {0.5}, f, dir / "m", true), 0);
  std::ifstream csv(dir / "m" / "regimes.csv");
  std::string header, r0, r1, extra;
  std::getline(csv, header);
  std::getline(csv, r0);
  std::getline(csv, r1);
  EXPECT_FALSE(std::getline(csv, extra));
  // Flow index column = the paper's measured index from the preset (glass beads: not measured, blank).
  const std::string fi = format_number(load_material_preset("avicel_ph101").paper_flow_index);
  ASSERT_LT(load_material_preset("glass_beads").paper_flow_index, 0.0);
  EXPECT_NE(r0.find("glass_beads,,60,0.5,4,"), std::string::npos) << r0;
  EXPECT_EQ(r0.find(",NF,"), std::string::npos) << r0;
  EXPECT_NE(r1.find("avicel_ph101," + fi + ",60,0.5,4,NF,"), std::string::npos) << r1;
  std::ifstream md(dir / "m" / "regimes.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("| avicel_ph101 | " + fi + " | NF |"), std::string::npos) << text;
  EXPECT_NE(text.find("| glass_beads |  | "), std::string::npos) << text;
  EXPECT_NE(text.find("Table 3"), std::string::npos) << text;
  EXPECT_NE(text.find("60 deg / 0.5 in"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(dir / "m" / "regimes.dat"));
  EXPECT_TRUE(fs::exists(dir / "m" / "run_0" / "summary.json"));
  std::printf("%s\n%s\n", r0.c_str(), r1.c_str());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vgdr::scenarios

namespace vgdr::scenarios {
namespace {

// Validation run of the example scenario against Beverloo x Rose-Tanaka (not part of the fast
// suite; run with --gtest_also_run_disabled_tests --gtest_filter='*ExampleBeverloo*').
TEST(HopperValidation, DISABLED_ExampleBeverloo) {
  HopperScenario s = load_hopper_scenario(fs::path(VGDR_SOURCE_DIR) / "scenarios" / "hopper_flow.toml");
  const HopperRunResult r = simulate_hopper(s, {}, false);
  std::printf("example: N = %zu, bulk density %.1f kg/m^3, steady rate %.4g kg/s, Beverloo x Rose-Tanaka %.4g kg/s "
              "(ratio %.3f), regime %s, wall/core %.3f, stagnant %.3f, wall time %.1f s\n",
              r.initial_particles, r.bulk_density_kg_m3, r.stats.steady_rate_kg_s, r.beverloo_rate_kg_s,
              r.stats.steady_rate_kg_s / r.beverloo_rate_kg_s, regime_code(r.stats.regime),
              r.stats.wall_to_core_speed_ratio, r.stats.stagnant_fraction, r.wall_time_s);
  EXPECT_GT(r.stats.steady_rate_kg_s, 0.0);
}

}  // namespace
}  // namespace vgdr::scenarios

namespace vgdr::scenarios {
namespace {

// Demonstration grid (not part of the fast suite): two materials x two angles x two orifices into
// $TMPDIR/vgdr-hopper-demo; run with --gtest_also_run_disabled_tests --gtest_filter='*DemoGrid*'.
TEST(HopperValidation, DISABLED_DemoGrid) {
  const fs::path dir = fs::temp_directory_path() / "vgdr-hopper-demo";
  const fs::path f = small_scenario_file(dir / "in", "");
  EXPECT_EQ(run_hopper_matrix({"glass_beads", "avicel_ph102"}, {35.0, 75.0}, {0.5, 0.75}, f, dir / "grid", false), 0);
}

}  // namespace
}  // namespace vgdr::scenarios

namespace vgdr::scenarios {
namespace {

// Exploration (not part of the fast suite): a cohesive bed that arches at rest, with the hopper
// vibrated. --gtest_also_run_disabled_tests --gtest_filter='*VibratedCohesive*'
TEST(HopperValidation, DISABLED_VibratedCohesive) {
  for (double amplitude_m : {0.0, 0.2e-3, 0.5e-3}) {
    HopperScenario s = small_hopper("avicel_ph102", 6.0);
    s.hopper.vibration_amplitude_m = amplitude_m;
    s.hopper.vibration_frequency_Hz = 50.0;
    s.hopper.discharge_time_s = 1.5;
    const HopperRunResult r = simulate_hopper(s);
    std::printf("vibrated avicel_ph102, A = %.2g m, 50 Hz: regime %s, discharged %.3f, stoppages %d, restarts %d\n",
                amplitude_m, regime_code(r.stats.regime), r.stats.discharged_fraction, r.stats.stoppages,
                r.stats.restarts);
  }
}

}  // namespace
}  // namespace vgdr::scenarios
