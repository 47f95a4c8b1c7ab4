// The statistics of `vgdr calibrate` (scenarios/studies/calibration_fit.h): target parsing, the
// design, seed means, the isotonic fit and its inversion, chi-square, the 68 % interval, the refined
// design and the quadratic surrogate.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenarios/studies/calibration_fit.h"

namespace vgdr::scenarios {
namespace {

TEST(CalibrationTargets, ParsesSpeedRsdAndOptionalSe) {
  const std::vector<RsdTarget> t = parse_target_rsd("10:2.5,5:2:0.1");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].speed_rpm, 5.0);  // sorted by speed
  EXPECT_EQ(t[0].rsd_percent, 2.0);
  EXPECT_EQ(t[0].se_percent, 0.1);
  EXPECT_EQ(t[1].speed_rpm, 10.0);
  EXPECT_DOUBLE_EQ(t[1].se_percent, 0.05 * 2.5);  // the default relative SE
  TargetParseRules rules;
  rules.relative_se = 0.1;
  EXPECT_DOUBLE_EQ(parse_target_rsd("5:2,10:3", rules)[1].se_percent, 0.3);
}

TEST(CalibrationTargets, RefusesMalformedRepeatedAndSingleSpeeds) {
  for (const char* bad : {"5:2", "5:2,5:3", "5:2,x:3", "5:2,10", "5:-1,10:2", "5:1,10:2:0", "0:1,10:2", "5:1,61:2",
                          "5:1,10:nan", "5:1,10:2:3:4", ""}) {
    try {
      (void)parse_target_rsd(bad);
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--target-rsd"), std::string::npos) << e.what();
    }
  }
}

TEST(CalibrationTargets, ValueTargetWithAndWithoutSe) {
  const ValueTarget a = parse_value_target("2.4", "--target-flow-index");
  EXPECT_EQ(a.value, 2.4);
  EXPECT_DOUBLE_EQ(a.se, 0.12);
  const ValueTarget b = parse_value_target("11:0.5", "--target-dilation-percent");
  EXPECT_EQ(b.se, 0.5);
  for (const char* bad : {"", "-1", "2:0", "2:1:1", "inf", "abc"}) {
    try {
      (void)parse_value_target(bad, "--target-flow-index");
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--target-flow-index"), std::string::npos) << e.what();
    }
  }
}

TEST(CalibrationDesign, LogSpacedAndRounded) {
  const std::vector<double> k = log_spaced(1.0, 100.0, 3);
  ASSERT_EQ(k.size(), 3u);
  EXPECT_EQ(k[0], 1.0);
  EXPECT_NEAR(k[1], 10.0, 1e-12);
  EXPECT_EQ(k[2], 100.0);
  EXPECT_THROW((void)log_spaced(0.0, 1.0, 3), std::invalid_argument);
  EXPECT_EQ(round_significant(6.2549, 3), 6.25);
  EXPECT_EQ(round_significant(0.012345, 2), 0.012);
  EXPECT_EQ(round_significant(123.4, 2), 120.0);
}

TEST(CalibrationDesign, MeanAndSeOfSeeds) {
  const MeanSe m = mean_with_se({1.0, 2.0, 3.0});
  EXPECT_DOUBLE_EQ(m.mean, 2.0);
  EXPECT_DOUBLE_EQ(m.se, 1.0 / std::sqrt(3.0));  // sample SD 1 / sqrt(3)
  EXPECT_EQ(m.n, 3);
  const MeanSe one = mean_with_se({2.0}, 0.2);  // one run: its record-length SE alone
  EXPECT_DOUBLE_EQ(one.se, 0.2);
  EXPECT_DOUBLE_EQ(mean_with_se({1.0, 3.0}, 0.5).se, 1.0);  // seed SE sqrt(2) / sqrt(2) = 1 > 0.5
  EXPECT_DOUBLE_EQ(mean_with_se({2.0, 2.0}, 0.3).se, 0.3);   // seeds that agree: the record SE
}

TEST(CalibrationMonotoneFit, PoolsAdjacentViolatorsWithWeights) {
  EXPECT_EQ(isotonic_increasing({1, 3, 2, 4}, {1, 1, 1, 1}), (std::vector<double>{1, 2.5, 2.5, 4}));
  // A heavier point pulls the pooled value towards itself: (3 * 1 + 2 * 3) / 4 = 2.25.
  EXPECT_EQ(isotonic_increasing({1, 3, 2, 4}, {1, 1, 3, 1}), (std::vector<double>{1, 2.25, 2.25, 4}));
  EXPECT_EQ(isotonic_increasing({3, 2, 1}, {1, 1, 1}), (std::vector<double>{2, 2, 2}));
  const std::vector<double> already{0.5, 1, 1, 7};
  EXPECT_EQ(isotonic_increasing(already, {1, 2, 3, 4}), already);
}

TEST(CalibrationMonotoneFit, CurveIsNonDecreasingAndInterpolatesInLogK) {
  const MonotoneCurve c = monotone_fit({{10.0, {3.0, 0.1, 2}}, {1.0, {1.0, 0.1, 2}}, {100.0, {2.8, 0.1, 2}}});
  ASSERT_EQ(c.K, (std::vector<double>{1, 10, 100}));
  EXPECT_DOUBLE_EQ(c.rsd[0], 1.0);
  EXPECT_DOUBLE_EQ(c.rsd[1], 2.9);  // 10 and 100 pooled
  EXPECT_DOUBLE_EQ(c.rsd[2], 2.9);
  EXPECT_NEAR(c.se[1], 0.1 / std::sqrt(2.0), 1e-15);  // a pooled block of two: SE / sqrt 2
  EXPECT_DOUBLE_EQ(c.se[0], 0.1);
  // Half-way in log K between 1 and 10 (K = sqrt 10): half-way in RSD.
  EXPECT_NEAR(c.at(std::sqrt(10.0)).first, 1.95, 1e-12);
  EXPECT_DOUBLE_EQ(c.at(0.5).first, 1.0);  // clamped
  EXPECT_THROW((void)monotone_fit({{1.0, {1, 0.1, 1}}}), std::invalid_argument);
  EXPECT_THROW((void)monotone_fit({{0.0, {1, 0.1, 1}}, {1.0, {2, 0.1, 1}}}), std::invalid_argument);
}

TEST(CalibrationChi2, TermsCombineTargetAndModelSe) {
  EXPECT_DOUBLE_EQ(chi2_term(3.0, 0.3, 2.0, 0.4), 1.0 / 0.25);
  EXPECT_THROW((void)chi2_term(1, 0, 1, 0), std::invalid_argument);
  const MonotoneCurve a = monotone_fit({{1.0, {1.0, 0.1, 3}}, {10.0, {2.0, 0.1, 3}}});
  const MonotoneCurve b = monotone_fit({{1.0, {2.0, 0.1, 3}}, {10.0, {4.0, 0.1, 3}}});
  const std::vector<RsdTarget> t{{5, 1.5, 0.1, ""}, {10, 3.0, 0.1, ""}};
  // At K = sqrt 10 both curves are half-way: exactly on both targets.
  EXPECT_NEAR(chi2_per_speed({a, b}, t, std::sqrt(10.0)), 0.0, 1e-20);
  EXPECT_DOUBLE_EQ(chi2_per_speed({a, b}, t, 1.0), 0.25 / 0.02 + 1.0 / 0.02);
  // Flow index: mean of the curves 1.5 at K = 1 against 2.25 +- 0.1; model SE sqrt(0.02) / 2.
  EXPECT_DOUBLE_EQ(chi2_flow_index({a, b}, {2.25, 0.1}, 1.0), 0.75 * 0.75 / (0.02 / 4 + 0.01));
}

TEST(CalibrationInterval, DeltaChi2OneOnAParabola) {
  std::vector<double> x, chi2;
  for (int i = 0; i <= 400; ++i) {
    x.push_back(i * 0.025);  // 0 .. 10
    chi2.push_back(2.0 + (x.back() - 4.0) * (x.back() - 4.0) / (0.5 * 0.5));
  }
  const ProfileEstimate e = profile_estimate(x, chi2);
  EXPECT_DOUBLE_EQ(e.best, 4.0);
  EXPECT_DOUBLE_EQ(e.chi2_min, 2.0);
  EXPECT_NEAR(e.lo, 3.5, 1e-3);  // chi2 = min + 1 at best -+ sigma
  EXPECT_NEAR(e.hi, 4.5, 1e-3);
  EXPECT_FALSE(e.lo_open);
  EXPECT_FALSE(e.hi_open);
  // A profile that stays low to the right end: the interval is open there.
  const ProfileEstimate open = profile_estimate({1, 2, 3, 4}, {5, 0.1, 0.5, 0.9});
  EXPECT_EQ(open.best, 2.0);
  EXPECT_TRUE(open.hi_open);
  EXPECT_EQ(open.hi, 4.0);
  EXPECT_FALSE(open.lo_open);
  EXPECT_NEAR(open.lo, 2.0 - 1.0 / 4.9, 1e-12);  // 1.1 crossed between (1, 5) and (2, 0.1)
}

TEST(CalibrationInterval, RecoversAKnownKFromSyntheticCurves) {
  // RSD = a + b ln K per speed, sampled at five design points; targets from K = 6.
  const std::vector<double> design = log_spaced(1.0, 30.0, 5);
  std::vector<MonotoneCurve> curves;
  std::vector<RsdTarget> targets;
  for (double b : {0.5, 1.0}) {
    std::vector<DesignPoint> pts;
    for (double k : design) pts.push_back({k, {1.0 + b * std::log(k), 0.05, 3}});
    curves.push_back(monotone_fit(pts));
    targets.push_back({5.0 * b, 1.0 + b * std::log(6.0), 0.05, ""});
  }
  const Profile p = log_profile([&](double k) { return chi2_per_speed(curves, targets, k); }, 1.0, 30.0, 2001);
  const ProfileEstimate e = profile_estimate(p.x, p.chi2);
  EXPECT_NEAR(e.best, 6.0, 0.05);
  EXPECT_LT(e.lo, 6.0);
  EXPECT_GT(e.hi, 6.0);
  const std::vector<double> refined = refined_design(design, e, 3, 3);
  ASSERT_FALSE(refined.empty());
  for (double k : refined) {  // strictly inside the design points that bracket the interval
    EXPECT_GT(k, design[1]);
    EXPECT_LT(k, design[3]);
    EXPECT_EQ(k, round_significant(k, 3));
  }
  EXPECT_EQ(achievable_rsd(curves[0]).first, curves[0].rsd.front());
}

TEST(CalibrationDesign, RefinedPointsAvoidTheDesign) {
  // The interval spans the whole design: the one refined point would fall on the middle design point.
  const ProfileEstimate all{4.47, 0.0, 1.0, 20.0, true, true};
  const std::vector<double> r = refined_design({1.0, 4.47, 20.0}, all, 1, 3);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0], round_significant(std::sqrt(4.4721 * 20.0), 3));
}

TEST(CalibrationMonotoneFit, FlagsSignificantFallsOnly) {
  const std::vector<DesignPoint> pts{{1.0, {2.0, 0.1, 2}}, {4.0, {1.9, 0.1, 2}}, {16.0, {1.2, 0.1, 2}}};
  const auto v = monotonicity_violations(pts);
  ASSERT_EQ(v.size(), 1u);  // 2.0 -> 1.9 is within 2 SE; 1.9 -> 1.2 is not
  EXPECT_EQ(v[0], (std::pair<double, double>{4.0, 16.0}));
}

TEST(CalibrationSurface, ColumnsFollowAFlatThenSteepResponseAndInterpolateLinearlyInFriction) {
  // Two columns: at mu 0.3 flat, then steep (the RSD towards the slab regime); at mu 0.6 one higher.
  auto y = [](double k, double mu) { return (k < 15.0 ? 3.0 + 0.01 * k : 3.15 + 0.5 * (k - 15.0)) + 2.0 * (mu - 0.3); };
  std::vector<ColumnPoint> pts;
  for (double mu : {0.3, 0.6})
    for (double k : {4.0, 9.8, 15.0, 19.0, 24.0}) pts.push_back({k, mu, {y(k, mu), 0.05, 3}});
  const ColumnSurface s = fit_column_surface(pts, true);
  ASSERT_EQ(s.mu, (std::vector<double>{0.3, 0.6}));
  // Through every point (a rising response is its own monotone fit), at the points' own SE ...
  for (const ColumnPoint& p : pts) {
    EXPECT_NEAR(s.at(std::log(p.K), p.mu_s_pp).first, p.value.mean, 1e-12) << p.K << " " << p.mu_s_pp;
    EXPECT_NEAR(s.at(std::log(p.K), p.mu_s_pp).second, 0.05, 1e-12);
  }
  // ... linear in ln K between them, and linear in mu between the columns, SEs in quadrature.
  const double t = (std::log(17.0) - std::log(15.0)) / (std::log(19.0) - std::log(15.0));
  const double at_03 = y(15.0, 0.3) + t * (y(19.0, 0.3) - y(15.0, 0.3));
  EXPECT_NEAR(s.at(std::log(17.0), 0.3).first, at_03, 1e-12);
  const auto [mid, mid_se] = s.at(std::log(17.0), 0.4);
  EXPECT_NEAR(mid, at_03 + (1.0 / 3.0) * 0.6, 1e-12);
  EXPECT_NEAR(mid_se, 0.05 * std::sqrt(4.0 / 9.0 + 1.0 / 9.0), 1e-12);
  EXPECT_NEAR(s.at(std::log(17.0), 0.9).first, s.at(std::log(17.0), 0.6).first, 1e-12) << "clamped to the columns";
  // The dilation falls again at the largest K: not forced monotone, the means as they are.
  std::vector<ColumnPoint> dil = pts;
  dil[4].value.mean = dil[9].value.mean = 1.0;
  EXPECT_NEAR(fit_column_surface(dil, false).at(std::log(24.0), 0.3).first, 1.0, 1e-12);
  EXPECT_GT(fit_column_surface(dil, true).at(std::log(24.0), 0.3).first, 1.0) << "the monotone fit pools the fall";
  // A column of one K, or one column, does not determine the surface.
  std::vector<ColumnPoint> lone = pts;
  lone.push_back({9.8, 0.45, {3.5, 0.05, 3}});
  EXPECT_THROW((void)fit_column_surface(lone, true), std::invalid_argument);
  EXPECT_THROW((void)fit_column_surface({pts.begin(), pts.begin() + 5}, true), std::invalid_argument);
}

TEST(CalibrationMinimum, BobyqaFindsTheMinimumInsideAndOnTheBox) {
  const auto bowl = [](double x, double y) { return (x - 1.0) * (x - 1.0) + 10.0 * (y - 0.4) * (y - 0.4) + 3.0; };
  const Minimum2 m = minimize_in_box(bowl, {0.0, 0.0}, {3.0, 1.0}, {2.5, 0.9});
  EXPECT_NEAR(m.x, 1.0, 1e-5);
  EXPECT_NEAR(m.y, 0.4, 1e-5);
  EXPECT_NEAR(m.f, 3.0, 1e-9);
  const Minimum2 edge = minimize_in_box(bowl, {2.0, 0.0}, {3.0, 1.0}, {2.5, 0.9});  // minimum outside: at x = 2
  EXPECT_NEAR(edge.x, 2.0, 1e-6);
  EXPECT_NEAR(edge.y, 0.4, 1e-5);
  EXPECT_DOUBLE_EQ(dynamic_friction(0.3, 0.1), 0.2);
  EXPECT_THROW((void)dynamic_friction(0.05, 0.1), std::invalid_argument);
}

TEST(CalibrationBox, ReachIsTheLeastAndGreatestValueOnTheGridWithWhereEachLies) {
  // y = 5 + 3 ln K - 10 mu: least at (K lo, mu hi), greatest at (K hi, mu lo), the box's corners.
  const auto plane = [](double u, double v) { return 5.0 + 3.0 * u - 10.0 * v; };
  const BoxReach r = reach_in_box(plane, {4.0, 24.0}, {0.3, 0.6});
  EXPECT_NEAR(r.lo, 5.0 + 3.0 * std::log(4.0) - 6.0, 1e-9);
  EXPECT_NEAR(r.hi, 5.0 + 3.0 * std::log(24.0) - 3.0, 1e-9);
  EXPECT_NEAR(r.k_at_lo, 4.0, 1e-9);
  EXPECT_NEAR(r.mu_at_lo, 0.6, 1e-12);
  EXPECT_NEAR(r.k_at_hi, 24.0, 1e-9);
  EXPECT_NEAR(r.mu_at_hi, 0.3, 1e-12);
  // An inner maximum lies on a grid point near it: (ln K - ln 10)^2 and (mu - 0.45)^2 with the grid's
  // 41 points per side (0.45 is one of them; ln 10 within half a step of one).
  const auto dome = [](double u, double v) { return -(u - std::log(10.0)) * (u - std::log(10.0)) - (v - 0.45) * (v - 0.45); };
  const BoxReach d = reach_in_box(dome, {4.0, 24.0}, {0.3, 0.6});
  EXPECT_NEAR(d.mu_at_hi, 0.45, 1e-12);
  EXPECT_NEAR(std::log(d.k_at_hi), std::log(10.0), 0.5 * std::log(6.0) / 40);
  EXPECT_THROW((void)reach_in_box(plane, {4.0, 4.0}, {0.3, 0.6}), std::invalid_argument);
  EXPECT_THROW((void)reach_in_box(plane, {4.0, 24.0}, {0.3, 0.6}, 1), std::invalid_argument);
}

TEST(CalibrationBox, EdgesTextNamesEveryEdgeThePointLiesOn) {
  EXPECT_EQ(box_edges_text(10.0, 0.45, {4.0, 24.0}, {0.3, 0.6}), "");
  EXPECT_EQ(box_edges_text(10.0, 0.3, {4.0, 24.0}, {0.3, 0.6}), "the lower end of --mu-range (mu_s_pp = 0.3)");
  EXPECT_EQ(box_edges_text(24.0, 0.6, {4.0, 24.0}, {0.3, 0.6}),
            "the upper end of --k-range (K = 24) and the upper end of --mu-range (mu_s_pp = 0.6)");
  EXPECT_EQ(box_edges_text(4.0 * (1 + 1e-9), 0.45, {4.0, 24.0}, {0.3, 0.6}), "the lower end of --k-range (K = 4)");
  EXPECT_EQ(box_edges_text(4.0 * 1.01, 0.45, {4.0, 24.0}, {0.3, 0.6}), "");  // 1 % inside is inside
}

}  // namespace
TEST(CalibrationSurface, PooledSeIsTheSeedsRelativeScatterOverAllPoints) {
  // Points {1, 3} and {4, 6, 8}: relative deviations (0.5^2 + 0.5^2) + ((1/3)^2 + 0 + (1/3)^2) over 1 + 2
  // degrees of freedom, scaled back by each mean; {5} adds nothing to the pool.
  const std::vector<std::vector<double>> v{{1.0, 3.0}, {4.0, 6.0, 8.0}, {5.0}};
  const double rel = std::sqrt((0.5 + 2.0 / 9.0) / 3.0);
  const std::vector<double> se = pooled_point_se(v);
  ASSERT_EQ(se.size(), 3u);
  EXPECT_NEAR(se[0], rel * 2.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(se[1], rel * 6.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(se[2], rel * 5.0, 1e-12);
  EXPECT_TRUE(std::isnan(pooled_point_se({{1.0}, {2.0}})[0])) << "no point with two runs";
}

TEST(CalibrationSurface, MisfitIsEachPointsResidualInItsSeWithTheWorstAndTheCountOverTheLimit) {
  // Columns at mu 0.3 and 0.6 through y = 1 + 2 ln K - mu; the points then moved off them.
  std::vector<ColumnPoint> col;
  auto y = [](double u, double v) { return 1.0 + 2.0 * u - v; };
  for (double v : {0.3, 0.6})
    for (double u : {0.0, 1.0, 2.0}) col.push_back({std::exp(u), v, {y(u, v), 0.1, 3}});
  const ColumnSurface s = fit_column_surface(col, false);
  std::vector<SurfacePoint> pts;
  for (const ColumnPoint& c : col) pts.push_back({std::log(c.K), c.mu_s_pp, c.value.mean, 0.1});
  pts[4].y += 0.5;   // 5 SE above
  pts[1].y -= 0.45;  // 4.5 SE below
  pts[2].y += 0.3;   // 3 SE: under the limit
  const SurfaceMisfit m = surface_misfit(s, pts, 4.0);
  EXPECT_EQ(m.worst, 4u);
  EXPECT_NEAR(m.z[4], 5.0, 1e-9);
  EXPECT_NEAR(m.z[1], -4.5, 1e-9);
  EXPECT_NEAR(m.model_at_worst, y(1.0, 0.6), 1e-12);
  EXPECT_EQ(m.over, 2u);
  pts[0].se = 0.0;
  EXPECT_TRUE(std::isnan(surface_misfit(s, pts, 4.0).z[0])) << "no SE, no z";
}

}  // namespace vgdr::scenarios
