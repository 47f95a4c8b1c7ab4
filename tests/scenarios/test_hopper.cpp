// Hopper scenario: geometry helpers, Beverloo, the flow classification on constructed series, two
// short DEM discharges (cohesionless flows, strongly cohesive arches) and [hopper] validation.
#include "scenarios/hopper.h"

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
  for (std::size_t i = 0; i < mass.size(); ++i) s.push_back({0.01 * double(i), mass[i], wall, core, stagnant});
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
