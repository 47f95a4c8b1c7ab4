// hopper-matrix with several seeds per cell: the aggregation (regime counts, majority and its tie
// rule, mean +- sample SD, the cell label; scenarios/hopper/hopper_cells.h) on constructed runs, and a short
// end-to-end `vgdr hopper-matrix --seeds 2` on a tiny grid.
#include "scenarios/hopper/hopper_cells.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::scenarios {
namespace {
namespace fs = std::filesystem;

constexpr HopperRegime MF = HopperRegime::mass_flow, FF = HopperRegime::funnel_flow, IF = HopperRegime::intermittent,
                       NF = HopperRegime::no_flow;

HopperSeedRun run(HopperRegime r, double fraction = 0.0, double rate = 0.0) { return {true, r, fraction, rate}; }
HopperSeedRun failed() { return {false, NF, 0.0, 0.0}; }

TEST(HopperCells, CountsMajorityAndMeanSdOverSeeds) {
  const HopperCellSummary c = summarize_hopper_cell({run(NF, 0.1, 0.0), run(FF, 0.9, 0.06), run(NF, 0.2, 0.0)});
  EXPECT_EQ(c.runs, 3);
  EXPECT_EQ(c.errors, 0);
  EXPECT_EQ(c.counts[static_cast<int>(NF)], 2);
  EXPECT_EQ(c.counts[static_cast<int>(FF)], 1);
  EXPECT_EQ(c.counts[static_cast<int>(MF)] + c.counts[static_cast<int>(IF)], 0);
  ASSERT_TRUE(c.majority.has_value());
  EXPECT_EQ(*c.majority, NF);
  EXPECT_FALSE(c.tie);
  EXPECT_NEAR(c.flowed_fraction, 1.0 / 3.0, 1e-15);
  // Mean 0.4, sample SD sqrt(((0.3)^2 + (0.5)^2 + (0.2)^2) / 2) = sqrt(0.19).
  EXPECT_NEAR(c.discharged_fraction_mean, 0.4, 1e-15);
  EXPECT_NEAR(c.discharged_fraction_sd, std::sqrt(0.19), 1e-15);
  EXPECT_NEAR(c.steady_rate_mean_kg_s, 0.02, 1e-15);
  EXPECT_NEAR(c.steady_rate_sd_kg_s, std::sqrt((2 * 0.02 * 0.02 + 0.04 * 0.04) / 2.0), 1e-15);
  EXPECT_EQ(hopper_cell_label(c), "NF 2/3 (FF 1/3)");
  EXPECT_EQ(hopper_cell_label(summarize_hopper_cell({run(NF), run(NF), run(NF)})), "NF 3/3");
  EXPECT_EQ(hopper_cell_label(summarize_hopper_cell({run(FF), run(NF), run(FF)})), "FF 2/3 (NF 1/3)");
}

TEST(HopperCells, TiesGoToTheLessFlowingRegime) {
  // Rule: NF > IF > FF > MF.
  EXPECT_GT(hopper_tie_rank(NF), hopper_tie_rank(IF));
  EXPECT_GT(hopper_tie_rank(IF), hopper_tie_rank(FF));
  EXPECT_GT(hopper_tie_rank(FF), hopper_tie_rank(MF));
  HopperCellSummary c = summarize_hopper_cell({run(FF), run(NF)});
  EXPECT_EQ(*c.majority, NF);
  EXPECT_TRUE(c.tie);
  EXPECT_EQ(hopper_cell_label(c), "NF 1/2 (FF 1/2)");
  c = summarize_hopper_cell({run(MF), run(FF)});
  EXPECT_EQ(*c.majority, FF);
  EXPECT_EQ(hopper_cell_label(c), "FF 1/2 (MF 1/2)");
  c = summarize_hopper_cell({run(MF), run(IF), run(FF)});
  EXPECT_EQ(*c.majority, IF);
  EXPECT_EQ(hopper_cell_label(c), "IF 1/3 (FF 1/3, MF 1/3)");
  // The order of the runs does not matter.
  EXPECT_EQ(hopper_cell_label(summarize_hopper_cell({run(FF), run(IF), run(MF)})), "IF 1/3 (FF 1/3, MF 1/3)");
  // A clear majority is not a tie, whatever the ranks.
  c = summarize_hopper_cell({run(MF), run(MF), run(NF)});
  EXPECT_EQ(*c.majority, MF);
  EXPECT_FALSE(c.tie);
  EXPECT_EQ(hopper_cell_label(c), "MF 2/3 (NF 1/3)");
  // Others sorted by count, then by the tie rule.
  EXPECT_EQ(hopper_cell_label(summarize_hopper_cell({run(MF), run(FF), run(FF), run(FF), run(NF), run(MF)})),
            "FF 3/6 (MF 2/6, NF 1/6)");
  EXPECT_EQ(hopper_cell_label(summarize_hopper_cell({run(MF), run(FF), run(FF), run(NF), run(NF), run(MF)})),
            "NF 2/6 (FF 2/6, MF 2/6)");
  bool tie = true;
  EXPECT_FALSE(hopper_majority_regime({0, 0, 0, 0}, &tie).has_value());
  EXPECT_FALSE(tie);
}

TEST(HopperCells, OneSeedIsTheSingleSeedCell) {
  for (HopperRegime r : {MF, FF, IF, NF}) {
    const HopperCellSummary c = summarize_hopper_cell({run(r, 0.7, 0.05)});
    EXPECT_EQ(hopper_cell_label(c), regime_code(r));  // exactly what the single-seed matrix wrote
    EXPECT_EQ(*c.majority, r);
    EXPECT_FALSE(c.tie);
    EXPECT_DOUBLE_EQ(c.discharged_fraction_mean, 0.7);
    EXPECT_DOUBLE_EQ(c.steady_rate_mean_kg_s, 0.05);
    EXPECT_TRUE(std::isnan(c.discharged_fraction_sd));
    EXPECT_TRUE(std::isnan(c.steady_rate_sd_kg_s));
  }
  EXPECT_EQ(hopper_cell_label(summarize_hopper_cell({failed()})), "ERR");
}

TEST(HopperCells, FailedRunsAreCountedApartAndLeftOutOfTheMeans) {
  HopperCellSummary c = summarize_hopper_cell({failed(), run(NF, 0.1), run(NF, 0.3)});
  EXPECT_EQ(c.errors, 1);
  EXPECT_EQ(*c.majority, NF);
  EXPECT_NEAR(c.discharged_fraction_mean, 0.2, 1e-15);
  EXPECT_DOUBLE_EQ(c.flowed_fraction, 0.0);
  EXPECT_EQ(hopper_cell_label(c), "NF 2/3 (ERR 1/3)");
  c = summarize_hopper_cell({failed(), failed()});
  EXPECT_FALSE(c.majority.has_value());
  EXPECT_EQ(hopper_cell_label(c), "ERR 2/2");
}

}  // namespace
}  // namespace vgdr::scenarios

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> lines_of(const fs::path& f) {
  std::ifstream in(f);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
std::string text_of(const fs::path& f) {
  std::ifstream in(f);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
// The columns after the first (run index): seed and the run's results.
std::string after_run_index(const std::string& row) { return row.substr(row.find(',') + 1); }
// Column k (0-based) of a CSV row without quoted commas.
std::string column(const std::string& row, int k) {
  std::istringstream in(row);
  std::string cell;
  for (int i = 0; i <= k; ++i) std::getline(in, cell, ',');
  return cell;
}

// Tiny grid (one glass-bead cell, 150 particles): --seeds 2 runs seeds 1 and 2 of the cell; the
// seed-1 run is the single-seed matrix's run, bit for bit.
TEST(HopperMatrixSeeds, TwoSeedsPerCellEndToEnd) {
  TempDir tmp;
  write_text(tmp / "small.toml",
             "[hopper]\nwall_angle_deg = 60.0\nparticle_diameter_m = 3e-3\norifice_over_d = 6.0\n"
             "top_diameter_over_d = 11.0\nbin_height_over_d = 4.0\ndischarge_time_s = 0.6\nstall_stop_s = 0.2\n"
             "max_particles = 150\nseed = 1\n[material]\npreset = \"glass_beads\"\n[dem]\nthreads = 1\n");
  const std::string common = "hopper-matrix --materials glass_beads --angles 60 --orifices-in 0.75 --quiet --scenario " +
                             (tmp / "small.toml").string();
  const auto two = run_vgdr(common + " --seeds 2 --out " + (tmp / "two").string());
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const auto rows = lines_of(tmp / "two" / "regimes.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].rfind("run,seed,material,", 0), 0u) << rows[0];
  EXPECT_EQ(rows[1].rfind("0,1,glass_beads,,60,0.75,6,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[2].rfind("1,2,glass_beads,,60,0.75,6,", 0), 0u) << rows[2];
  EXPECT_TRUE(fs::exists(tmp / "two" / "run_0" / "summary.json"));
  EXPECT_TRUE(fs::exists(tmp / "two" / "run_1" / "summary.json"));
  const auto cells = lines_of(tmp / "two" / "cells.csv");
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_NE(cells[1].find("glass_beads,,60,0.75,6,2,1,"), std::string::npos) << cells[1];
  // Both seeds flowed (cohesionless, D = 6 d): label "<regime> k/2 ...", flowed fraction 1.
  const std::string md = text_of(tmp / "two" / "regimes.md");
  EXPECT_NE(md.find("ran 2 seeds (hopper.seed = 1 .. 2)"), std::string::npos) << md;
  EXPECT_NE(md.find("less-flowing regime (NF > IF > FF > MF)"), std::string::npos) << md;
  EXPECT_NE(md.find("/2"), std::string::npos) << md;
  EXPECT_NE(column(cells[1], 7), "NF") << cells[1];  // the majority flowed
  const std::string label = column(cells[1], 9);  // "\"XX 2/2\"" (both seeds alike) or a split
  EXPECT_NE(md.find("| glass_beads |  | " + label.substr(1, label.size() - 2) + " |"), std::string::npos) << md;
  EXPECT_NE(md.find("mean ± sample SD"), std::string::npos) << md;
  EXPECT_NE(md.find(" ± "), md.rfind(" ± ")) << md;  // the table has mean ± SD entries
  EXPECT_EQ(column(cells[0], 15), "flowed_fraction");
  EXPECT_EQ(column(cells[1], 15), "1");
  EXPECT_EQ(column(cells[0], 5), "seeds");
  EXPECT_EQ(column(cells[1], 5), "2");
  EXPECT_TRUE(fs::exists(tmp / "two" / "regimes.dat"));
  const std::string dat = text_of(tmp / "two" / "regimes.dat");
  // The map: the majority's seed count under its code (the "k/2" of the label).
  const std::string count = label.substr(label.find(' ') + 1, 3);
  EXPECT_NE(dat.find('"' + count + '"'), std::string::npos) << label << "\n" << dat;

  // One seed: the same first run, and the single-seed markdown cell (the bare code).
  const auto one = run_vgdr(common + " --out " + (tmp / "one").string());
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const auto rows1 = lines_of(tmp / "one" / "regimes.csv");
  ASSERT_EQ(rows1.size(), 2u);
  EXPECT_EQ(after_run_index(rows1[1]), after_run_index(rows[1]));
  const auto cells1 = lines_of(tmp / "one" / "cells.csv");
  ASSERT_EQ(cells1.size(), 2u);
  ASSERT_EQ(column(rows1[0], 7), "regime");
  const std::string code = column(rows1[1], 7);
  EXPECT_EQ(column(cells1[1], 9), std::string("\"").append(code).append("\""));  // the bare code
  const std::string md1 = text_of(tmp / "one" / "regimes.md");
  EXPECT_NE(md1.find("| glass_beads |  | " + code + " |\n"), std::string::npos) << md1;
  EXPECT_EQ(md1.find("seeds"), std::string::npos) << md1;
  EXPECT_EQ(md1.find(" ± "), std::string::npos) << md1;
}

TEST(HopperMatrixSeeds, SeedsOutsideOneToHundredAreRejectedAtTheCommandLine) {
  TempDir tmp;
  for (const char* bad : {"0", "101", "-3", "two"}) {
    const auto r = run_vgdr(std::string("hopper-matrix --materials glass_beads --angles 60 --orifices-in 0.75 --quiet "
                                        "--seeds ") + bad + " --out " + (tmp / "m").string());
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_NE(r.output.find("--seeds"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("[1, 100]"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(tmp / "m"));
  }
}

}  // namespace
}  // namespace vgdr::testing
