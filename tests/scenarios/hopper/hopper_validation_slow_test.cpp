// The Beverloo validation table (label `slow`: 20 / 50 / 80 s on one core): flat-bottomed silos
// 2.5 D + 2 d wide (17, 22, 27 d) at D/d = 6, 8, 10, random fill, the bins and discharge windows of
// docs/hopper.md "Beverloo validation": the steady rate within 15 % of Beverloo (C = 0.58, k = 1.5,
// interior bulk density). Documented 2026-12-14: DEM / Beverloo 0.916, 0.887, 0.893.
// Run: ctest --test-dir build -L slow -R HopperBeverlooTable (or build/tests/vgdr_scenarios_slow_tests).
#include <gtest/gtest.h>

#include "scenarios/hopper/hopper.h"
#include "tests/scenarios/hopper/hopper_test_cases.h"

namespace vgdr::scenarios {
namespace {
using namespace hopper_cases;

double silo_rate_over_beverloo(double orifice_over_d, double bin_height_over_d, double discharge_time_s) {
  HopperScenario s = silo(orifice_over_d, bin_height_over_d, discharge_time_s);
  s.hopper.fill = "random";
  const HopperRunResult r = simulate_hopper(s);
  print_run("beverloo", s, r);
  EXPECT_DOUBLE_EQ(r.beverloo_rate_kg_s, r.beverloo_flat_rate_kg_s);  // no Rose-Tanaka factor for a flat bottom
  return r.stats.steady_rate_kg_s / r.beverloo_rate_kg_s;
}

TEST(HopperBeverlooTable, FlatBottomSiloDOverDSix) { EXPECT_NEAR(silo_rate_over_beverloo(6.0, 23.0, 0.8), 1.0, 0.15); }
TEST(HopperBeverlooTable, FlatBottomSiloDOverDEight) { EXPECT_NEAR(silo_rate_over_beverloo(8.0, 26.0, 0.8), 1.0, 0.15); }
TEST(HopperBeverlooTable, FlatBottomSiloDOverDTen) { EXPECT_NEAR(silo_rate_over_beverloo(10.0, 28.0, 0.6), 1.0, 0.15); }

}  // namespace
}  // namespace vgdr::scenarios
