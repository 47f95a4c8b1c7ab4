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

std::vector<std::string> warnings_for(double flow_index_percent, double dilation_target_percent,
                                      const std::vector<CalibrationRunResult>& runs = design_runs()) {
  const Scenario base = default_scenario();
  CalibrationTargets t;
  t.flow_index = ValueTarget{flow_index_percent, 0.05};
  t.dilation_percent = ValueTarget{dilation_target_percent, 0.5};
  t.speeds_rpm.assign(std::begin(kSpeeds_rpm), std::end(kSpeeds_rpm));
  CalibrationOptions o;
  o.fit_mu_pp = true;
  o.profile_points = 401;
  const CalibrationModelInput in{base, t, {4.0, 24.0}, {0.3, 0.6}, o};
  return design_warnings(in, runs);
}

std::string joined(const std::vector<std::string>& w) {
  std::string s;
  for (const std::string& x : w) s += x + "\n";
  return s;
}

TEST(CalibrationKMuWarnings, TargetsInsideTheBoxGiveNone) {
  // The flow index and the dilation of the point K = 12, mu_s_pp = 0.4: both reached inside the box.
  const double k = 12.0, mu = 0.4;
  double fi = 0.0;
  for (double rpm : kSpeeds_rpm) fi += rsd_percent(k, mu, rpm) / 4.0;
  EXPECT_EQ(joined(warnings_for(fi, dilation_percent(k, mu))), "");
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
  double fi = 0.0;
  for (double rpm : kSpeeds_rpm) fi += rsd_percent(k, mu, rpm) / 4.0;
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
  CalibrationTargets t;
  double fi = 0.0;
  for (double rpm : kSpeeds_rpm) fi += rsd_percent(k, mu, rpm) / 4.0;
  t.flow_index = ValueTarget{fi, 0.05};
  t.dilation_percent = ValueTarget{dilation_percent(k, mu), 0.5};
  t.speeds_rpm.assign(std::begin(kSpeeds_rpm), std::end(kSpeeds_rpm));
  CalibrationOptions o;
  o.fit_mu_pp = true;
  o.profile_points = 401;
  const Scenario base = default_scenario();
  const CalibrationModelInput in{base, t, {4.0, 24.0}, {0.3, 0.6}, o};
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

}  // namespace
}  // namespace vgdr::scenarios
