// `vgdr bond-sweep`: the regime rule, and a two-run sweep of the tiny scenario end to end.
#include <gtest/gtest.h>

#include "cli_test_util.h"
#include "scenarios/bond_sweep.h"

namespace vgdr::scenarios {
namespace {
using vgdr::testing::read_json;
using vgdr::testing::run_vgdr;
using vgdr::testing::TempDir;

TEST(BondRegime, ClassifiesByMeanComAngleDrop) {
  EXPECT_EQ(bond_regime(0, 0.0), "continuous");
  EXPECT_EQ(bond_regime(12, 3.5), "continuous");  // many small slumps: still a flowing surface
  EXPECT_EQ(bond_regime(5, 10.0), "discrete avalanches");
  EXPECT_EQ(bond_regime(5, 44.9), "discrete avalanches");
  EXPECT_EQ(bond_regime(3, 45.0), "system-size avalanches");
  BondRegimeRule strict;
  strict.discrete_min_drop_deg = 2.0;
  EXPECT_EQ(bond_regime(5, 3.5, strict), "discrete avalanches");
}

TEST(BondSweepCli, TwoBondNumbersGiveTableFitAndPlots) {
  TempDir tmp;
  const std::string data = VGDR_TEST_DATA_DIR;
  const auto r = run_vgdr("bond-sweep " + data + "/tiny_gdr.toml --bond-numbers 0,20 --quiet --jobs 2 --out " +
                          (tmp / "bs").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(tmp / "bs" / "bond_sweep.json");
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0]["bond_number"].get<double>(), 0.0);
  EXPECT_EQ(j["runs"][1]["bond_number"].get<double>(), 20.0);
  for (const auto& run : j["runs"]) {
    EXPECT_GT(run["moment_of_inertia_sd_kg_m2"].get<double>(), 0.0);
    EXPECT_GT(run["rsd_percent"].get<double>(), 0.0);
  }
  // Two points: the straight line passes through both.
  EXPECT_NEAR(j["fit_inertia_sd_vs_K"]["r_squared"].get<double>(), 1.0, 1e-9);
  EXPECT_TRUE(std::filesystem::exists(tmp / "bs" / "bond_sweep.csv"));
  EXPECT_TRUE(std::filesystem::exists(tmp / "bs" / "bond_sweep.md"));
  EXPECT_TRUE(std::filesystem::exists(tmp / "bs" / "sd_inertia_vs_K.dat"));
}

TEST(BondSweepCli, BadBondNumberIsRefusedBeforeAnyRun) {
  TempDir tmp;
  const std::string data = VGDR_TEST_DATA_DIR;
  const auto r = run_vgdr("bond-sweep " + data + "/tiny_gdr.toml --bond-numbers 0,-5 --quiet --out " +
                          (tmp / "bs").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("-5"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(tmp / "bs"));
}

}  // namespace
}  // namespace vgdr::scenarios
