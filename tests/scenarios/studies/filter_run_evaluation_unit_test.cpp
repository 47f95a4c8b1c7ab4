// filter_evaluation.json (scenarios/studies/filter_run_evaluation.h): a run's analysis kept in place of
// its record round-trips exactly, NaN and infinities included, and the study assembled from kept
// evaluations is the study made from the records; a file of another analysis or run is stale, the
// empty drum's RSD reference is applied on reading, a damaged file is an error naming it.
#include "scenarios/studies/filter_run_evaluation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "tests/dsp/filter_study_seeds_fixture.h"
#include "tests/scenarios/cli_test_util.h"

namespace vgdr::scenarios {
namespace {
using nlohmann::json;
using testing::read_text;

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

dsp::StudyRunSpec spec_of(const dsp::StudyRun& r) {
  dsp::StudyRunSpec s;
  s.material = r.material;
  s.seed = r.seed;
  s.is_control = r.is_control;
  s.bed_weight_N = r.bed_weight_N;
  s.structure = r.structure;
  return s;
}

struct Fixture {
  std::vector<dsp::StudyRun> runs = dsp::test::seed_study_runs(0.3, 0.15);
  dsp::FilterStudyOptions options = dsp::test::seed_study_grid();
  dsp::SeedSummaryOptions seeds;
  dsp::FftPlanCache cache;
  StoredRunEvaluation evaluate(const dsp::StudyRun& run) {
    StoredRunEvaluation s{dsp::evaluate_study_run(run, options, dsp::make_band_grid(options.grid), cache), {}};
    s.signals = dsp::run_signal_extras(s.evaluation.info, run, options, seeds, cache);
    return s;
  }
};

TEST(FilterRunEvaluation, RoundTripsExactlyAndTheStudyFromKeptEvaluationsIsTheStudyFromTheRecords) {
  Fixture f;
  std::vector<dsp::RunEvaluation> kept;
  std::vector<dsp::RunSignalExtras> kept_signals;
  for (const dsp::StudyRun& run : f.runs) {
    const StoredRunEvaluation s = f.evaluate(run);
    const json key = filter_evaluation_key(f.options, f.seeds, spec_of(run));
    const StoredRunEvaluation back = stored_evaluation_from_json(json::parse(filter_evaluation_json(key, s).dump()));
    ASSERT_EQ(back.evaluation.metrics.size(), s.evaluation.metrics.size());
    for (std::size_t i = 0; i < s.evaluation.metrics.size(); ++i) {
      const dsp::BandMetrics &a = s.evaluation.metrics[i], &b = back.evaluation.metrics[i];
      EXPECT_EQ(a.band.lo_hz, b.band.lo_hz);
      EXPECT_EQ(a.filter, b.filter);
      EXPECT_TRUE(same(a.rsd_load_percent, b.rsd_load_percent));
      EXPECT_TRUE(same(a.frame_leakage_db, b.frame_leakage_db)) << a.frame_leakage_db;  // -inf where no bin is kept
      EXPECT_TRUE(same(a.wobble_residual_fraction, b.wobble_residual_fraction));
    }
    EXPECT_EQ(back.evaluation.info.label, s.evaluation.info.label);
    EXPECT_EQ(back.evaluation.info.speed_rpm, s.evaluation.info.speed_rpm);
    EXPECT_EQ(back.evaluation.info.truth_peak_hz, s.evaluation.info.truth_peak_hz);
    ASSERT_TRUE(back.signals.lines.has_value());
    EXPECT_EQ(back.signals.lines->rsd_notched_percent, s.signals.lines->rsd_notched_percent);
    EXPECT_EQ(back.signals.block_rsd_percent, s.signals.block_rsd_percent);
    EXPECT_EQ(back.signals.profile_hi_hz, s.signals.profile_hi_hz);
    EXPECT_EQ(back.signals.profile_rsd_percent, s.signals.profile_rsd_percent);
    kept.push_back(back.evaluation);
    kept_signals.push_back(back.signals);
  }
  const dsp::StudyResult direct = dsp::run_filter_study(f.runs, f.options, f.cache);
  const dsp::StudyResult from_kept = dsp::assemble_filter_study(f.options, kept);
  EXPECT_EQ(from_kept.ranking, direct.ranking);
  const dsp::SeedStudySummary a = dsp::summarize_over_seeds(direct, f.runs, f.seeds, f.cache);
  const dsp::SeedStudySummary b = dsp::summarize_over_seeds(from_kept, kept_signals, f.seeds);
  ASSERT_EQ(a.flow_index.size(), b.flow_index.size());
  ASSERT_FALSE(a.flow_index.empty());
  for (std::size_t i = 0; i < a.flow_index.size(); ++i) {
    EXPECT_EQ(a.flow_index[i].choice, b.flow_index[i].choice);
    EXPECT_TRUE(same(a.flow_index[i].flow_index_percent.mean, b.flow_index[i].flow_index_percent.mean))
        << a.flow_index[i].choice;
  }
  ASSERT_EQ(a.groups.size(), b.groups.size());
  for (std::size_t i = 0; i < a.groups.size(); ++i) {
    EXPECT_EQ(a.groups[i].best.band_index, b.groups[i].best.band_index);
    EXPECT_TRUE(same(a.groups[i].line_share.mean, b.groups[i].line_share.mean));
    EXPECT_TRUE(same(a.groups[i].block_rsd_cv.mean, b.groups[i].block_rsd_cv.mean));
  }
}

TEST(FilterRunEvaluation, IsReadBackUnderItsKeyWithTheBedWeightOfAControlAppliedAndStaleOtherwise) {
  Fixture f;
  testing::TempDir tmp;
  dsp::StudyRun control = f.runs[0];
  control.is_control = true;
  const StoredRunEvaluation c = f.evaluate(control);
  const json key = filter_evaluation_key(f.options, f.seeds, spec_of(control));
  write_filter_evaluation(tmp.path(), key, c);
  const auto same_weight = read_filter_evaluation(tmp.path(), key, control.bed_weight_N);
  ASSERT_TRUE(same_weight.has_value());
  EXPECT_EQ(same_weight->evaluation.metrics[3].rsd_load_percent, c.evaluation.metrics[3].rsd_load_percent);
  // Another RSD reference: what evaluating with it gives, bit for bit.
  dsp::StudyRun heavier = control;
  heavier.bed_weight_N = 2.5 * control.bed_weight_N;
  const StoredRunEvaluation h = f.evaluate(heavier);
  const auto rescaled = read_filter_evaluation(tmp.path(), key, heavier.bed_weight_N);
  ASSERT_TRUE(rescaled.has_value());
  for (std::size_t i = 0; i < h.evaluation.metrics.size(); ++i) {
    EXPECT_TRUE(same(rescaled->evaluation.metrics[i].rsd_load_percent, h.evaluation.metrics[i].rsd_load_percent));
    EXPECT_TRUE(same(rescaled->evaluation.metrics[i].rsd_truth_band_percent, h.evaluation.metrics[i].rsd_truth_band_percent));
  }
  EXPECT_EQ(rescaled->evaluation.info.bed_weight_N, heavier.bed_weight_N);
  // Another analysis or another run: stale.
  dsp::FilterStudyOptions other = f.options;
  other.grid.hi_count += 1;
  EXPECT_FALSE(read_filter_evaluation(tmp.path(), filter_evaluation_key(other, f.seeds, spec_of(control)),
                                      control.bed_weight_N));
  dsp::StudyRunSpec seed2 = spec_of(control);
  seed2.seed = 2;
  EXPECT_FALSE(read_filter_evaluation(tmp.path(), filter_evaluation_key(f.options, f.seeds, seed2), control.bed_weight_N));
  // A cohesive run's signal extras hold its RSDs: another bed weight is stale, not rescaled.
  const StoredRunEvaluation bed = f.evaluate(f.runs[1]);
  const json bed_key = filter_evaluation_key(f.options, f.seeds, spec_of(f.runs[1]));
  write_filter_evaluation(tmp.path(), bed_key, bed);
  EXPECT_TRUE(read_filter_evaluation(tmp.path(), bed_key, f.runs[1].bed_weight_N));
  EXPECT_FALSE(read_filter_evaluation(tmp.path(), bed_key, 2 * f.runs[1].bed_weight_N));
  EXPECT_FALSE(read_filter_evaluation(tmp / "nowhere", bed_key, 1.0)) << "no file: nothing kept";
  // A damaged file: an error naming it.
  json damaged = json::parse(read_text(tmp / kFilterEvaluationFile));
  damaged["metrics"].erase("sd_load_N");
  std::ofstream(tmp / kFilterEvaluationFile) << damaged.dump();
  try {
    read_filter_evaluation(tmp.path(), bed_key, f.runs[1].bed_weight_N);
    FAIL() << "a damaged file was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(kFilterEvaluationFile), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sd_load_N"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vgdr::scenarios
