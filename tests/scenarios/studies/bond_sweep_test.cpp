// `vgdr bond-sweep`: the regime rule, a three-run sweep of the tiny scenario end to end, and the
// refusals before any run.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "tests/scenarios/cli_test_util.h"
#include "scenarios/studies/bond_sweep.h"

namespace vgdr::scenarios {
namespace {
using vgdr::testing::read_json;
using vgdr::testing::read_text;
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

// Least-squares line through (x, y) and its R^2, computed here independently of dsp::linear_fit.
struct TestFit {
  double slope = 0.0, intercept = 0.0, r_squared = 0.0;
};
TestFit least_squares(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  TestFit f;
  f.slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  f.intercept = (sy - f.slope * sx) / n;
  double ss_res = 0.0, ss_tot = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double e = y[i] - (f.slope * x[i] + f.intercept);
    ss_res += e * e;
    ss_tot += (y[i] - sy / n) * (y[i] - sy / n);
  }
  f.r_squared = 1.0 - ss_res / ss_tot;
  return f;
}

// The lines of `text` that start with `prefix`.
std::vector<std::string> lines_starting_with(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) == 0) out.push_back(line);
  }
  return out;
}

TEST(BondSweepCli, ThreeBondNumbersGiveTableFitAndPlots) {
  TempDir tmp;
  const std::string data = VGDR_TEST_DATA_DIR;
  const auto r = run_vgdr("bond-sweep " + data + "/tiny_gdr.toml --bond-numbers 0,10,20 --quiet --jobs 2 --out " +
                          (tmp / "bs").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(tmp / "bs" / "bond_sweep.json");
  ASSERT_EQ(j["runs"].size(), 3u);
  std::vector<double> K, sd_I, rsd;
  for (const auto& run : j["runs"]) {
    K.push_back(run["bond_number"].get<double>());
    sd_I.push_back(run["moment_of_inertia_sd_kg_m2"].get<double>());
    rsd.push_back(run["rsd_percent"].get<double>());
    EXPECT_GT(sd_I.back(), 0.0);
    EXPECT_GT(rsd.back(), 0.0);
  }
  EXPECT_EQ(K, (std::vector<double>{0.0, 10.0, 20.0}));

  // The fits are the least-squares lines through the three (K, value) points of the json.
  const TestFit expect_I = least_squares(K, sd_I), expect_rsd = least_squares(K, rsd);
  const auto& fit_I = j["fit_inertia_sd_vs_K"];
  const auto& fit_rsd = j["fit_rsd_vs_K"];
  ASSERT_TRUE(fit_I["slope_kg_m2"].is_number()) << fit_I.dump();
  const double slope_I = fit_I["slope_kg_m2"].get<double>();
  EXPECT_TRUE(std::isfinite(slope_I));
  EXPECT_EQ(slope_I > 0.0, expect_I.slope > 0.0);
  EXPECT_NEAR(slope_I, expect_I.slope, 1e-9 * std::abs(expect_I.slope) + 1e-300);
  EXPECT_NEAR(fit_I["intercept_kg_m2"].get<double>(), expect_I.intercept,
              1e-9 * std::abs(expect_I.intercept) + 1e-300);
  EXPECT_NEAR(fit_I["r_squared"].get<double>(), expect_I.r_squared, 1e-9);
  EXPECT_NEAR(fit_rsd["slope_percent"].get<double>(), expect_rsd.slope, 1e-9 * std::abs(expect_rsd.slope) + 1e-300);
  EXPECT_NEAR(fit_rsd["r_squared"].get<double>(), expect_rsd.r_squared, 1e-9);
  for (double r2 : {fit_I["r_squared"].get<double>(), fit_rsd["r_squared"].get<double>()}) {
    EXPECT_GE(r2, 0.0);
    EXPECT_LE(r2, 1.0);
  }

  // The csv and md tables hold the same three runs.
  const std::vector<std::string> csv = lines_starting_with(read_text(tmp / "bs" / "bond_sweep.csv"), "");
  ASSERT_EQ(csv.size(), 4u) << "header + 3 rows";
  EXPECT_EQ(csv[0].rfind("bond_number,bond_number_used,rsd_percent,", 0), 0u) << csv[0];
  for (std::size_t i = 0; i < 3; ++i) {
    std::vector<double> fields;
    std::istringstream row(csv[i + 1]);
    for (std::string f; std::getline(row, f, ',');) fields.push_back(std::stod(f));
    ASSERT_EQ(fields.size(), 11u) << csv[i + 1];
    EXPECT_DOUBLE_EQ(fields[0], K[i]);
    EXPECT_DOUBLE_EQ(fields[2], rsd[i]);
    EXPECT_DOUBLE_EQ(fields[8], sd_I[i]);
  }
  const std::string md = read_text(tmp / "bs" / "bond_sweep.md");
  const std::vector<std::string> md_rows = lines_starting_with(md, "| ");
  ASSERT_EQ(md_rows.size(), 4u) << "header + 3 rows\n" << md;
  EXPECT_EQ(md_rows[1].rfind("| 0 |", 0), 0u) << md_rows[1];
  EXPECT_EQ(md_rows[2].rfind("| 10 |", 0), 0u) << md_rows[2];
  EXPECT_EQ(md_rows[3].rfind("| 20 |", 0), 0u) << md_rows[3];
  char r2_text[32];
  std::snprintf(r2_text, sizeof r2_text, "R^2 = %.3f.", fit_I["r_squared"].get<double>());
  EXPECT_NE(md.find("SD(I) vs K: slope "), std::string::npos) << md;
  EXPECT_NE(md.find(r2_text), std::string::npos) << r2_text << "\n" << md;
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

TEST(BondSweepCli, RunsThatWouldShareAFolderAndNegativeJobsAreRefusedBeforeAnyRun) {
  const std::string data = VGDR_TEST_DATA_DIR;
  const std::pair<std::string, std::string> cases[] = {
      {"--bond-numbers 0,6,6", "--bond-numbers 6 is given more than once"},
      // The folder tag is K%05.1f: 6 and 6.04 would both be K006.0.
      {"--bond-numbers 0,6,6.04", "--bond-numbers: 6 and 6.04 both give the run folder tag \"K006.0\""},
      {"--bond-numbers 0,6 --jobs -2", "--jobs"},
  };
  for (const auto& [flags, expected] : cases) {
    TempDir tmp;
    const auto r =
        run_vgdr("bond-sweep " + data + "/tiny_gdr.toml " + flags + " --quiet --out " + (tmp / "bs").string());
    EXPECT_NE(r.exit_code, 0) << flags;
    EXPECT_NE(r.output.find(expected), std::string::npos) << flags << "\n" << r.output;
    EXPECT_TRUE(std::filesystem::is_empty(tmp.path())) << flags << ": nothing is written";
  }
}

}  // namespace
}  // namespace vgdr::scenarios
