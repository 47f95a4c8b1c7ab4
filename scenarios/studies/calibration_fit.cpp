#include "scenarios/studies/calibration_fit.h"

#include <nlopt.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "dsp/format.h"

namespace vgdr::scenarios {

namespace {
// A finite number filling the whole of `s`, or nothing.
std::optional<double> to_number(const std::string& s) {
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string p; std::getline(in, p, sep);) parts.push_back(p);
  if (!text.empty() && text.back() == sep) parts.emplace_back();
  return parts;
}
}  // namespace

ValueTarget parse_value_target(const std::string& text, const std::string& flag, const TargetParseRules& rules) {
  const std::vector<std::string> parts = split(text, ':');
  const std::string form = flag + " \"" + text + "\": expected X or X:SE (finite numbers, X > 0, SE > 0)";
  if (parts.empty() || parts.size() > 2) throw std::invalid_argument(form);
  const std::optional<double> x = to_number(parts[0]);
  if (!x || !(*x > 0.0)) throw std::invalid_argument(form);
  ValueTarget t{*x, rules.relative_se * *x};
  if (parts.size() == 2) {
    const std::optional<double> se = to_number(parts[1]);
    if (!se || !(*se > 0.0)) throw std::invalid_argument(form);
    t.se = *se;
  }
  return t;
}

std::vector<RsdTarget> parse_target_rsd(const std::string& text, const TargetParseRules& rules) {
  std::vector<RsdTarget> targets;
  for (const std::string& item : split(text, ',')) {
    const auto colon = item.find(':');
    const std::string form = "--target-rsd item \"" + item + "\": expected SPEED:RSD or SPEED:RSD:SE (rpm in (0, " +
                             format_number(rules.max_speed_rpm) + "], RSD and SE in % and > 0)";
    if (colon == std::string::npos) throw std::invalid_argument(form);
    const std::optional<double> rpm = to_number(item.substr(0, colon));
    if (!rpm || !(*rpm > 0.0) || *rpm > rules.max_speed_rpm) throw std::invalid_argument(form);
    ValueTarget v;
    try {
      v = parse_value_target(item.substr(colon + 1), "--target-rsd", rules);
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument(form);
    }
    for (const RsdTarget& t : targets) {
      if (t.speed_rpm == *rpm)
        throw std::invalid_argument("--target-rsd: speed " + format_number(*rpm) + " rpm is given twice");
    }
    targets.push_back({*rpm, v.value, v.se, "--target-rsd"});
  }
  if (targets.size() < 2)
    throw std::invalid_argument("--target-rsd \"" + text + "\": give targets at two speeds or more (one speed "
                                "cannot tell K from the rig's own scatter)");
  std::sort(targets.begin(), targets.end(), [](const auto& a, const auto& b) { return a.speed_rpm < b.speed_rpm; });
  return targets;
}

std::vector<double> log_spaced(double lo, double hi, int n) {
  if (!(lo > 0.0) || !(hi > lo) || n < 2) throw std::invalid_argument("log_spaced: need 0 < lo < hi and n >= 2");
  std::vector<double> x(static_cast<std::size_t>(n));
  const double step = std::log(hi / lo) / (n - 1);
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = lo * std::exp(step * i);
  x.front() = lo;
  x.back() = hi;
  return x;
}

double round_significant(double x, int digits) {
  if (!(x > 0.0) || digits < 1) throw std::invalid_argument("round_significant: need x > 0 and digits >= 1");
  const double scale = std::pow(10.0, digits - 1 - static_cast<int>(std::floor(std::log10(x))));
  return std::round(x * scale) / scale;
}

MeanSe mean_with_se(const std::vector<double>& values, double record_se) {
  if (values.empty()) throw std::invalid_argument("mean_with_se: no values");
  MeanSe m;
  m.n = static_cast<int>(values.size());
  for (double v : values) m.mean += v;
  m.mean /= m.n;
  double seed_var = 0.0;
  if (m.n >= 2) {
    double ss = 0.0;
    for (double v : values) ss += (v - m.mean) * (v - m.mean);
    seed_var = ss / (m.n - 1) / m.n;
  }
  m.se = std::max(std::sqrt(seed_var), record_se);
  return m;
}

std::vector<double> isotonic_increasing(const std::vector<double>& y, const std::vector<double>& w) {
  if (y.size() != w.size()) throw std::invalid_argument("isotonic_increasing: y and w differ in size");
  struct Block {
    double value, weight;
    std::size_t count;
  };
  std::vector<Block> blocks;
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (!(w[i] > 0.0)) throw std::invalid_argument("isotonic_increasing: weights must be > 0");
    blocks.push_back({y[i], w[i], 1});
    while (blocks.size() >= 2 && blocks[blocks.size() - 2].value > blocks.back().value) {
      const Block b = blocks.back();
      blocks.pop_back();
      Block& a = blocks.back();
      a.value = (a.value * a.weight + b.value * b.weight) / (a.weight + b.weight);
      a.weight += b.weight;
      a.count += b.count;
    }
  }
  std::vector<double> f;
  for (const Block& b : blocks) f.insert(f.end(), b.count, b.value);
  return f;
}

std::pair<double, double> MonotoneCurve::at(double k) const {
  const double u = std::log(std::clamp(k, K.front(), K.back()));
  std::size_t i = 1;
  while (i + 1 < K.size() && std::log(K[i]) < u) ++i;
  const double u0 = std::log(K[i - 1]), u1 = std::log(K[i]);
  const double t = (u - u0) / (u1 - u0);
  return {rsd[i - 1] + t * (rsd[i] - rsd[i - 1]), se[i - 1] + t * (se[i] - se[i - 1])};
}

MonotoneCurve monotone_fit(std::vector<DesignPoint> points, double se_floor_percent) {
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.K < b.K; });
  if (points.size() < 2 || !(points.front().K > 0.0))
    throw std::invalid_argument("monotone_fit: need two design points or more, all with K > 0");
  MonotoneCurve c;
  std::vector<double> w;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i > 0 && points[i].K == points[i - 1].K) throw std::invalid_argument("monotone_fit: a K is given twice");
    c.K.push_back(points[i].K);
    c.rsd.push_back(points[i].rsd.mean);
    const double se = std::max(points[i].rsd.se, se_floor_percent);
    w.push_back(1.0 / (se * se));
  }
  c.rsd = isotonic_increasing(c.rsd, w);
  // The SE of each pooled block: the points sharing a fitted value form one block.
  c.se.resize(c.K.size());
  for (std::size_t i = 0; i < c.K.size();) {
    std::size_t j = i;
    double sum_w = 0.0;
    while (j < c.K.size() && c.rsd[j] == c.rsd[i]) sum_w += w[j++];
    for (std::size_t k = i; k < j; ++k) c.se[k] = 1.0 / std::sqrt(sum_w);
    i = j;
  }
  return c;
}

double chi2_term(double model, double model_se, double target, double target_se) {
  const double var = model_se * model_se + target_se * target_se;
  if (!(var > 0.0)) throw std::invalid_argument("chi2_term: model and target SE are both 0");
  return (model - target) * (model - target) / var;
}

double chi2_per_speed(const std::vector<MonotoneCurve>& curves, const std::vector<RsdTarget>& targets, double k) {
  if (curves.size() != targets.size()) throw std::invalid_argument("chi2_per_speed: one curve per target");
  double chi2 = 0.0;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const auto [m, se] = curves[i].at(k);
    chi2 += chi2_term(m, se, targets[i].rsd_percent, targets[i].se_percent);
  }
  return chi2;
}

double chi2_flow_index(const std::vector<MonotoneCurve>& curves, const ValueTarget& target, double k) {
  if (curves.empty()) throw std::invalid_argument("chi2_flow_index: no curves");
  double mean = 0.0, var = 0.0;
  for (const MonotoneCurve& c : curves) {
    const auto [m, se] = c.at(k);
    mean += m;
    var += se * se;
  }
  const double n = static_cast<double>(curves.size());
  return chi2_term(mean / n, std::sqrt(var) / n, target.value, target.se);
}

ProfileEstimate profile_estimate(const std::vector<double>& x, const std::vector<double>& chi2, double delta) {
  if (x.size() != chi2.size() || x.size() < 2) throw std::invalid_argument("profile_estimate: need >= 2 points");
  const std::size_t m = static_cast<std::size_t>(std::min_element(chi2.begin(), chi2.end()) - chi2.begin());
  ProfileEstimate e;
  e.best = x[m];
  e.chi2_min = chi2[m];
  const double level = e.chi2_min + delta;
  // The crossing of `level` between grid points a (below) and b (above).
  auto crossing = [&](std::size_t a, std::size_t b) {
    return x[a] + (level - chi2[a]) / (chi2[b] - chi2[a]) * (x[b] - x[a]);
  };
  std::size_t i = m;
  while (i > 0 && chi2[i - 1] <= level) --i;
  e.lo_open = i == 0;
  e.lo = e.lo_open ? x.front() : crossing(i, i - 1);
  std::size_t j = m;
  while (j + 1 < x.size() && chi2[j + 1] <= level) ++j;
  e.hi_open = j + 1 == x.size();
  e.hi = e.hi_open ? x.back() : crossing(j, j + 1);
  return e;
}

Profile log_profile(const std::function<double(double)>& f, double lo, double hi, int n) {
  Profile p;
  p.x = log_spaced(lo, hi, n);
  for (double x : p.x) p.chi2.push_back(f(x));
  return p;
}

std::vector<double> refined_design(const std::vector<double>& design, const ProfileEstimate& est, int n, int digits) {
  if (design.size() < 2 || n < 1) throw std::invalid_argument("refined_design: need a design of >= 2 points, n >= 1");
  double lo = design.front(), hi = design.back();
  for (double k : design) {
    if (k < est.lo) lo = k;
  }
  for (auto it = design.rbegin(); it != design.rend(); ++it) {
    if (*it > est.hi) hi = *it;
  }
  std::vector<double> out;
  const std::vector<double> grid = log_spaced(lo, hi, n + 2);  // the two ends are design points or bounds
  auto is_new = [&](double k) {
    return std::find(design.begin(), design.end(), k) == design.end() && std::find(out.begin(), out.end(), k) == out.end();
  };
  for (std::size_t i = 1; i + 1 < grid.size(); ++i) {
    double k = round_significant(grid[i], digits);
    // On a design point already: the geometric midpoint towards the next grid point instead.
    if (!is_new(k)) k = round_significant(std::sqrt(grid[i] * grid[i + 1]), digits);
    if (is_new(k)) out.push_back(k);
  }
  return out;
}

std::vector<std::pair<double, double>> monotonicity_violations(std::vector<DesignPoint> points, double z) {
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.K < b.K; });
  std::vector<std::pair<double, double>> out;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const MeanSe& a = points[i - 1].rsd;
    const MeanSe& b = points[i].rsd;
    if (a.mean - b.mean > z * std::sqrt(a.se * a.se + b.se * b.se)) out.push_back({points[i - 1].K, points[i].K});
  }
  return out;
}

std::pair<double, double> achievable_rsd(const MonotoneCurve& curve) { return {curve.rsd.front(), curve.rsd.back()}; }

std::pair<double, double> ColumnSurface::at(double u, double v) const {
  const double k = std::exp(u);
  if (v <= mu.front()) return columns.front().at(k);
  if (v >= mu.back()) return columns.back().at(k);
  std::size_t j = 1;
  while (j + 1 < mu.size() && mu[j] < v) ++j;
  const double t = (v - mu[j - 1]) / (mu[j] - mu[j - 1]);
  const auto [a, sa] = columns[j - 1].at(k);
  const auto [b, sb] = columns[j].at(k);
  return {a + t * (b - a), std::sqrt((1 - t) * (1 - t) * sa * sa + t * t * sb * sb)};
}

ColumnSurface fit_column_surface(const std::vector<ColumnPoint>& points, bool monotone, double se_floor) {
  std::vector<double> mu;
  for (const ColumnPoint& p : points) mu.push_back(p.mu_s_pp);
  std::sort(mu.begin(), mu.end());
  mu.erase(std::unique(mu.begin(), mu.end()), mu.end());
  if (mu.size() < 2) throw std::invalid_argument("fit_column_surface: need two mu_s_pp columns or more");
  ColumnSurface s;
  s.mu = mu;
  for (double m : mu) {
    std::vector<DesignPoint> column;
    for (const ColumnPoint& p : points)
      if (p.mu_s_pp == m) column.push_back({p.K, p.value});
    if (column.size() < 2)
      throw std::invalid_argument("fit_column_surface: the column mu_s_pp = " + format_number(m) + " has fewer than "
                                  "two K values");
    if (monotone) {
      s.columns.push_back(monotone_fit(column, se_floor));
      continue;
    }
    std::sort(column.begin(), column.end(), [](const auto& x, const auto& y) { return x.K < y.K; });
    MonotoneCurve c;  // the means joined in ln K, not forced monotone
    for (const DesignPoint& p : column) {
      if (!c.K.empty() && p.K == c.K.back())
        throw std::invalid_argument("fit_column_surface: a K is given twice in the column mu_s_pp = " + format_number(m));
      c.K.push_back(p.K), c.rsd.push_back(p.rsd.mean), c.se.push_back(std::max(p.rsd.se, se_floor));
    }
    s.columns.push_back(std::move(c));
  }
  return s;
}

std::vector<double> pooled_point_se(const std::vector<std::vector<double>>& values_per_point) {
  std::vector<double> means;
  double ss = 0.0, dof = 0.0;
  for (const std::vector<double>& v : values_per_point) {
    double mean = 0.0;
    for (double x : v) mean += x;
    mean = v.empty() ? 0.0 : mean / static_cast<double>(v.size());
    means.push_back(mean);
    if (v.size() < 2 || mean == 0.0) continue;
    for (double x : v) ss += (x / mean - 1.0) * (x / mean - 1.0);
    dof += static_cast<double>(v.size() - 1);
  }
  const double sd = dof > 0.0 ? std::sqrt(ss / dof) : std::nan("");
  std::vector<double> se;
  for (std::size_t i = 0; i < values_per_point.size(); ++i) {
    const double n = static_cast<double>(values_per_point[i].size());
    se.push_back(n > 0.0 && means[i] != 0.0 ? sd * std::abs(means[i]) / std::sqrt(n) : std::nan(""));
  }
  return se;
}

SurfaceMisfit surface_misfit(const ColumnSurface& s, const std::vector<SurfacePoint>& points, double z_max) {
  if (points.empty()) throw std::invalid_argument("surface_misfit: no points");
  SurfaceMisfit m;
  double worst = -1.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SurfacePoint& p = points[i];
    const double model = s.at(p.u, p.v).first;
    const double z = p.se > 0.0 ? (p.y - model) / p.se : std::nan("");
    m.z.push_back(z);
    if (std::isfinite(z) && std::abs(z) > worst) worst = std::abs(z), m.worst = i, m.model_at_worst = model;
    if (std::isfinite(z) && std::abs(z) > z_max) ++m.over;
  }
  if (worst < 0.0) m.model_at_worst = s.at(points.front().u, points.front().v).first;
  return m;
}

double dynamic_friction(double mu_s_pp, double gap) {
  const double mu_d = mu_s_pp - gap;
  if (!(mu_d >= -1e-12)) throw std::invalid_argument("dynamic_friction: mu_s_pp - gap must be >= 0");
  return std::max(0.0, std::round(mu_d * 1e9) / 1e9);
}

namespace {
// NLopt's objective: data is the std::function, x the point; no gradient (derivative-free).
double nlopt_objective(unsigned /*n*/, const double* x, double* /*grad*/, void* data) {
  return (*static_cast<const std::function<double(double, double)>*>(data))(x[0], x[1]);
}
}  // namespace

Minimum2 minimize_in_box(const std::function<double(double, double)>& f, std::pair<double, double> lo,
                         std::pair<double, double> hi, std::pair<double, double> start, double xtol_rel,
                         int max_evaluations) {
  if (!(lo.first < hi.first && lo.second < hi.second)) throw std::invalid_argument("minimize_in_box: empty box");
  nlopt::opt opt(nlopt::LN_BOBYQA, 2);
  opt.set_lower_bounds(std::vector<double>{lo.first, lo.second});
  opt.set_upper_bounds(std::vector<double>{hi.first, hi.second});
  std::function<double(double, double)> objective = f;  // NLopt takes a non-const pointer
  opt.set_min_objective(nlopt_objective, &objective);
  opt.set_xtol_rel(xtol_rel);
  opt.set_maxeval(max_evaluations);
  std::vector<double> x{std::clamp(start.first, lo.first, hi.first), std::clamp(start.second, lo.second, hi.second)};
  double fx = f(x[0], x[1]);
  try {
    opt.optimize(x, fx);
  } catch (const nlopt::roundoff_limited&) {
    // x and fx hold the best point found
  }
  return {x[0], x[1], fx};
}

BoxReach reach_in_box(const std::function<double(double, double)>& f, std::pair<double, double> k_range,
                      std::pair<double, double> mu_range, int n) {
  if (!(k_range.first > 0 && k_range.first < k_range.second && mu_range.first < mu_range.second && n >= 2))
    throw std::invalid_argument("reach_in_box: empty box or fewer than 2 points per side");
  BoxReach r{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), 0, 0, 0, 0};
  for (double k : log_spaced(k_range.first, k_range.second, n)) {
    for (int j = 0; j < n; ++j) {
      const double mu = mu_range.first + (mu_range.second - mu_range.first) * j / (n - 1);
      const double y = f(std::log(k), mu);
      if (y < r.lo) r.lo = y, r.k_at_lo = k, r.mu_at_lo = mu;
      if (y > r.hi) r.hi = y, r.k_at_hi = k, r.mu_at_hi = mu;
    }
  }
  return r;
}

std::string box_edges_text(double k, double mu_s_pp, std::pair<double, double> k_range,
                           std::pair<double, double> mu_range, double tol) {
  std::vector<std::string> edges;
  const double lk = std::log(k), lk0 = std::log(k_range.first), lk1 = std::log(k_range.second);
  const double kw = tol * (lk1 - lk0), mw = tol * (mu_range.second - mu_range.first);
  if (lk <= lk0 + kw) edges.push_back("the lower end of --k-range (K = " + format_number(k_range.first) + ")");
  if (lk >= lk1 - kw) edges.push_back("the upper end of --k-range (K = " + format_number(k_range.second) + ")");
  if (mu_s_pp <= mu_range.first + mw)
    edges.push_back("the lower end of --mu-range (mu_s_pp = " + format_number(mu_range.first) + ")");
  if (mu_s_pp >= mu_range.second - mw)
    edges.push_back("the upper end of --mu-range (mu_s_pp = " + format_number(mu_range.second) + ")");
  std::string text;
  for (const std::string& e : edges) text += (text.empty() ? "" : " and ") + e;
  return text;
}

}  // namespace vgdr::scenarios
