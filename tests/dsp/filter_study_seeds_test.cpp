// The filter study over seeds on constructed records whose answers are known in closed form: a bed
// tone (the truth) plus a drum-locked wobble tone that only the load cell sees, both on exact FFT bins.
#include "dsp/filter_study_seeds.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/dsp/filter_study_seeds_fixture.h"
#include "tests/dsp/synthetic.h"

namespace vgdr::dsp {
namespace {
using test::make_signal;
using test::Tone;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kFs = test::kSeedStudyFs_hz;       // [Hz]
constexpr double kT = test::kSeedStudyDuration_s;     // [s]: 1/60 Hz bins, so every tone below sits on a bin
constexpr auto kN = static_cast<std::size_t>(kFs * kT);
constexpr double kW = test::kSeedStudyBedWeight_N;  // bed weight [N]

TEST(SeedSpread, MeanAndSampleSdOfTheFiniteValues) {
  const double v[] = {1.0, 2.0, 3.0, kNaN};
  const SeedSpread s = seed_spread(v);
  EXPECT_EQ(s.n, 3u);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.sd, 1.0);
  const double one[] = {5.0};
  EXPECT_TRUE(std::isnan(seed_spread(one).sd));
  EXPECT_TRUE(std::isnan(seed_spread(std::span<const double>{}).mean));
}

TEST(DrumLockedLines, AreTheMultiplesOfTheLineInsideTheBand) {
  const std::vector<double> lines = drum_locked_lines_hz(0.5, {0.1, 5.0});
  ASSERT_EQ(lines.size(), 10u);
  EXPECT_DOUBLE_EQ(lines.front(), 0.5);
  EXPECT_DOUBLE_EQ(lines.back(), 5.0);
  EXPECT_EQ(drum_locked_lines_hz(0.25, {1.3, 1.45}).size(), 0u);
  EXPECT_THROW(drum_locked_lines_hz(0.0, {0.1, 5.0}), std::invalid_argument);
}

TEST(DrumLineEffect, TheWobbleShareAndTheNotchAreTheToneAlgebra) {
  // Bed tone A at 0.85 Hz (bin 51), wobble B at 1/6 Hz (bin 10, 2 per revolution at 5 rpm); its
  // multiples 1/3, 1/2, ... never reach bin 51.
  const double a = 0.3, b = 0.2;
  const Tone bed[] = {{51.0 / kT, a}};
  const Tone both[] = {{51.0 / kT, a}, {10.0 / kT, b}};
  FftPlanCache cache;
  const auto e = make_signal(bed, 0.0, 0.0, 1, kN, kFs);
  const auto load = make_signal(both, 4.0, 0.0, 1, kN, kFs);
  const DrumLineEffect d = drum_line_effect(load, e, kFs, kW, 10.0 / kT, {0.1, 4.9}, 0.005, cache);
  EXPECT_EQ(d.lines, 29u);  // k / 6 Hz for k = 1..29
  EXPECT_NEAR(d.share_of_in_band_variance, b * b / (a * a + b * b), 1e-9);
  // 1/60 Hz bins: the band holds bins 6..294 (289), each 0.005 Hz window exactly its line's bin (29).
  EXPECT_DOUBLE_EQ(d.window_fraction, 29.0 / 289.0);
  EXPECT_NEAR(d.prominence, (b * b / (a * a + b * b)) / (29.0 / 289.0), 1e-8);
  EXPECT_NEAR(d.rsd_percent, 100 * std::sqrt((a * a + b * b) / 2) / kW, 1e-9);
  EXPECT_NEAR(d.rsd_notched_percent, 100 * (a / std::sqrt(2.0)) / kW, 1e-9);
  EXPECT_NEAR(d.rsd_change, a / std::sqrt(a * a + b * b) - 1, 1e-9);
  EXPECT_NEAR(d.rsd_error_band, std::sqrt(a * a + b * b) / a - 1, 1e-9);
  EXPECT_NEAR(d.rsd_error_notched, 0.0, 1e-9);  // the bed tone is not on a line: the notch keeps it
  EXPECT_NEAR(d.rsd_error_band_notched, 0.0, 1e-9);
  const DrumLineEffect no_truth = drum_line_effect(load, {}, kFs, kW, 10.0 / kT, {0.1, 4.9}, 0.005, cache);
  EXPECT_TRUE(std::isnan(no_truth.rsd_error_band));
  // Without a line in the band the notch is the paper's filter, to the last bit.
  EXPECT_EQ(notched_brickwall_bandpass(load, kFs, {0.1, 4.9}, {}, 0.02, cache),
            brickwall_bandpass(load, kFs, 0.1, 4.9, cache));
  const DrumLineEffect none = drum_line_effect(load, e, kFs, kW, 7.0, {0.1, 4.9}, 0.005, cache);
  EXPECT_EQ(none.lines, 0u);
  EXPECT_EQ(none.share_of_in_band_variance, 0.0);
  EXPECT_EQ(none.window_fraction, 0.0);
  EXPECT_TRUE(std::isnan(none.prominence));
  EXPECT_EQ(none.rsd_change, 0.0);
}

TEST(NotchedBinFraction, CountsTheBandsBinsInsideTheLineWindows) {
  // 1/60 Hz bins, band 0.1-4.9 Hz: bins 6..294. Lines at 1 and 2 Hz (bins 60, 120).
  const double lines[] = {1.0, 2.0};
  EXPECT_DOUBLE_EQ(notched_bin_fraction(kN, kFs, {0.1, 4.9}, lines, 0.0), 2.0 / 289.0);
  // +-0.02 Hz holds the line's bin and one on each side (1/60 = 0.0167 Hz apart).
  EXPECT_DOUBLE_EQ(notched_bin_fraction(kN, kFs, {0.1, 4.9}, lines, 0.02), 6.0 / 289.0);
  EXPECT_DOUBLE_EQ(notched_bin_fraction(kN, kFs, {0.1, 4.9}, {}, 0.02), 0.0);
  EXPECT_THROW(notched_bin_fraction(kN, kFs, {0.1, 4.9}, lines, -1.0), std::invalid_argument);
}

TEST(BlockRsd, IsEachBlocksRsdAndShowsAGrowingSignal) {
  FftPlanCache cache;
  const Tone tone[] = {{1.0, 0.5}};
  auto x = make_signal(tone, 0.0, 0.0, 1, kN, kFs);
  const std::vector<double> steady = block_rsd_percent(x, kFs, {0.1, 5.0}, 10.0, kW, cache);
  ASSERT_EQ(steady.size(), 6u);
  for (double r : steady) EXPECT_NEAR(r, 100 * 0.5 / std::sqrt(2.0) / kW, 1e-9);
  for (std::size_t i = kN / 2; i < kN; ++i) x[i] *= 2;  // the second half twice as strong
  const std::vector<double> grown = block_rsd_percent(x, kFs, {0.1, 5.0}, 10.0, kW, cache);
  EXPECT_LT(grown.front(), 0.8 * grown.back());
  EXPECT_TRUE(block_rsd_percent(x, kFs, {0.1, 5.0}, 40.0, kW, cache).empty());  // one block only
}

TEST(SpeedBandRule, FitsAProportionalAFixedAndAPowerLawHighEdgeAndClampsIt) {
  // High edges proportional to the speed: exponent 1, 10.8 high-edge periods per revolution.
  const Band best[] = {{0.1, 2.7}, {0.1, 3.6}};
  const double rpm[] = {15.0, 20.0};
  const SpeedBandRule r = fit_speed_rule(best, rpm, 0.1);
  EXPECT_NEAR(r.exponent, 1.0, 1e-12);
  EXPECT_NEAR(r.hi_coefficient, 10.8, 1e-12);
  EXPECT_DOUBLE_EQ(r.lo_hz, 0.1);
  const Band at10 = rule_band(r, 10.0, 50.0);
  EXPECT_NEAR(at10.hi_hz, 1.8, 1e-12);
  EXPECT_DOUBLE_EQ(at10.lo_hz, 0.1);
  EXPECT_DOUBLE_EQ(rule_band(r, 0.5, 50.0).hi_hz, 0.2);   // at least twice the low edge
  EXPECT_DOUBLE_EQ(rule_band(r, 600.0, 50.0).hi_hz, 50.0);
  // One high edge at every speed: exponent 0, the rule is that band.
  const Band same[] = {{0.1, 2.66}, {0.01, 2.66}, {0.1, 2.66}};
  const double three[] = {5.0, 10.0, 20.0};
  const SpeedBandRule fixed = fit_speed_rule(same, three, 0.1);
  EXPECT_NEAR(fixed.exponent, 0.0, 1e-12);
  EXPECT_NEAR(rule_band(fixed, 30.0, 50.0).hi_hz, 2.66, 1e-12);
  // hi = 2 f_rev^0.5 at 15 and 60 rpm (f_rev 0.25 and 1 Hz): 1 and 2 Hz.
  const Band root[] = {{0.1, 1.0}, {0.1, 2.0}};
  const double speeds[] = {15.0, 60.0};
  const SpeedBandRule p = fit_speed_rule(root, speeds, 0.1);
  EXPECT_NEAR(p.exponent, 0.5, 1e-12);
  EXPECT_NEAR(p.hi_coefficient, 2.0, 1e-12);
  // One speed only: the slope is unknown, so one high edge (the geometric mean).
  const Band one_speed[] = {{0.1, 2.0}, {0.1, 8.0}};
  const double twice[] = {15.0, 15.0};
  const SpeedBandRule g = fit_speed_rule(one_speed, twice, 0.1);
  EXPECT_DOUBLE_EQ(g.exponent, 0.0);
  EXPECT_NEAR(g.hi_coefficient, 4.0, 1e-12);
  const double bad_rpm[] = {0.0, 20.0};
  EXPECT_THROW(fit_speed_rule(best, bad_rpm, 0.1), std::invalid_argument);
  EXPECT_THROW(fit_speed_rule(std::span<const Band>{}, std::span<const double>{}, 0.1), std::invalid_argument);
}

TEST(SummarizeOverSeeds, GroupsBySpeedGivesTheToneAlgebraWithItsSeedSpreadAndTheFlowIndex) {
  const double a = 0.3, b = 0.15;
  const std::vector<StudyRun> runs = test::seed_study_runs(a, b);
  FftPlanCache cache;
  const StudyResult study = run_filter_study(runs, test::seed_study_grid(), cache);
  SeedSummaryOptions o;
  o.line_half_width_hz = 0.005;  // below the 1/60 Hz bin: the notch takes the line's bin alone
  const SeedStudySummary s = summarize_over_seeds(study, runs, o, cache);
  ASSERT_EQ(s.groups.size(), 8u);  // 4 speeds x 2 filters
  const GroupSummary& g5 = s.groups[0];
  EXPECT_EQ(g5.material, "m");
  EXPECT_DOUBLE_EQ(g5.speed_rpm, 5.0);
  EXPECT_EQ(g5.filter, 0u);
  ASSERT_EQ(g5.runs.size(), 2u);
  EXPECT_EQ(g5.paper.rsd_error_band.n, 2u);
  // Brick-wall, paper band: the error is sqrt(A^2 + B^2) / A - 1 for each seed's A.
  const double a1 = 1.1 * a, a2 = 1.2 * a;
  const double e1 = std::sqrt(a1 * a1 + b * b) / a1 - 1, e2 = std::sqrt(a2 * a2 + b * b) / a2 - 1;
  EXPECT_NEAR(g5.paper.rsd_error_band.mean, (e1 + e2) / 2, 1e-9);
  EXPECT_NEAR(g5.paper.rsd_error_band.sd, std::abs(e1 - e2) / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(g5.line_share.mean, (b * b / (a1 * a1 + b * b) + b * b / (a2 * a2 + b * b)) / 2, 1e-9);
  EXPECT_NEAR(g5.notch_rsd_error.mean, 0.0, 1e-9);
  EXPECT_NEAR(g5.notch_rsd_error_band.mean, 0.0, 1e-9);
  // Stationary tones: the 10 s blocks vary only by their partial cycles (2.7 of the bed tone, 1.7 of
  // the wobble), a few per cent.
  EXPECT_GT(g5.block_rsd_cv.mean, 0.0);
  EXPECT_LT(g5.block_rsd_cv.mean, 0.1);
  EXPECT_EQ(g5.best_per_seed.size(), 2u);
  // The wobble at 1/6 Hz makes the paper band miss the 10 % error limit only where B / A is large
  // enough; every band that keeps the bed tone scores r(F, e) = A / sqrt(A^2 + B^2) or better.
  EXPECT_GE(g5.best.score.mean, g5.paper.score.mean);
  ASSERT_EQ(s.rules.size(), 2u);
  EXPECT_GT(s.rules[0].hi_coefficient, 0.0);
  // Flow index rows: per filter the six band choices; the paper band's error over seeds as above.
  ASSERT_EQ(s.flow_index.size(), 12u);
  const FlowIndexRow& paper = s.flow_index[0];
  EXPECT_EQ(paper.choice, "paper band");
  EXPECT_DOUBLE_EQ(paper.band.lo_hz, 0.1);
  EXPECT_DOUBLE_EQ(paper.band.hi_hz, 5.0);
  EXPECT_EQ(paper.flow_index_percent.n, 2u);
  EXPECT_NEAR(paper.truth_flow_index_percent.mean, 100 * (a1 + a2) / 2 / std::sqrt(2.0) / kW, 1e-9);
  EXPECT_NEAR(paper.relative_error.mean, (e1 + e2) / 2, 1e-9);
  EXPECT_EQ(s.flow_index[3].choice, "speed rule, fitted without it");
  // One material: the rule fitted without it does not exist.
  EXPECT_EQ(s.flow_index[3].flow_index_percent.n, 0u);
  EXPECT_FALSE(s.rule_beats_paper_on_all[0]);
  // The best fixed band: every band that keeps the bed tone keeps the wobble too (the wobble lies below
  // the bed tone at every speed), so its flow index is chosen, and with one material none out of sample.
  ASSERT_EQ(s.fixed_bands.size(), 2u);
  EXPECT_EQ(s.flow_index[4].choice, "best fixed band");
  EXPECT_EQ(s.flow_index[4].flow_index_percent.n, 2u);
  EXPECT_EQ(s.flow_index[5].choice, "best fixed band, chosen without it");
  EXPECT_EQ(s.flow_index[5].flow_index_percent.n, 0u);
  EXPECT_FALSE(s.fixed_beats_paper_on_all[0]);
  // The low edge at the paper's high edge: one row per filter, speed and low edge.
  EXPECT_EQ(s.low_edges.size(), 2u * 4u * study.grid.lo_edges_hz.size());
}

// Two materials at the four flow-index speeds, one seed each: the bed tone (bin 2 rpm + 1, at most
// 0.68 Hz, amplitude a; material "n" 1.5 a) and a load-only tone at 2.5 Hz of amplitude c, inside the
// paper band and above the grid's lowest high edge (1 Hz).
std::vector<StudyRun> vibration_runs(double a, double c) {
  std::vector<StudyRun> runs;
  for (const char* material : {"m", "n"}) {
    for (double rpm : {5.0, 10.0, 15.0, 20.0}) {
      const double as = material[0] == 'm' ? a : 1.5 * a;
      const Tone bed[] = {{(2 * rpm + 1) / kT, as}};
      const Tone both[] = {{(2 * rpm + 1) / kT, as}, {2.5, c}};
      runs.push_back(test::tone_run(material, rpm, 1, both, bed));
    }
  }
  return runs;
}

TEST(SummarizeOverSeeds, AFixedBandBelowAVibrationToneBeatsThePaperBandOnEveryMaterialOutOfSample) {
  const double a = 0.3, c = 0.15;
  const std::vector<StudyRun> runs = vibration_runs(a, c);
  FftPlanCache cache;
  const StudyResult study = run_filter_study(runs, test::seed_study_grid(), cache);
  const SeedStudySummary s = summarize_over_seeds(study, runs, {}, cache);
  // Brick-wall: a band up to 1 Hz keeps every bed tone and leaves out the 2.5 Hz tone at every speed,
  // so it is eligible everywhere and scores r(F, e) = 1.
  const FixedBandChoice& fixed = s.fixed_bands[0];
  EXPECT_TRUE(fixed.eligible_everywhere);
  EXPECT_DOUBLE_EQ(fixed.band.hi_hz, 1.0);
  EXPECT_LE(fixed.band.lo_hz, 2 * 5.0 / kT);  // below the 5 rpm bed tone
  EXPECT_NEAR(fixed.mean_score, 1.0, 1e-9);
  for (const char* material : {"m", "n"}) {
    const FlowIndexRow *paper = nullptr, *own = nullptr, *out_of_sample = nullptr;
    for (const FlowIndexRow& r : s.flow_index) {
      if (r.filter != 0 || r.material != material) continue;
      if (r.choice == "paper band") paper = &r;
      if (r.choice == "best fixed band") own = &r;
      if (r.choice == "best fixed band, chosen without it") out_of_sample = &r;
    }
    ASSERT_TRUE(paper && own && out_of_sample) << material;
    // The paper band's RSD is sqrt(A^2 + C^2) / A - 1 too high; the fixed band's is the bed tone's.
    const double as = material[0] == 'm' ? a : 1.5 * a;
    EXPECT_NEAR(paper->relative_error.mean, std::sqrt(1 + (c / as) * (c / as)) - 1, 1e-9) << material;
    EXPECT_NEAR(own->relative_error.mean, 0.0, 1e-9) << material;
    EXPECT_DOUBLE_EQ(out_of_sample->band.hi_hz, 1.0) << material;  // the other material alone picks it too
    EXPECT_NEAR(out_of_sample->relative_error.mean, 0.0, 1e-9) << material;
  }
  EXPECT_TRUE(s.fixed_beats_paper_on_all[0]);
}

TEST(SummarizeOverSeeds, RefusesRunsThatAreNotTheStudys) {
  const std::vector<StudyRun> runs = test::seed_study_runs(0.3, 0.1);
  FftPlanCache cache;
  const StudyResult study = run_filter_study(runs, test::seed_study_grid(), cache);
  EXPECT_THROW(summarize_over_seeds(study, std::span<const StudyRun>(runs).first(3), {}, cache), std::invalid_argument);
  SeedSummaryOptions bad;
  bad.block_s = 0.0;
  EXPECT_THROW(summarize_over_seeds(study, runs, bad, cache), std::invalid_argument);
}


// A run's evaluation is its own: evaluated alone it is its part of a study with other runs, so a study
// may keep each run's evaluation in place of its record and assemble itself from them.
TEST(EvaluateStudyRun, IsTheRunsPartOfAnyStudyAndTheAssembledStudyIsTheStudy) {
  const std::vector<StudyRun> runs = test::seed_study_runs(0.3, 0.15);
  const FilterStudyOptions o = test::seed_study_grid();
  FftPlanCache cache;
  const StudyResult study = run_filter_study(runs, o, cache);
  const BandGrid grid = make_band_grid(o.grid);
  const RunEvaluation third = evaluate_study_run(runs[2], o, grid, cache);
  ASSERT_EQ(third.metrics.size(), o.filters.size() * grid.bands.size());
  for (std::size_t f = 0; f < o.filters.size(); ++f)
    for (std::size_t b = 0; b < grid.bands.size(); ++b) {
      const BandMetrics& m = third.metrics[f * grid.bands.size() + b];
      EXPECT_EQ(m.rsd_load_percent, study.metrics_at(2, f, b).rsd_load_percent);
      EXPECT_EQ(m.corr_broadband_truth, study.metrics_at(2, f, b).corr_broadband_truth);
    }
  EXPECT_EQ(third.info.label, study.runs[2].label);
  EXPECT_EQ(third.info.truth_peak_hz, study.runs[2].truth_peak_hz);
  // Reassembled from the runs' evaluations in reverse order: the same ranking as the runs reversed.
  std::vector<RunEvaluation> reversed;
  for (std::size_t r = runs.size(); r-- > 0;) reversed.push_back(evaluate_study_run(runs[r], o, grid, cache));
  const std::vector<StudyRun> runs_reversed(runs.rbegin(), runs.rend());
  const StudyResult a = assemble_filter_study(o, reversed), b = run_filter_study(runs_reversed, o, cache);
  EXPECT_EQ(a.ranking, b.ranking);
  EXPECT_EQ(a.paper_band_assessments.size(), b.paper_band_assessments.size());
  std::vector<RunEvaluation> short_one{third};
  short_one[0].metrics.pop_back();
  EXPECT_THROW(assemble_filter_study(o, short_one), std::invalid_argument);
}

// The profile holds the load's RSD at its high edges exactly as band_pass gives it, and between them
// the rule bands' RSD to well within the seeds' spread; outside it, NaN.
TEST(RunSignalExtras, TheProfileIsTheRsdAtItsEdgesAndReadsTheRuleBandsBetweenThem) {
  const std::vector<StudyRun> runs = test::seed_study_runs(0.3, 0.15);
  const FilterStudyOptions o = test::seed_study_grid();
  FftPlanCache cache;
  const StudyResult study = run_filter_study(runs, o, cache);
  SeedSummaryOptions so;
  so.rule_profile_points = 40;
  const RunSignalExtras x = run_signal_extras(study.runs[1], runs[1], o, so, cache);
  ASSERT_EQ(x.profile_hi_hz.size(), 40u);
  ASSERT_EQ(x.profile_rsd_percent.size(), o.filters.size());
  EXPECT_DOUBLE_EQ(x.profile_lo_hz, o.grid.paper_lo_hz);
  EXPECT_DOUBLE_EQ(x.profile_hi_hz.front(), kRuleMinWidthRatio * o.grid.paper_lo_hz);
  EXPECT_DOUBLE_EQ(x.profile_hi_hz.back(), o.grid.hi_max_hz);
  EXPECT_TRUE(x.lines.has_value());
  EXPECT_FALSE(x.block_rsd_percent.empty());
  auto direct = [&](std::size_t f, double hi) {
    const auto F = band_pass(runs[1].load_N, runs[1].sample_rate_hz, {o.grid.paper_lo_hz, hi}, o.filters[f],
                             o.butterworth, cache);
    return rsd_percent_of_bed_weight(standard_deviation(F), runs[1].bed_weight_N);
  };
  for (std::size_t f = 0; f < o.filters.size(); ++f) {
    EXPECT_DOUBLE_EQ(profile_rsd_percent(x, f, x.profile_hi_hz[7]), direct(f, x.profile_hi_hz[7]));
    // 10 rpm: the bed tone at 31/60 Hz and the wobble at 1/3 Hz, both far below 4.2 Hz: a flat profile.
    EXPECT_NEAR(profile_rsd_percent(x, f, 4.2), direct(f, 4.2), 0.01 * direct(f, 4.2));
  }
  EXPECT_TRUE(std::isnan(profile_rsd_percent(x, 0, 0.1)));
  EXPECT_TRUE(std::isnan(profile_rsd_percent(x, 0, 2 * o.grid.hi_max_hz)));
  EXPECT_TRUE(std::isnan(profile_rsd_percent(x, o.filters.size(), 4.2)));
  so.rule_profile_points = 1;
  EXPECT_THROW(run_signal_extras(study.runs[1], runs[1], o, so, cache), std::invalid_argument);
  // A control keeps nothing of its signals: the summary reads only its band metrics.
  StudyRun control = runs[1];
  control.is_control = true;
  const RunEvaluation ce = evaluate_study_run(control, o, make_band_grid(o.grid), cache);
  const RunSignalExtras cx = run_signal_extras(ce.info, control, o, SeedSummaryOptions{}, cache);
  EXPECT_FALSE(cx.lines.has_value());
  EXPECT_TRUE(cx.profile_hi_hz.empty());
}

}  // namespace
}  // namespace vgdr::dsp
