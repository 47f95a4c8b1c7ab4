// The statistics of `vgdr calibrate` (docs/calibration.md), each step a small pure function: the
// targets (parsed from flags), the design over the Bond number K, the mean and standard error of the
// seeds at a design point, the monotone (isotonic) fit of RSD vs K per speed, the chi-square that
// compares it with the targets, its minimum with the 68 % interval (delta chi2 = 1), the refined
// design around the estimate, and for two parameters (K, mu_s_pp) a surrogate built from design columns.
// RSD values and their standard errors are in percent (of the bed weight), K is dimensionless (vgdr's
// Bond number at the material's reference grain size), friction coefficients are dimensionless.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace vgdr::scenarios {

// One target: the RSD [%] at a drum speed [rpm] with its standard error [%] (> 0), and where it came
// from (a recording's file name, or the flag).
struct RsdTarget {
  double speed_rpm = 0.0;
  double rsd_percent = 0.0;
  double se_percent = 0.0;
  std::string source;
};

// A target given as a number with an optional standard error: "X" or "X:SE" (both finite, X > 0 and
// SE > 0). Without SE the target's SE is relative_se * X.
struct ValueTarget {
  double value = 0.0;
  double se = 0.0;
};

// How targets given as numbers are read.
struct TargetParseRules {
  double relative_se = 0.05;   // SE of a number given without one, relative to it (5 %: the paper's
                               // flow indices are given to 3 digits, its seed spread is not known)
  double max_speed_rpm = 60.0;  // the schema's drum-speed bound (run.speed_rpm)
};

// "X" or "X:SE" as a ValueTarget; throws std::invalid_argument naming `flag`, the text and the
// allowed form.
ValueTarget parse_value_target(const std::string& text, const std::string& flag, const TargetParseRules& rules = {});

// --target-rsd "5:a,10:b,..." (each item SPEED:RSD or SPEED:RSD:SE; speeds in (0, max_speed_rpm],
// each once; at least two speeds): the targets sorted by speed. Throws std::invalid_argument naming
// --target-rsd, the item and what is allowed.
std::vector<RsdTarget> parse_target_rsd(const std::string& text, const TargetParseRules& rules = {});

// n >= 2 values from lo to hi (0 < lo < hi), equally spaced in log: lo, ..., hi.
std::vector<double> log_spaced(double lo, double hi, int n);

// x rounded to `digits` significant digits (x > 0): the K of a run folder and of the run are the same.
double round_significant(double x, int digits);

// The mean of a design point's runs (one per seed) and its standard error: the larger of the seed SE
// (sample SD / sqrt(n), n >= 2 runs) and the records' own SE of the mean (record_se, from each run's
// rsd_se_percent; 0 when absent). The seed spread includes the record noise, so the two are not added;
// the record SE is the floor that keeps one run, or seeds that happen to agree, from weighing too
// much. Precondition: values not empty.
struct MeanSe {
  double mean = 0.0;
  double se = 0.0;
  int n = 0;
};
MeanSe mean_with_se(const std::vector<double>& values, double record_se = 0.0);

// Weighted isotonic (non-decreasing) regression by pool-adjacent-violators: the non-decreasing
// sequence closest to y in sum w (y - f)^2. Preconditions: equal sizes, w > 0.
std::vector<double> isotonic_increasing(const std::vector<double>& y, const std::vector<double>& w);

// The model of the RSD at one speed as a function of K: the isotonic fit of the design points' means
// (weights 1 / SE^2) at each design K, interpolated linearly in log K between them. se: the standard
// error of each pooled block (1 / sqrt(sum of its weights)), interpolated the same way.
struct MonotoneCurve {
  std::vector<double> K;    // design K, increasing, > 0
  std::vector<double> rsd;  // fitted (non-decreasing) RSD [%]
  std::vector<double> se;   // its standard error [%]
  // The fitted RSD and its SE at K in [K.front(), K.back()] (clamped outside).
  std::pair<double, double> at(double k) const;
};
struct DesignPoint {
  double K = 0.0;
  MeanSe rsd;
};
// Precondition: at least two points with distinct K > 0. SE floor: se_floor_percent (a point whose
// seeds agree exactly would otherwise get an infinite weight).
MonotoneCurve monotone_fit(std::vector<DesignPoint> points, double se_floor_percent = 1e-6);

// One term of the chi-square: (model - target)^2 / (model_se^2 + target_se^2); precondition: the
// variances are not both 0.
double chi2_term(double model, double model_se, double target, double target_se);

// chi2(K) over the targets: each per-speed target against the curve of its speed (curves[i] belongs to
// targets[i]), or the flow-index target against the mean of the curves (its SE the root of the summed
// squared SEs over the number of curves).
double chi2_per_speed(const std::vector<MonotoneCurve>& curves, const std::vector<RsdTarget>& targets, double k);
double chi2_flow_index(const std::vector<MonotoneCurve>& curves, const ValueTarget& target, double k);

// The minimum of a profile chi2(x) sampled on an increasing grid x and its 68 % interval: the x where
// chi2 = min + delta (linear interpolation between the grid points; delta = 1 for one parameter), each
// side open (at the grid's end) when the profile stays below min + delta up to the end.
struct ProfileEstimate {
  double best = 0.0;
  double chi2_min = 0.0;
  double lo = 0.0;
  double hi = 0.0;
  bool lo_open = false;
  bool hi_open = false;
};
ProfileEstimate profile_estimate(const std::vector<double>& x, const std::vector<double>& chi2, double delta = 1.0);

// A profile of f on n points log-spaced over [lo, hi] (the grid the estimate is read from).
struct Profile {
  std::vector<double> x;
  std::vector<double> chi2;
};
Profile log_profile(const std::function<double(double)>& f, double lo, double hi, int n);

// The second batch of the sequential design: `n` K values log-spaced strictly inside the design
// interval that brackets the 68 % interval [est.lo, est.hi] (from the largest design K below est.lo to
// the smallest above est.hi, the design's ends where none), rounded to `digits` significant digits,
// without values already in `design` (sorted, > 0): a point that falls on one moves to the geometric
// midpoint towards the next.
std::vector<double> refined_design(const std::vector<double>& design, const ProfileEstimate& est, int n, int digits);

// The neighbouring design points (K_a < K_b) between which the mean RSD falls by more than z standard
// errors of the difference: where the monotone model does not hold (in a small bed a strongly cohesive
// bed turns as a solid body and its RSD falls again); the isotonic fit pools them.
std::vector<std::pair<double, double>> monotonicity_violations(std::vector<DesignPoint> points, double z = 2.0);

// The range of the curve's RSD over its K range: [rsd(K.front()), rsd(K.back())].
std::pair<double, double> achievable_rsd(const MonotoneCurve& curve);

// A surrogate for two parameters from design columns at fixed mu_s_pp (the first batch's grid, and the
// K values the second batch adds to a column): along each column a curve in ln K — for the RSD the
// monotone fit of the column's points (monotone_fit), for the dilation the points' means joined
// linearly in ln K — and between two neighbouring columns linear interpolation in mu_s_pp (clamped to
// the outer columns, and along a column to its K range). Unlike one quadratic over the whole box it
// follows a response that is flat and then steep (the RSD towards the slab regime) or that falls again
// (the dilation of a bed that turns as a solid body), at the design's resolution: the second batch
// refines the columns where the fit lies. SE: interpolated along a column, combined in quadrature
// between columns. u = ln K, v = mu_s_pp.
struct ColumnPoint {
  double K = 0.0;
  double mu_s_pp = 0.0;
  MeanSe value;
};
struct ColumnSurface {
  std::vector<double> mu;              // the columns' mu_s_pp, increasing
  std::vector<MonotoneCurve> columns;  // per column: its K, fitted value and SE
  std::pair<double, double> at(double u, double v) const;  // value and SE
};
// Preconditions: two columns or more, each with two distinct K > 0 or more (throws std::invalid_argument
// naming the column otherwise). `monotone`: the RSD's isotonic fit along K; else the means as they are.
ColumnSurface fit_column_surface(const std::vector<ColumnPoint>& points, bool monotone, double se_floor = 1e-6);

// A design point of a two-parameter surrogate: (u, v) = (ln K, mu_s_pp), the runs' mean y and its SE.
struct SurfacePoint {
  double u = 0.0;
  double v = 0.0;
  double y = 0.0;
  double se = 0.0;
};

// The standard error of each design point's mean from the seeds' scatter pooled over all the points:
// a point's own few seeds (three in a typical design) give an SE too rough to judge a misfit by. The
// scatter is taken relative to each point's mean (the RSD's seed spread is a fraction of it, 1-10 %):
// pooled relative variance = sum over points of ((x / mean_i) - 1)^2 / sum of (n_i - 1); each point's
// SE: pooled relative SD x |mean_i| / sqrt(n_i). Points of one run add nothing to the pool; no point
// with two runs, or a zero mean: NaN for those.
std::vector<double> pooled_point_se(const std::vector<std::vector<double>>& values_per_point);

// How far a surrogate misses its design points: per point (y - s(u, v)) / se with the points' own se
// (pass the pooled SEs), and the largest |z| with its point. `over` counts the points with |z| > z_max.
// NaN z where se is not > 0. Precondition: points not empty.
struct SurfaceMisfit {
  std::vector<double> z;         // per point, in the points' order
  std::size_t worst = 0;         // index of the largest |z| (finite)
  double model_at_worst = 0.0;   // s(u, v) there
  std::size_t over = 0;          // points with |z| > z_max
};
SurfaceMisfit surface_misfit(const ColumnSurface& s, const std::vector<SurfacePoint>& points, double z_max);

// mu_d_pp = mu_s_pp - gap (>= 0), rounded to 1e-9 so that its text in a --set item is short.
double dynamic_friction(double mu_s_pp, double gap);

// The minimum of f(x, y) over the box [lo, hi] by NLopt's LN_BOBYQA (derivative-free, bounded, fast on
// smooth functions; on the piecewise-linear column surrogates it polishes the best point of a grid),
// started from `start` (inside the box). Stops at a relative step below xtol_rel or after
// max_evaluations; a stop by round-off keeps the best point found.
struct Minimum2 {
  double x = 0.0, y = 0.0, f = 0.0;
};
Minimum2 minimize_in_box(const std::function<double(double, double)>& f, std::pair<double, double> lo,
                         std::pair<double, double> hi, std::pair<double, double> start, double xtol_rel = 1e-10,
                         int max_evaluations = 5000);

// The least and the greatest value of f(ln K, mu_s_pp) over the box k_range x mu_range, searched on a
// grid of n x n points (K log-spaced, mu equally spaced; the corners included), and where each lies:
// what a surrogate can give anywhere in the design box. Preconditions: 0 < lo < hi for K, lo < hi for
// mu, n >= 2.
struct BoxReach {
  double lo = 0.0, hi = 0.0;            // the values
  double k_at_lo = 0.0, mu_at_lo = 0.0; // where the least lies
  double k_at_hi = 0.0, mu_at_hi = 0.0; // where the greatest lies
};
BoxReach reach_in_box(const std::function<double(double, double)>& f, std::pair<double, double> k_range,
                      std::pair<double, double> mu_range, int n = 41);

// The edges of the box k_range x mu_range that the point (K, mu_s_pp) lies on (within tol of the range's
// width; for K in ln K), as "the lower end of --k-range (K = 4)"-style phrases joined by " and "; empty
// inside the box.
std::string box_edges_text(double k, double mu_s_pp, std::pair<double, double> k_range,
                           std::pair<double, double> mu_range, double tol = 1e-6);

}  // namespace vgdr::scenarios
