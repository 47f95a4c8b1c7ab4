// The filter-study results folder: files present, CSV rows and values as in the study.
#include "scenarios/report/filter_study_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

// 20 s at 500 Hz: load = dead weight + a 1 Hz "avalanche" tone + 20 Hz ringing + 180 Hz vibration
// + noise; truth = the tone as a moment about the pivot (factor 1/L = 4 N per N m).
dsp::StudyRun run(const std::string& material, bool control, double amplitude_N, std::uint64_t seed) {
  constexpr double fs_hz = 500.0;
  constexpr std::size_t n = 10000;
  dsp::StudyRun r;
  r.material = material;
  r.speed_rpm = 10.0;
  r.is_control = control;
  r.sample_rate_hz = fs_hz;
  r.bed_weight_N = control ? 0.0 : 20.0;
  r.structure.wobble_hz = 0.35;
  r.truth_name = "truth_weight_moment_about_pivot_Nm";
  r.truth_to_load_factor = 4.0;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / fs_hz;
    const double bed_N = amplitude_N * std::sin(2 * std::numbers::pi * 1.0 * t);
    r.load_N.push_back(30.0 + bed_N + 0.1 * std::sin(2 * std::numbers::pi * 20.0 * t) +
                       0.2 * std::sin(2 * std::numbers::pi * 180.0 * t) + noise(rng));
    r.truth.push_back(2.0 + bed_N / 4.0);
  }
  return r;
}

std::vector<std::string> lines_of(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

TEST(FilterStudyReport, WritesCsvMarkdownAndHeatmaps) {
  const std::vector<dsp::StudyRun> runs{run("lactose", false, 0.3, 1), run("avicel", false, 0.2, 2),
                                        run("glass_beads", true, 0.01, 3)};
  dsp::FilterStudyOptions o;
  o.grid.lo_count = 3;  // 0.01, 0.1, 1 Hz
  o.grid.hi_count = 3;  // 1, 5 (paper), 7.07, 50 Hz
  dsp::FftPlanCache cache;
  const dsp::StudyResult study = dsp::run_filter_study(runs, o, cache);
  const std::size_t n_bands = study.grid.bands.size();
  ASSERT_EQ(n_bands, 3u * 4u - 1u);

  TempDir tmp;
  const fs::path out = tmp / "filter-study";
  const auto warnings = scenarios::write_filter_study(out, study);

  // bands.csv: header + runs x filters x bands rows, every row with all columns.
  const auto csv = lines_of(out / "bands.csv");
  const auto& cols = scenarios::filter_study_band_columns();
  ASSERT_EQ(csv.size(), 1 + 3 * 2 * n_bands);
  EXPECT_EQ(split(csv[0]), cols);
  std::size_t paper_rows = 0;
  for (std::size_t i = 1; i < csv.size(); ++i) {
    const auto f = split(csv[i]);
    ASSERT_EQ(f.size(), cols.size()) << csv[i];
    if (f[7] == "1") {
      ++paper_rows;
      EXPECT_EQ(f[5], "0.1");
      EXPECT_EQ(f[6], "5");
    }
  }
  EXPECT_EQ(paper_rows, 3u * 2u);  // one per run and filter
  // Row order: run-major, then filter, then band; values round-trip exactly.
  const std::size_t row = 1 + (0 * 2 + 0) * n_bands + study.grid.paper_index;
  const auto paper = split(csv[row]);
  EXPECT_EQ(paper[0], "lactose 10 rpm");
  EXPECT_EQ(paper[4], "brickwall");
  const dsp::BandMetrics& m = study.metrics_at(0, 0, study.grid.paper_index);
  EXPECT_EQ(std::stod(paper[8]), m.sd_load_N);
  EXPECT_EQ(std::stod(paper[11]), m.corr_filtered_truth);
  EXPECT_NEAR(m.sd_load_N, 0.3 / std::sqrt(2.0), 2e-3);  // the 1 Hz tone (+ in-band noise)
  EXPECT_EQ(paper[21], "-inf");  // brick-wall removes the whole 20 Hz window
  // The control has no bed weight: its RSD is NaN in the CSV.
  const auto control = split(csv[1 + (2 * 2 + 0) * n_bands + study.grid.paper_index]);
  EXPECT_EQ(control[13], "nan");

  EXPECT_EQ(lines_of(out / "aggregates.csv").size(), 1 + 2 * n_bands);
  EXPECT_EQ(lines_of(out / "runs.csv").size(), 1u + 3u);

  const std::string bands_md = read_text(out / "bands.md");
  EXPECT_THAT(bands_md, HasSubstr("## brickwall"));
  EXPECT_THAT(bands_md, HasSubstr("## butterworth"));
  EXPECT_THAT(bands_md, HasSubstr("0.1–5 Hz (paper)"));
  const std::string report = read_text(out / "report.md");
  EXPECT_THAT(report, HasSubstr("Best band: **"));
  EXPECT_THAT(report, HasSubstr("Paper band 0.1–5 Hz: rank **"));
  EXPECT_THAT(report, HasSubstr("lactose 10 rpm, brickwall: **adequate**"));

  // 9 heat maps per filter (data + script always; the PNG when gnuplot is installed).
  const bool have_gnuplot = std::system("gnuplot --version > /dev/null 2>&1") == 0;
  for (const char* filter : {"brickwall", "butterworth"}) {
    for (const char* metric : {"score", "corr_filtered", "rsd_error_band", "rsd_error_broadband", "snr",
                               "truth_fraction", "separation", "frame_leakage", "vibration_leakage"}) {
      const std::string stem = std::string("heatmap_") + filter + "_" + metric;
      EXPECT_TRUE(fs::exists(out / (stem + ".dat"))) << stem;
      EXPECT_TRUE(fs::exists(out / (stem + ".gp"))) << stem;
      if (have_gnuplot) {
        EXPECT_TRUE(fs::exists(out / (stem + ".png"))) << stem;
        EXPECT_GT(fs::file_size(out / (stem + ".png")), 1000u) << stem;
      }
    }
  }
  if (have_gnuplot) {
    EXPECT_TRUE(warnings.empty()) << ::testing::PrintToString(warnings);
  }
}

// Without controls there is no separation ratio (no heat map for it); with controls only there is
// nothing to rank, and the report says so.
TEST(FilterStudyReport, StudiesWithoutControlsOrWithoutCohesiveRuns) {
  dsp::FilterStudyOptions o;
  o.grid.lo_count = 2;
  o.grid.hi_count = 2;
  o.filters = {dsp::FilterKind::brickwall};
  dsp::FftPlanCache cache;
  TempDir tmp;

  const std::vector<dsp::StudyRun> cohesive{run("lactose", false, 0.3, 1)};
  const dsp::StudyResult a = dsp::run_filter_study(cohesive, o, cache);
  EXPECT_TRUE(std::isnan(a.aggregate_at(0, a.grid.paper_index).separation_ratio));
  EXPECT_TRUE(a.aggregate_at(0, a.grid.paper_index).eligible);  // separation not required
  scenarios::write_filter_study(tmp / "a", a);
  EXPECT_TRUE(fs::exists(tmp / "a" / "heatmap_brickwall_score.dat"));
  EXPECT_FALSE(fs::exists(tmp / "a" / "heatmap_brickwall_separation.dat"));
  EXPECT_EQ(lines_of(tmp / "a" / "bands.csv").size(), 1 + a.grid.bands.size());

  const std::vector<dsp::StudyRun> controls{run("glass_beads", true, 0.01, 3)};
  const dsp::StudyResult b = dsp::run_filter_study(controls, o, cache);
  EXPECT_TRUE(b.ranking[0].empty());
  EXPECT_EQ(b.paper_rank(0), 0u);
  scenarios::write_filter_study(tmp / "b", b);
  EXPECT_THAT(read_text(tmp / "b" / "report.md"), HasSubstr("nothing to rank"));
  EXPECT_THAT(read_text(tmp / "b" / "report.md"), HasSubstr("No cohesive run with a truth channel was assessed"));
}

}  // namespace
}  // namespace vgdr::testing
