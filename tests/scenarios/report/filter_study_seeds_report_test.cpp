// seeds.md and its tables on the constructed study of tests/dsp/filter_study_seeds_fixture.h (one
// material at the four flow-index speeds, two equal seeds, a wobble tone only the load cell sees).
#include "scenarios/report/filter_study_seeds_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "dsp/format.h"
#include "tests/dsp/filter_study_seeds_fixture.h"
#include "tests/scenarios/cli_test_util.h"

namespace vgdr::scenarios {
namespace {
using ::testing::HasSubstr;
using vgdr::testing::read_text;
using vgdr::testing::TempDir;

TEST(FilterStudySeedsReport, TablesTheGroupsTheFlowIndexAndTheCostAndWritesAHeatMapPerSpeed) {
  const double a = 0.3, b = 0.15;
  const std::vector<dsp::StudyRun> rs = dsp::test::seed_study_runs(a, b, 0.0);  // equal seeds
  dsp::FftPlanCache cache;
  const dsp::StudyResult study = dsp::run_filter_study(rs, dsp::test::seed_study_grid(), cache);
  const dsp::SeedStudySummary summary = dsp::summarize_over_seeds(study, rs, {}, cache);
  const std::vector<double> cpu(rs.size(), 100.0);
  const std::string md = filter_study_seeds_markdown(study, summary, cpu);
  EXPECT_THAT(md, HasSubstr("| m | 5 | 2 |"));
  // Brick-wall, paper band: the wobble inflates every seed's RSD by sqrt(1 + (B/A)^2) - 1 = 11.8 %.
  const double err = std::sqrt(1 + (b / a) * (b / a)) - 1;
  EXPECT_THAT(md, HasSubstr("Mean |flow-index error| over the materials: paper band " + format_fixed(100 * err, 1) + " %"));
  EXPECT_THAT(md, HasSubstr("| m | paper band | "));
  EXPECT_THAT(md, HasSubstr("speed rule, fitted without it (one material: none)"));
  // The wobble lies below the bed tone at every speed: no band separates them, the best fixed band is
  // as wrong as the paper band, and with one material none is chosen out of sample.
  EXPECT_THAT(md, HasSubstr("Best fixed band (one band at every speed) over every material and speed: **"));
  EXPECT_THAT(md, HasSubstr("best fixed band, chosen without it (one material: none)"));
  EXPECT_THAT(md, HasSubstr("best fixed band " + format_fixed(100 * err, 1) + " %"));
  EXPECT_THAT(md, HasSubstr("The best fixed band chosen without each material does **not** beat"));
  EXPECT_THAT(md, HasSubstr("8 runs, 800 CPU-s of simulation"));
  EXPECT_THAT(md, HasSubstr("| 4 | 0.0278 h | 100 % |"));  // 8 runs of 100 s on 8 slots
  EXPECT_THAT(md, HasSubstr("| 8 | 0.0278 h | 50 % |"));   // on 16: half the slots idle
  TempDir tmp;
  const auto warnings = write_filter_study_seeds(tmp.path(), study, summary, cpu);
  (void)warnings;  // gnuplot may be missing; the data and script are written regardless
  for (const char* f : {"seeds.md", "seed_groups.csv", "seed_flow_index.csv", "seed_low_edge.csv",
                        "heatmap_rpm5_brickwall_score.dat", "heatmap_rpm20_butterworth_score.gp"})
    EXPECT_TRUE(std::filesystem::exists(tmp.path() / f)) << f;
  // The verdict per speed: the paper band (solid) and the best band (dashed) of material m, with the
  // eligibility bounds; the paper band's error is the wobble's 11.8 % at every speed.
  const std::string gp = read_text(tmp.path() / "paper_vs_best_brickwall.gp");
  EXPECT_THAT(gp, HasSubstr("title \"m, paper band\""));
  EXPECT_THAT(gp, HasSubstr("dt 2 lc rgb \"#1f77b4\" title \"m, best band\""));
  EXPECT_THAT(gp, HasSubstr("lw 3 lc rgb \"#bbbbbb\" title \"eligible: |error| <= 10 %\""));
  const std::string dat = read_text(tmp.path() / "paper_vs_best_brickwall.dat");
  for (const char* rpm : {"5 ", "10 ", "15 ", "20 "})
    EXPECT_THAT(dat, HasSubstr(std::string("\n") + rpm + format_number(100 * err, 6).substr(0, 5))) << rpm << dat;
  const std::string csv = read_text(tmp.path() / "seed_flow_index.csv");
  EXPECT_THAT(csv, HasSubstr("brickwall,m,\"paper band\",nan,2,"));
  EXPECT_THAT(csv, HasSubstr("relative_error_sd,band_lo_hz,band_hi_hz,rule_exponent\n"));
  EXPECT_THAT(csv, HasSubstr(",0.1,5,nan\n"));  // the paper band's row names its band
  // One material: no rule out of sample, so its row has no coefficient and no exponent.
  EXPECT_THAT(csv, HasSubstr("brickwall,m,\"speed rule, fitted without it\",nan,0,nan,nan,2.12132034,nan,nan,nan,nan,nan\n"));
}

}  // namespace
}  // namespace vgdr::scenarios
