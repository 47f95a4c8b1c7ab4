// The warnings of `vgdr calibrate --fit mu_pp` (scenarios/studies/calibration_model.h) on constructed
// design runs whose surrogates are exact: RSD and dilation linear in ln K and mu_s_pp (which the
// design columns' piecewise-linear surrogates reproduce), the dilation falling with friction as in
// vgdr's beds (docs/validation.md, "Friction calibration").
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "dsp/format.h"
#include "scenarios/schema/scenario.h"
#include "scenarios/studies/calibration_model.h"

namespace vgdr::scenarios {
namespace {
using ::testing::HasSubstr;

constexpr double kSpeeds_rpm[] = {5.0, 10.0, 15.0, 20.0};

double rsd_percent(double k, double mu, double rpm) { return 1.0 + 0.5 * std::log(k) + 2.0 * mu + 0.05 * rpm; }
double dilation_percent(double k, double mu) { return 5.0 + 3.0 * std::log(k) - 10.0 * mu; }

// The first batch of a 5 x 3 design over K in [4, 24] and mu_s_pp in [0.3, 0.6], 3 seeds, 4 speeds,
// with a seed-to-seed spread of +-0.01 %.
std::vector<CalibrationRunResult> design_runs() {
  std::vector<CalibrationRunResult> runs;
  for (double k : {4.0, 6.26, 9.8, 15.3, 24.0})
    for (double mu : {0.3, 0.45, 0.6})
      for (double rpm : kSpeeds_rpm)
        for (int seed = 1; seed <= 3; ++seed) {
          CalibrationRunResult r;
          r.name = "run";
          r.K = k;
          r.mu_s_pp = mu;
          r.speed_rpm = rpm;
          r.seed = seed;
          r.rsd_percent = rsd_percent(k, mu, rpm) + 0.01 * (seed - 2);
          r.rsd_se_percent = 0.02;
          r.dilation_percent = dilation_percent(k, mu) + 0.01 * (seed - 2);
          runs.push_back(r);
        }
  return runs;
}

// The flow index of the constructed responses at (k, mu) [%].
double flow_index_at(double k, double mu) {
  double fi = 0.0;
  for (double rpm : kSpeeds_rpm) fi += rsd_percent(k, mu, rpm) / 4.0;
  return fi;
}

// A calibration of K and mu_s_pp against a flow index and a dilation (SEs 0.05 and 0.5 %) over the
// design box K in [4, 24] x mu_s_pp in [0.3, 0.6]; input() refers to the members.
struct KMuCalibration {
  Scenario base = default_scenario();
  CalibrationTargets targets;
  CalibrationOptions options;
  KMuCalibration(double flow_index_percent, double dilation_target_percent) {
    targets.flow_index = ValueTarget{flow_index_percent, 0.05};
    targets.dilation_percent = ValueTarget{dilation_target_percent, 0.5};
    targets.speeds_rpm.assign(std::begin(kSpeeds_rpm), std::end(kSpeeds_rpm));
    options.fit_mu_pp = true;
    options.profile_points = 401;
  }
  CalibrationModelInput input() const { return {base, targets, {4.0, 24.0}, {0.3, 0.6}, options}; }
};

std::vector<std::string> warnings_for(double flow_index_percent, double dilation_target_percent,
                                      const std::vector<CalibrationRunResult>& runs = design_runs()) {
  const KMuCalibration c(flow_index_percent, dilation_target_percent);
  return design_warnings(c.input(), runs);
}

std::string joined(const std::vector<std::string>& w) {
  std::string s;
  for (const std::string& x : w) s += x + "\n";
  return s;
}

TEST(CalibrationKMuWarnings, TargetsInsideTheBoxGiveNone) {
  // The flow index and the dilation of the point K = 12, mu_s_pp = 0.4: both reached inside the box.
  const double k = 12.0, mu = 0.4;
  EXPECT_EQ(joined(warnings_for(flow_index_at(k, mu), dilation_percent(k, mu))), "");
}

TEST(CalibrationKMuWarnings, ADilationNoPointReachesIsNamedWithTheNearestAndTheFitOnTheEdge) {
  // The dilation's greatest value in the box is at K = 24, mu_s_pp = 0.3: 5 + 3 ln 24 - 3 = 11.53 %;
  // a target of 21 % lies above it, so the fit goes to the least friction the range allows.
  const double most = dilation_percent(24.0, 0.3);
  const std::string w = joined(warnings_for(3.0, 21.0));
  EXPECT_THAT(w, HasSubstr("--target-dilation-percent 21 % is above what any (K, mu_s_pp) in [4, 24] x [0.3, 0.6] "
                           "(the surrogate) gives: the nearest achievable is " +
                           format_number(most, 4) + " % at K = 24, mu_s_pp = 0.3"));
  EXPECT_THAT(w, HasSubstr("lies on the lower end of --mu-range (mu_s_pp = 0.3)"));
  EXPECT_THAT(w, ::testing::Not(HasSubstr("--target-flow-index")));  // 3 % is reached in the box
}

TEST(CalibrationKMuWarnings, AFlowIndexAboveEveryPointIsNamedWithTheNearest) {
  double most = 0.0;
  for (double rpm : kSpeeds_rpm) most += rsd_percent(24.0, 0.6, rpm) / 4.0;
  const std::string w = joined(warnings_for(most + 1.0, 8.0));
  EXPECT_THAT(w, HasSubstr("--target-flow-index " + format_number(most + 1.0, 4) + " % is above what any (K, mu_s_pp)"));
  EXPECT_THAT(w, HasSubstr("the nearest achievable is " + format_number(most, 4) + " % at K = 24, mu_s_pp = 0.6"));
}

TEST(CalibrationKMuWarnings, AnRsdThatFallsWithKIsNamedWithTheWorstPointTheMonotoneFitMisses) {
  // The RSD falls by 1 % at the largest K at every friction and speed (a strongly cohesive small bed
  // turning as a solid body): each column's monotone fit pools K = 15.3 and 24 and misses both by far
  // more than 4 pooled SE (the seeds scatter by 0.01 %). The dilation's columns follow their points.
  std::vector<CalibrationRunResult> runs = design_runs();
  for (CalibrationRunResult& r : runs)
    if (r.K == 24.0) r.rsd_percent -= 1.0;
  const double k = 12.0, mu = 0.4;
  const double fi = flow_index_at(k, mu);
  const std::string w = joined(warnings_for(fi, dilation_percent(k, mu), runs));
  EXPECT_THAT(w, HasSubstr("at 5 rpm the monotone fit misses the design point K = "));
  EXPECT_THAT(w, HasSubstr("more point(s) by more than 4 SE: the mean RSD falls with K there"));
  EXPECT_THAT(w, HasSubstr("at 20 rpm the monotone fit misses"));
  EXPECT_EQ(joined(warnings_for(fi, dilation_percent(k, mu))), "") << "the design's own runs pass";
}

TEST(CalibrationKMuFit, RecoversAKnownPointInsideTheBoxWithIntervalsAroundItAndRefinesItsColumns) {
  // Targets made at K = 12, mu_s_pp = 0.4 (between the design's columns 0.3 and 0.45): the column
  // surrogates are exact for these responses, so the fit gives the point back.
  const double k = 12.0, mu = 0.4;
  const KMuCalibration c(flow_index_at(k, mu), dilation_percent(k, mu));
  const CalibrationModelInput in = c.input();
  const CalibrationReport r = calibration_report(in, design_runs());
  EXPECT_NEAR(r.K.best, k, 0.05 * k);
  ASSERT_TRUE(r.mu_s_pp.has_value());
  EXPECT_NEAR(r.mu_s_pp->best, mu, 0.01);
  EXPECT_LE(r.K.lo, k);
  EXPECT_GE(r.K.hi, k);
  EXPECT_LE(r.mu_s_pp->lo, mu);
  EXPECT_GE(r.mu_s_pp->hi, mu);
  // The second batch: the default 3 K values inside the design interval around the estimate (9.8 .. 15.3),
  // on both columns beside mu = 0.4 (0.3 and 0.45: the fit is 2/3 of the way from one to the other).
  const auto refined = refined_points(in, design_runs());
  ASSERT_EQ(refined.size(), 6u);
  for (const auto& [rk, rmu] : refined) {
    EXPECT_GT(rk, 9.8);
    EXPECT_LT(rk, 15.3);
    ASSERT_TRUE(rmu.has_value());
    EXPECT_TRUE(*rmu == 0.3 || *rmu == 0.45) << *rmu;
  }
}

TEST(CalibrationPlots, AFlowIndexTargetGetsItsOwnLineTheMeanOfTheSpeedsWithTheTarget) {
  // Against a flow index the per-speed lines have no target; the flow-index line has it, and its points
  // and curve are the speeds' means (the constructed RSD is linear in rpm: the mean is the 12.5 rpm value).
  const double k = 12.0, mu = 0.4;
  const double fi = flow_index_at(k, mu);
  const KMuCalibration c(fi, dilation_percent(k, mu));
  const CalibrationReport r = calibration_report(c.input(), design_runs());
  ASSERT_EQ(r.rsd_plot.size(), 5u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_FALSE(r.rsd_plot[i].target.has_value()) << r.rsd_plot[i].label;
  const PlotCurve& line = r.rsd_plot.back();
  EXPECT_EQ(line.label, "flow index");
  EXPECT_TRUE(line.summary);
  ASSERT_TRUE(line.target && line.target_se);
  EXPECT_DOUBLE_EQ(*line.target, fi);
  EXPECT_DOUBLE_EQ(*line.target_se, 0.05);
  // The RSD's points are the design column nearest the fitted mu (0.45; the fit is 0.4).
  ASSERT_EQ(line.K.size(), 5u);
  for (std::size_t j = 0; j < line.K.size(); ++j) {
    EXPECT_NEAR(line.mean[j], rsd_percent(line.K[j], 0.45, 12.5), 1e-9) << line.K[j];
    EXPECT_NEAR(line.se[j], std::sqrt(4.0) * r.rsd_plot[0].se[j] / 4.0, 1e-12);
  }
  // Its curve, at the fitted mu, passes through the target at the fitted K.
  ASSERT_EQ(line.curve.size(), line.curve_K.size());
  std::size_t nearest = 0;
  for (std::size_t j = 0; j < line.curve_K.size(); ++j)
    if (std::abs(std::log(line.curve_K[j] / r.K.best)) < std::abs(std::log(line.curve_K[nearest] / r.K.best))) nearest = j;
  EXPECT_NEAR(line.curve[nearest], fi, 0.01);
}

TEST(CalibrationPlots, WithFrictionTheDilationHasALinePerDesignColumnAndOneAtTheFitWithTheTarget) {
  const double k = 12.0, mu = 0.4;
  KMuCalibration c(flow_index_at(k, mu), dilation_percent(k, mu));
  CalibrationTargets& t = c.targets;  // per-speed targets in place of the flow index
  t.flow_index.reset();
  t.per_speed = {{5.0, rsd_percent(k, mu, 5.0), 0.05, "a.csv"}, {10.0, rsd_percent(k, mu, 10.0), 0.05, "b.csv"},
                 {15.0, rsd_percent(k, mu, 15.0), 0.05, "c.csv"}, {20.0, rsd_percent(k, mu, 20.0), 0.05, "d.csv"}};
  const CalibrationReport r = calibration_report(c.input(), design_runs());
  // per-speed targets: no flow-index line, each speed its own target with its SE
  ASSERT_EQ(r.rsd_plot.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(r.rsd_plot[i].target.has_value());
    EXPECT_DOUBLE_EQ(*r.rsd_plot[i].target, t.per_speed[i].rsd_percent);
    EXPECT_DOUBLE_EQ(*r.rsd_plot[i].target_se, 0.05);
  }
  ASSERT_EQ(r.dilation_plot.size(), 4u);  // three design columns, then the fit
  const double columns[] = {0.3, 0.45, 0.6};
  for (std::size_t c = 0; c < 3; ++c) {
    const PlotCurve& line = r.dilation_plot[c];
    EXPECT_FALSE(line.summary);
    EXPECT_FALSE(line.target.has_value());
    ASSERT_EQ(line.K.size(), 5u) << line.label;
    for (std::size_t j = 0; j < line.K.size(); ++j)
      EXPECT_NEAR(line.mean[j], dilation_percent(line.K[j], columns[c]), 1e-9) << line.label << " K " << line.K[j];
  }
  const PlotCurve& fit = r.dilation_plot.back();
  EXPECT_TRUE(fit.summary);
  EXPECT_TRUE(fit.K.empty());
  ASSERT_TRUE(fit.target.has_value());
  EXPECT_DOUBLE_EQ(*fit.target, dilation_percent(k, mu));
  ASSERT_FALSE(fit.curve.empty());
  // the surrogate is exact: along the fitted friction it is the constructed dilation
  for (std::size_t j = 0; j < fit.curve.size(); j += 50)
    EXPECT_NEAR(fit.curve[j], dilation_percent(fit.curve_K[j], r.mu_s_pp->best), 1e-6);
}

TEST(CalibrationPlots, TheSpecDrawsPointsFitAndDashedTargetPerLineTheSummaryInBlackAndTheFittedK) {
  PlotCurve speed{"5 rpm", {4.0, 24.0}, {1.0, 3.0}, {0.1, 0.2}, {4.0, 24.0}, {1.0, 3.0}, 2.0, 0.05, false};
  PlotCurve fi{"flow index", {4.0, 24.0}, {1.5, 3.5}, {0.1, 0.1}, {4.0, 24.0}, {1.5, 3.5}, 2.5, std::nullopt, true};
  const FittedValue K{10.0, 8.0, 12.0, false, false};
  const PlotSpec spec = calibration_plot_spec({speed, fi}, K, "t", "y");
  ASSERT_EQ(spec.series.size(), 7u);  // 2 x (runs, fit, target) + fitted K
  EXPECT_EQ(spec.series[0].title, "5 rpm: runs");
  EXPECT_EQ(spec.series[0].y_error, speed.se);
  EXPECT_EQ(spec.series[2].title, "5 rpm: target 2 % +- 0.05 %");
  EXPECT_EQ(spec.series[2].dash_type, 2);
  EXPECT_EQ(spec.series[2].color, spec.series[0].color);
  EXPECT_NE(spec.series[0].color, "#000000");
  EXPECT_EQ(spec.series[3].color, "#000000");
  EXPECT_EQ(spec.series[5].title, "flow index: target 2.5 %");
  EXPECT_EQ(spec.series[6].title, "fitted K = 10");
  EXPECT_EQ(spec.series[6].x, (std::vector<double>{10.0, 10.0}));
  ASSERT_EQ(spec.series[6].y.size(), 2u);  // spans the points' error bars, the curves and the targets
  EXPECT_NEAR(spec.series[6].y[0], 0.9, 1e-12);
  EXPECT_NEAR(spec.series[6].y[1], 3.6, 1e-12);
  ASSERT_EQ(spec.shaded_x_bands.size(), 1u);
  EXPECT_EQ(spec.shaded_x_bands[0], (std::pair<double, double>{8.0, 12.0}));
  ASSERT_TRUE(spec.x_range.has_value());
  EXPECT_EQ(*spec.x_range, (std::pair<double, double>{4.0, 24.0}));
}

TEST(CalibrationPlots, TheFlowIndexLineKeepsOnlyTheKValuesEverySpeedHas) {
  PlotCurve a{"5 rpm", {4.0, 8.0, 16.0}, {1.0, 2.0, 3.0}, {0.3, 0.3, 0.3}, {4.0, 16.0}, {1.0, 3.0}, {}, {}, false};
  PlotCurve b{"10 rpm", {4.0, 16.0}, {2.0, 4.0}, {0.4, 0.4}, {4.0, 16.0}, {2.0, 5.0}, {}, {}, false};
  const PlotCurve fi = flow_index_line({a, b}, ValueTarget{2.5, 0.1});
  EXPECT_EQ(fi.K, (std::vector<double>{4.0, 16.0}));
  EXPECT_EQ(fi.mean, (std::vector<double>{1.5, 3.5}));
  EXPECT_NEAR(fi.se[0], 0.25, 1e-12);  // sqrt(0.3^2 + 0.4^2) / 2
  EXPECT_EQ(fi.curve, (std::vector<double>{1.5, 4.0}));
  EXPECT_THROW(flow_index_line({}, ValueTarget{2.5, 0.1}), std::invalid_argument);
}

}  // namespace
}  // namespace vgdr::scenarios
