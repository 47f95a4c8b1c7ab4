// Robustness variants of `vgdr filter-study`: the variant list, the geometry and statics behind the
// frame-mode variants, the per-variant summary on constructed studies, and the plumbing end to end on
// tests/data/tiny_gdr.toml (two tiny runs).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "tests/scenarios/cli_test_util.h"
#include "rig/statics.h"
#include "scenarios/studies/filter_study_command.h"
#include "scenarios/report/filter_study_report.h"
#include "scenarios/studies/sweep.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const fs::path kTiny = fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml";

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(FilterStudyVariants, BaselineThenFrameModesVibrationAndSpeeds) {
  const scenarios::Scenario base = scenarios::read_scenario(kTiny);
  scenarios::FilterStudyCliOptions o;
  o.speeds_rpm = {5, 15};
  EXPECT_EQ(scenarios::study_variants(o, base).size(), 1u);  // no flags: the baseline alone
  o.frame_modes_hz = {10, 40};
  o.vibration_scales = {10};
  o.variant_speeds_rpm = {30};
  const auto v = scenarios::study_variants(o, base);
  ASSERT_EQ(v.size(), 5u);
  EXPECT_EQ(v[0].name, "baseline");
  EXPECT_EQ(v[0].speeds_rpm, (std::vector<double>{5, 15}));
  EXPECT_FALSE(v[0].frame_mode_hz.has_value());
  EXPECT_EQ(v[1].name, "frame_mode_10Hz");
  EXPECT_DOUBLE_EQ(*v[1].frame_mode_hz, 10.0);
  EXPECT_EQ(v[2].name, "frame_mode_40Hz");
  EXPECT_EQ(v[3].name, "vibration_x10");
  EXPECT_DOUBLE_EQ(v[3].vibration_scale, 10.0);
  EXPECT_EQ(v[3].speeds_rpm, (std::vector<double>{5, 15}));
  EXPECT_EQ(v[4].name, "rpm_30");
  EXPECT_EQ(v[4].speeds_rpm, (std::vector<double>{30}));
  o.frame_modes_hz = {-1};
  EXPECT_THROW(scenarios::study_variants(o, base), std::invalid_argument);
  o.frame_modes_hz = {};
  o.vibration_scales = {0};
  EXPECT_THROW(scenarios::study_variants(o, base), std::invalid_argument);
  o.vibration_scales = {};
  o.variant_speeds_rpm = {61};
  EXPECT_THROW(scenarios::study_variants(o, base), std::invalid_argument);
}

TEST(FilterStudyVariants, SetItemsScaleTheVibrationAndSetTheStiffness) {
  const scenarios::Scenario base = scenarios::read_scenario(kTiny);
  scenarios::StudyVariant vib{"vibration_x10", "", {15}, std::nullopt, 10.0};
  EXPECT_EQ(scenarios::variant_set_items(base, vib),
            (std::vector<std::string>{"rig.base_vibration.vertical_amplitude_m_s2=2"}));  // bench rig: 0.2 m/s^2
  EXPECT_TRUE(scenarios::variant_set_items(base, {"baseline", "", {15}, std::nullopt, 1.0}).empty());
  // Empty drum: exactly the statics function on the scenario's rig, and it round-trips.
  scenarios::ScenarioOverrides empty;
  empty.kind = "empty_cylinder";
  const scenarios::Scenario e = scenarios::read_scenario_with_overrides(kTiny, empty);
  const double k = scenarios::frame_mode_stiffness_N_m(e, 10.0);
  EXPECT_DOUBLE_EQ(k, rig::load_cell_stiffness_for_mode_hz(e.rig, 10.0));
  const auto items = scenarios::variant_set_items(e, {"frame_mode_10Hz", "", {15}, 10.0, 1.0});
  ASSERT_EQ(items.size(), 1u);
  EXPECT_THAT(items[0], HasSubstr("rig.load_cell.stiffness_N_m="));
  empty.set = items;
  EXPECT_NEAR(rig::mode_frequency_hz(scenarios::read_scenario_with_overrides(kTiny, empty).rig), 10.0, 1e-9);
  // With the bed the counterweight (chosen for the bed) and the bed load change the stiffness needed.
  EXPECT_NE(scenarios::frame_mode_stiffness_N_m(base, 10.0), k);
}

// A constructed run: an "avalanche" tone at tone_hz in the load and as the truth, with ringing at the
// frame mode frame_hz, 180 Hz vibration and noise; 20 s at 500 Hz.
dsp::StudyRun tone_run(const std::string& material, bool control, double amplitude_N, double tone_hz, double frame_hz,
                       std::uint64_t seed) {
  dsp::StudyRun r;
  r.material = material;
  r.speed_rpm = 15.0;
  r.is_control = control;
  r.sample_rate_hz = 500.0;
  r.bed_weight_N = 20.0;
  r.truth_name = "truth_weight_moment_about_pivot_Nm";
  r.truth_to_load_factor = 4.0;
  r.structure.frame_mode_hz = frame_hz;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (std::size_t i = 0; i < 10000; ++i) {
    const double t = static_cast<double>(i) / r.sample_rate_hz;
    const double bed_N = amplitude_N * std::sin(2 * std::numbers::pi * tone_hz * t);
    r.load_N.push_back(30.0 + bed_N + 0.05 * std::sin(2 * std::numbers::pi * frame_hz * t) +
                       0.1 * std::sin(2 * std::numbers::pi * 180.0 * t) + noise(rng));
    r.truth.push_back(bed_N / 4.0);
  }
  return r;
}

dsp::StudyResult tone_study(double tone_hz, double frame_hz) {
  const std::vector<dsp::StudyRun> runs{tone_run("lactose", false, 0.3, tone_hz, frame_hz, 1),
                                        tone_run("avicel", false, 0.2, tone_hz, frame_hz, 2),
                                        tone_run("glass_beads", true, 0.01, tone_hz, frame_hz, 3)};
  dsp::FilterStudyOptions o;
  o.grid.lo_count = 3;  // 0.01, 0.1, 1 Hz
  o.grid.hi_count = 5;  // 1, 2.66, 5 (paper), 7.07, 18.8, 50 Hz
  dsp::FftPlanCache cache;
  return dsp::run_filter_study(runs, o, cache);
}

TEST(FilterStudyVariants, SummarySaysWhereThePaperBandFailsAndWhichBandIsBetter) {
  // Baseline: avalanches at 1 Hz, inside 0.1-5 Hz, frame mode 20 Hz. Variant: avalanches at 10 Hz,
  // above the paper band, on a stiffer rig (frame mode 40 Hz): a band up to 18.8 Hz is better.
  const std::vector<scenarios::FilterStudyVariantResult> variants{
      {"baseline", "avalanches at 1 Hz", tone_study(1.0, 20.0)},
      {"fast", "avalanches at 10 Hz", tone_study(10.0, 40.0)}};
  const auto rows = scenarios::filter_study_variant_summary(variants);
  ASSERT_EQ(rows.size(), 4u);  // 2 variants x 2 filters
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& b = rows[i];
    EXPECT_EQ(b.variant, "baseline");
    EXPECT_EQ(b.assessed_runs, 2u);
    EXPECT_EQ(b.paper_adequate_runs, 2u) << b.filter;
    EXPECT_TRUE(b.paper_eligible) << b.filter;
    EXPECT_LT(b.paper_max_abs_rsd_error, 0.10) << b.filter;
    EXPECT_GT(b.paper_min_corr_filtered, 0.99) << b.filter;
    EXPECT_DOUBLE_EQ(b.frame_mode_min_hz, 20.0);
    const auto& f = rows[2 + i];
    EXPECT_EQ(f.variant, "fast");
    EXPECT_EQ(f.paper_adequate_runs, 0u) << f.filter;
    EXPECT_DOUBLE_EQ(f.frame_mode_max_hz, 40.0);
    EXPECT_NEAR(f.best_band.hi_hz, 18.8, 0.05) << f.filter;  // reaches past the avalanches, stops below 40 Hz
    EXPECT_LT(f.best_band.lo_hz, 10.0) << f.filter;
    EXPECT_TRUE(f.best_eligible) << f.filter;
    EXPECT_EQ(f.best_adequate_runs, 2u) << f.filter;
    EXPECT_GT(f.best_score, 0.99) << f.filter;
  }
  const std::string md = scenarios::filter_study_variants_markdown(variants);
  EXPECT_THAT(md, HasSubstr("# Robustness variants"));
  EXPECT_THAT(md, HasSubstr("## Variant baseline"));
  EXPECT_THAT(md, HasSubstr("## Variant fast\n\navalanches at 10 Hz"));
  EXPECT_THAT(md, HasSubstr("above the band's high edge 5 Hz"));  // the adequacy reason, with its numbers
  EXPECT_THAT(md, HasSubstr("use it here"));
  EXPECT_THAT(md, HasSubstr("Brick-wall vs Butterworth on the paper band"));
  TempDir tmp;
  scenarios::write_filter_study(tmp.path(), variants[0].study);
  scenarios::write_filter_study_variants(tmp.path(), variants);
  const std::string report = read_text(tmp / "report.md");
  EXPECT_EQ(report.find("# Filter-choice study"), 0u);  // the baseline's report first
  EXPECT_THAT(report, HasSubstr("## Variant fast"));
  std::ifstream csv(tmp / "variants.csv");
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[3].rfind("fast,brickwall,40,40,", 0), 0u) << lines[3];
}

TEST(FilterStudyVariants, TinyStudyMovesTheFrameModeAndReportsEachVariant) {
  TempDir tmp;
  const fs::path out = tmp / "fs";
  // 2.5 s records: every band of the default grid holds an FFT bin (0.4 Hz apart).
  const auto r = run_vgdr("filter-study " + kTiny.string() + " --no-controls --jobs 1 --quiet --frame-mode-hz 10 "
                          "--set run.record_duration_s=2.5 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto base = read_json(out / "runs" / "avicel_ph101_rpm15" / "summary.json");
  const auto moved = read_json(out / "variants" / "frame_mode_10Hz" / "runs" / "avicel_ph101_rpm15" / "summary.json");
  EXPECT_NEAR(base["rig"]["mode_frequency_hz"].get<double>(), 20.0, 0.2);  // the bench rig's 20 Hz target
  // The stiffness was chosen for the nominal bed; the filled bed differs a little from it.
  EXPECT_NEAR(moved["rig"]["mode_frequency_hz"].get<double>(), 10.0, 0.2);
  EXPECT_TRUE(fs::exists(out / "variants" / "frame_mode_10Hz" / "report.md"));
  EXPECT_TRUE(fs::exists(out / "variants" / "frame_mode_10Hz" / "bands.csv"));
  EXPECT_TRUE(fs::exists(out / "variants.csv"));
  const std::string report = read_text(out / "report.md");
  EXPECT_THAT(report, HasSubstr("## Variant frame_mode_10Hz"));
  EXPECT_THAT(report, HasSubstr("| frame_mode_10Hz | brickwall | 10 Hz |"));
  EXPECT_THAT(report, Not(HasSubstr("## Variant vibration")));
}

}  // namespace
}  // namespace vgdr::testing
