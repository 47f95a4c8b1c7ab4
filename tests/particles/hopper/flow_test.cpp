// The flow-regime classifier on constructed discharge records (mass flow, funnel flow, intermittent
// flow, no flow; stoppages and restarts), and the flow sample / speed map / fill densities on
// hand-placed particles.
#include "particles/hopper/flow.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace vgdr::particles::hopper {
namespace {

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

HopperGeometry test_cone() {
  VesselInDiameters v;
  v.wall_angle_from_horizontal_deg = 60.0;
  v.particle_diameter_m = 1e-3;
  v.orifice_over_d = 4.0;
  v.top_diameter_over_d = 10.0;
  v.bin_height_over_d = 5.0;
  return HopperGeometry(v);
}

TEST(HopperFlowSample, WallCoreAndStagnantParticles) {
  const HopperGeometry g = test_cone();  // R0 = 2 mm, R_top = 5 mm, cone height 3 sqrt(3) mm
  ParticleState p;
  const double z = 2.5e-3;
  const double R = radius_at_m(g, z);
  p.add({0.0, 0.0, z}, 0.5e-3, 1000.0, {0.0, 0.0, -0.2});       // core, moving
  p.add({R - 0.5e-3, 0.0, z}, 0.5e-3, 1000.0, {0.0, 0.0, -0.05});  // at the wall
  p.add({0.0, 0.0, 8e-3}, 0.5e-3, 1000.0);                       // in the bin, at rest: stagnant
  p.add({0.0, 0.0, -1e-3}, 0.5e-3, 1000.0, {0.0, 0.0, -1.0});    // below the orifice: not counted
  const FlowSample s = measure_flow_sample(g, p, 0.5, 0.1, 0.01);
  EXPECT_EQ(s.time_s, 0.5);
  EXPECT_EQ(s.discharged_mass_kg, 0.1);
  EXPECT_NEAR(s.core_mean_speed_m_s, 0.2, 1e-15);
  EXPECT_NEAR(s.wall_mean_speed_m_s, 0.05, 1e-15);
  EXPECT_NEAR(s.stagnant_fraction, 1.0 / 3.0, 1e-15);
  EXPECT_EQ(s.section_stagnant_fraction, 0.0);  // the bin particle is above the section
  SpeedMap map = make_speed_map(g);
  EXPECT_EQ(map.nr, static_cast<int>(std::ceil(g.top_radius_m() / 1e-3)));
  EXPECT_EQ(map.nz, static_cast<int>(std::ceil(g.vessel_top_m() / 1e-3)));
  accumulate_speeds(map, p);
  accumulate_speeds(map, p);
  const std::vector<double> mean = mean_speeds(map);
  EXPECT_NEAR(mean[static_cast<std::size_t>(2 * map.nr)], 0.2, 1e-15);  // iz = 2, ir = 0
  EXPECT_TRUE(std::isnan(mean[0]));
}

TEST(HopperFillDensities, BulkDensityIsMassOverTheVolumeBelowTheFillHeight) {
  const HopperGeometry g = test_cone();
  ParticleState p;
  p.add({0.0, 0.0, 6e-3}, 0.5e-3, 1000.0);
  p.add({1e-3, 0.0, 7.5e-3}, 0.5e-3, 1000.0);
  const FillDensities f = fill_densities(g, p, 2e-6);
  EXPECT_DOUBLE_EQ(f.fill_height_m, 8e-3);
  EXPECT_NEAR(f.bulk_density_kg_m3, 2e-6 / volume_below_m3(g, 8e-3), 1e-9);
  // No particle lies 3 d below the top and 2 d from the walls: the interior falls back to the bulk.
  EXPECT_EQ(f.interior_bulk_density_kg_m3, f.bulk_density_kg_m3);
}

}  // namespace
}  // namespace vgdr::particles::hopper
