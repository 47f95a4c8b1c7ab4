// seeds.md and its tables on a constructed study: one material at the four flow-index speeds, two
// seeds, a bed tone (the truth) plus a wobble tone only the load cell sees.
#include "scenarios/report/filter_study_seeds_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dsp/format.h"
#include "tests/scenarios/cli_test_util.h"

namespace vgdr::scenarios {
namespace {
using ::testing::HasSubstr;
using vgdr::testing::read_text;
using vgdr::testing::TempDir;

constexpr double kFs = 100.0, kT = 60.0, kW = 10.0;

std::vector<double> tones(double f1, double a1, double f2, double a2) {
  std::vector<double> x(static_cast<std::size_t>(kFs * kT));
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) / kFs;
    x[i] = a1 * std::sin(2 * std::numbers::pi * f1 * t) + a2 * std::sin(2 * std::numbers::pi * f2 * t);
  }
  return x;
}

std::vector<dsp::StudyRun> runs(double a, double b) {
  std::vector<dsp::StudyRun> out;
  for (long long seed : {1LL, 2LL}) {
    for (double rpm : {5.0, 10.0, 15.0, 20.0}) {
      dsp::StudyRun r;
      r.material = "m";
      r.speed_rpm = rpm;
      r.seed = seed;
      r.sample_rate_hz = kFs;
      r.load_N = tones((3 * rpm + 1) / kT, a, 2 * rpm / kT, b);
      r.truth = tones((3 * rpm + 1) / kT, a, 1.0, 0.0);
      r.truth_to_load_factor = 1.0;
      r.bed_weight_N = kW;
      r.structure = {20.0, 45.0, 2 * rpm / 60.0};
      out.push_back(std::move(r));
    }
  }
  return out;
}

dsp::FilterStudyOptions small_grid() {
  dsp::FilterStudyOptions o;
  o.grid.lo_min_hz = 0.05;
  o.grid.lo_max_hz = 0.5;
  o.grid.lo_count = 3;
  o.grid.hi_min_hz = 1.0;
  o.grid.hi_max_hz = 20.0;
  o.grid.hi_count = 3;
  return o;
}

TEST(FilterStudySeedsReport, TablesTheGroupsTheFlowIndexAndTheCostAndWritesAHeatMapPerSpeed) {
  const double a = 0.3, b = 0.15;
  const std::vector<dsp::StudyRun> rs = runs(a, b);
  dsp::FftPlanCache cache;
  const dsp::StudyResult study = dsp::run_filter_study(rs, small_grid(), cache);
  const dsp::SeedStudySummary summary = dsp::summarize_over_seeds(study, rs, {}, cache);
  const std::vector<double> cpu(rs.size(), 100.0);
  const std::string md = filter_study_seeds_markdown(study, summary, cpu);
  EXPECT_THAT(md, HasSubstr("| m | 5 | 2 |"));
  // Brick-wall, paper band: the wobble inflates every seed's RSD by sqrt(1 + (B/A)^2) - 1 = 11.8 %.
  const double err = std::sqrt(1 + (b / a) * (b / a)) - 1;
  EXPECT_THAT(md, HasSubstr("Mean |flow-index error| over the materials: paper band " + format_fixed(100 * err, 1) + " %"));
  EXPECT_THAT(md, HasSubstr("| m | paper band | "));
  EXPECT_THAT(md, HasSubstr("speed rule, fitted without it (one material: none)"));
  EXPECT_THAT(md, HasSubstr("8 runs, 800 CPU-s of simulation"));
  EXPECT_THAT(md, HasSubstr("| 4 | 0.0278 h | 100 % |"));  // 8 runs of 100 s on 8 slots
  EXPECT_THAT(md, HasSubstr("| 8 | 0.0278 h | 50 % |"));   // on 16: half the slots idle
  TempDir tmp;
  const auto warnings = write_filter_study_seeds(tmp.path(), study, summary, cpu);
  (void)warnings;  // gnuplot may be missing; the data and script are written regardless
  for (const char* f : {"seeds.md", "seed_groups.csv", "seed_flow_index.csv", "seed_low_edge.csv",
                        "heatmap_rpm5_brickwall_score.dat", "heatmap_rpm20_butterworth_score.gp"})
    EXPECT_TRUE(std::filesystem::exists(tmp.path() / f)) << f;
  const std::string csv = read_text(tmp.path() / "seed_flow_index.csv");
  EXPECT_THAT(csv, HasSubstr("brickwall,m,\"paper band\",nan,2,"));
}

}  // namespace
}  // namespace vgdr::scenarios
