#include "scenarios/studies/calibration_model.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <optional>

#include "dsp/format.h"
#include "dsp/statistics.h"

namespace vgdr::scenarios {
using nlohmann::json;

namespace {
using PointKey = std::pair<double, double>;  // (K, mu_s_pp or 0)
PointKey key_of(const CalibrationRunResult& r) { return {r.K, r.mu_s_pp.value_or(0.0)}; }

// The runs at `speed_rpm` grouped by design point: mean RSD and its SE (mean_with_se with the records'
// SE of the mean).
std::map<PointKey, MeanSe> rsd_by_point(const std::vector<CalibrationRunResult>& runs, double speed_rpm) {
  std::map<PointKey, std::vector<double>> values;
  std::map<PointKey, std::vector<std::optional<double>>> ses;
  for (const CalibrationRunResult& r : runs) {
    if (r.speed_rpm != speed_rpm) continue;
    values[key_of(r)].push_back(r.rsd_percent);
    ses[key_of(r)].push_back(r.rsd_se_percent);
  }
  std::map<PointKey, MeanSe> out;
  for (const auto& [k, v] : values) out[k] = mean_with_se(v, dsp::standard_error_of_mean(ses[k]).value_or(0.0));
  return out;
}

// The dilation per design point: mean and SE over all its runs (every speed and seed).
std::map<PointKey, MeanSe> dilation_by_point(const std::vector<CalibrationRunResult>& runs) {
  std::map<PointKey, std::vector<double>> values;
  for (const CalibrationRunResult& r : runs) values[key_of(r)].push_back(r.dilation_percent);
  std::map<PointKey, MeanSe> out;
  for (const auto& [k, v] : values) out[k] = mean_with_se(v);
  return out;
}

// The K-only fit: one monotone curve per speed (in targets.speeds_rpm order) and the chi2 profile.
struct KFit {
  std::vector<MonotoneCurve> curves;
  Profile profile;
  ProfileEstimate estimate;
};

double chi2_k(const CalibrationModelInput& in, const std::vector<MonotoneCurve>& curves, double k) {
  return in.targets.flow_index ? chi2_flow_index(curves, *in.targets.flow_index, k)
                               : chi2_per_speed(curves, in.targets.per_speed, k);
}

KFit fit_k(const CalibrationModelInput& in, const std::vector<CalibrationRunResult>& runs) {
  KFit f;
  for (double rpm : in.targets.speeds_rpm) {
    std::vector<DesignPoint> pts;
    for (const auto& [key, m] : rsd_by_point(runs, rpm)) pts.push_back({key.first, m});
    f.curves.push_back(monotone_fit(pts));
  }
  f.profile = log_profile([&](double k) { return chi2_k(in, f.curves, k); }, in.k_range.first, in.k_range.second,
                          in.options.profile_points);
  f.estimate = profile_estimate(f.profile.x, f.profile.chi2);
  return f;
}

// The (K, mu_s_pp) fit: a surrogate per speed and one for the dilation, the minimum, two profiles.
struct KMuFit {
  std::vector<ColumnSurface> rsd;
  ColumnSurface dilation;
  Minimum2 best;  // x = ln K, y = mu_s_pp
  Profile k_profile, mu_profile;
  ProfileEstimate k_estimate, mu_estimate;
};

double chi2_k_mu(const CalibrationModelInput& in, const KMuFit& f, double u, double v) {
  double chi2 = 0.0;
  if (in.targets.flow_index) {
    double mean = 0.0, var = 0.0;
    for (const ColumnSurface& s : f.rsd) {
      const auto [m, se] = s.at(u, v);
      mean += m;
      var += se * se;
    }
    const double n = static_cast<double>(f.rsd.size());
    chi2 += chi2_term(mean / n, std::sqrt(var) / n, in.targets.flow_index->value, in.targets.flow_index->se);
  } else {
    for (std::size_t i = 0; i < f.rsd.size(); ++i) {
      const auto [m, se] = f.rsd[i].at(u, v);
      chi2 += chi2_term(m, se, in.targets.per_speed[i].rsd_percent, in.targets.per_speed[i].se_percent);
    }
  }
  const auto [d, dse] = f.dilation.at(u, v);
  return chi2 + chi2_term(d, dse, in.targets.dilation_percent->value, in.targets.dilation_percent->se);
}

std::vector<ColumnPoint> column_points(const std::map<PointKey, MeanSe>& by_point) {
  std::vector<ColumnPoint> pts;
  for (const auto& [key, m] : by_point) pts.push_back({key.first, key.second, m});
  return pts;
}

// The profile of chi2 over one parameter, the other minimised on its grid of n points.
Profile k_mu_profile(const CalibrationModelInput& in, const KMuFit& f, bool over_k) {
  const int n = std::max(3, static_cast<int>(std::sqrt(static_cast<double>(in.options.profile_points))) * 4);
  const auto [klo, khi] = in.k_range;
  const auto [mlo, mhi] = in.mu_range;
  Profile p;
  p.x = over_k ? log_spaced(klo, khi, n) : std::vector<double>{};
  for (int i = 0; !over_k && i < n; ++i) p.x.push_back(mlo + (mhi - mlo) * i / (n - 1));
  const std::vector<double> k_grid = log_spaced(klo, khi, n);
  for (double x : p.x) {
    double best = 1e300;
    for (int j = 0; j < n; ++j) {
      const double u = over_k ? std::log(x) : std::log(k_grid[static_cast<std::size_t>(j)]);
      const double v = over_k ? mlo + (mhi - mlo) * j / (n - 1) : x;
      best = std::min(best, chi2_k_mu(in, f, u, v));
    }
    p.chi2.push_back(best);
  }
  return p;
}

KMuFit fit_k_mu(const CalibrationModelInput& in, const std::vector<CalibrationRunResult>& runs) {
  KMuFit f;
  for (double rpm : in.targets.speeds_rpm) f.rsd.push_back(fit_column_surface(column_points(rsd_by_point(runs, rpm)), true));
  f.dilation = fit_column_surface(column_points(dilation_by_point(runs)), false);
  f.k_profile = k_mu_profile(in, f, true);
  f.mu_profile = k_mu_profile(in, f, false);
  f.k_estimate = profile_estimate(f.k_profile.x, f.k_profile.chi2);
  f.mu_estimate = profile_estimate(f.mu_profile.x, f.mu_profile.chi2);
  const auto [klo, khi] = in.k_range;
  f.best = minimize_in_box([&](double u, double v) { return chi2_k_mu(in, f, u, v); },
                           {std::log(klo), in.mu_range.first}, {std::log(khi), in.mu_range.second},
                           {std::log(f.k_estimate.best), f.mu_estimate.best});
  // The profiles' grid minimum is at most a grid step from the optimiser's; the estimate is the latter.
  f.k_estimate.best = std::clamp(std::exp(f.best.x), f.k_estimate.lo, f.k_estimate.hi);
  f.mu_estimate.best = std::clamp(f.best.y, f.mu_estimate.lo, f.mu_estimate.hi);
  f.k_estimate.chi2_min = f.mu_estimate.chi2_min = std::min(f.best.f, f.k_estimate.chi2_min);
  return f;
}

// The RSD values at `speed_rpm` per design point.
std::map<PointKey, std::vector<double>> rsd_values_by_point(const std::vector<CalibrationRunResult>& runs,
                                                            double speed_rpm) {
  std::map<PointKey, std::vector<double>> values;
  for (const CalibrationRunResult& r : runs)
    if (r.speed_rpm == speed_rpm) values[key_of(r)].push_back(r.rsd_percent);
  return values;
}

// The RSD surrogate of one speed against its design points, each with the SE of the seeds' scatter
// pooled over the points (pooled_point_se). A column's monotone fit passes through its points' means
// unless the RSD falls with K there, which it then pools: the misfit measures that fall.
struct SurrogateCheck {
  double speed_rpm = 0.0;
  std::vector<SurfacePoint> points;
  SurfaceMisfit misfit;
};

std::vector<SurrogateCheck> surrogate_checks(const CalibrationModelInput& in, const KMuFit& f,
                                             const std::vector<CalibrationRunResult>& runs) {
  std::vector<SurrogateCheck> out;
  for (std::size_t i = 0; i < f.rsd.size(); ++i) {
    const auto values = rsd_values_by_point(runs, in.targets.speeds_rpm[i]);
    std::vector<std::vector<double>> per_point;
    for (const auto& [key, v] : values) per_point.push_back(v);
    const std::vector<double> se = pooled_point_se(per_point);
    SurrogateCheck c{in.targets.speeds_rpm[i], {}, {}};
    std::size_t j = 0;
    for (const auto& [key, v] : values)
      c.points.push_back({std::log(key.first), key.second, mean_with_se(v).mean, se[j++]});
    c.misfit = surface_misfit(f.rsd[i], c.points, in.options.lack_of_fit_z);
    out.push_back(std::move(c));
  }
  return out;
}

// The warning for an RSD surrogate that misses a design point by more than lack_of_fit_z pooled SEs.
std::string misfit_warning(const SurrogateCheck& c, double z_max) {
  const SurfacePoint& p = c.points[c.misfit.worst];
  std::string w = "at " + format_number(c.speed_rpm) + " rpm the monotone fit misses the design point K = " +
                  format_number(std::exp(p.u), 3) + ", mu_s_pp = " + format_number(p.v, 3) + " by " +
                  format_fixed(std::abs(c.misfit.z[c.misfit.worst]), 1) + " pooled SE (the runs' mean " +
                  format_number(p.y, 4) + " %, the fit " + format_number(c.misfit.model_at_worst, 4) + " %)";
  if (c.misfit.over > 1)
    w += " and " + std::to_string(c.misfit.over - 1) + " more point(s) by more than " + format_number(z_max) + " SE";
  return w + ": the mean RSD falls with K there, which the monotone model does not hold (a strongly cohesive "
             "small bed can turn as a solid body); the fit pools those points; narrow --k-range";
}

// "below" / "above" warning for a target outside [lo, hi] of what the range gives, ending in `remedy`.
void warn_if_outside(std::vector<std::string>& w, const std::string& what, double target, double lo, double hi,
                     const std::string& range, const std::string& at_lo, const std::string& at_hi,
                     const std::string& remedy = "on its own this target would put K at that end (widen --k-range "
                                                 "or check the target)") {
  if (target >= lo && target <= hi) return;
  const bool below = target < lo;
  w.push_back(what + " " + format_number(target, 4) + " % is " + (below ? "below" : "above") + " what any " + range +
              " gives: the nearest achievable is " + format_number(below ? lo : hi, 4) + " % at " +
              (below ? at_lo : at_hi) + "; " + remedy);
}

// With --fit mu_pp: the targets the surrogates reach nowhere in the design box (each with the nearest
// achievable value and where), and a fit on the box's edge.
std::vector<std::string> k_mu_warnings(const CalibrationModelInput& in, const std::vector<CalibrationRunResult>& runs) {
  std::vector<std::string> w;
  const KMuFit f = fit_k_mu(in, runs);
  const auto [klo, khi] = in.k_range;
  const auto [mlo, mhi] = in.mu_range;
  const std::string box = "(K, mu_s_pp) in [" + format_number(klo) + ", " + format_number(khi) + "] x [" +
                          format_number(mlo) + ", " + format_number(mhi) + "] (the surrogate)";
  const std::string remedy = "the fit trades it against the other targets (widen --k-range or --mu-range, or check "
                             "the target)";
  auto at = [](double k, double mu) { return "K = " + format_number(k, 3) + ", mu_s_pp = " + format_number(mu, 3); };
  auto warn = [&](const std::string& what, double target, const std::function<double(double, double)>& y) {
    const BoxReach r = reach_in_box(y, in.k_range, in.mu_range);
    warn_if_outside(w, what, target, r.lo, r.hi, box, at(r.k_at_lo, r.mu_at_lo), at(r.k_at_hi, r.mu_at_hi), remedy);
  };
  if (in.targets.flow_index) {
    warn("--target-flow-index", in.targets.flow_index->value, [&](double u, double v) {
      double mean = 0.0;
      for (const ColumnSurface& s : f.rsd) mean += s.at(u, v).first;
      return mean / static_cast<double>(f.rsd.size());
    });
  } else {
    for (std::size_t i = 0; i < f.rsd.size(); ++i) {
      const RsdTarget& t = in.targets.per_speed[i];
      warn("target RSD at " + format_number(t.speed_rpm) + " rpm (" + t.source + ")", t.rsd_percent,
           [&](double u, double v) { return f.rsd[i].at(u, v).first; });
    }
  }
  warn("--target-dilation-percent", in.targets.dilation_percent->value,
       [&](double u, double v) { return f.dilation.at(u, v).first; });
  for (const SurrogateCheck& c : surrogate_checks(in, f, runs))
    if (c.misfit.over > 0) w.push_back(misfit_warning(c, in.options.lack_of_fit_z));
  const std::string edges = box_edges_text(std::exp(f.best.x), f.best.y, in.k_range, in.mu_range);
  if (!edges.empty())
    w.push_back("the fit (" + at(std::exp(f.best.x), f.best.y) + ") lies on " + edges +
                ": the targets ask for values beyond the design box there, so the fitted value is the box's end and "
                "its interval is cut by it (widen that range, or the model cannot give the targets together)");
  return w;
}
}  // namespace

std::vector<std::string> design_warnings(const CalibrationModelInput& in,
                                                     const std::vector<CalibrationRunResult>& runs) {
  if (in.options.fit_mu_pp) return k_mu_warnings(in, runs);
  std::vector<std::string> w;
  const KFit f = fit_k(in, runs);
  for (double rpm : in.targets.speeds_rpm) {
    std::vector<DesignPoint> pts;
    for (const auto& [key, m] : rsd_by_point(runs, rpm)) pts.push_back({key.first, m});
    for (const auto& [a, b] : monotonicity_violations(pts)) {
      w.push_back("at " + format_number(rpm) + " rpm the mean RSD falls from K = " + format_number(a) + " to K = " +
                  format_number(b) + " by more than 2 SE: the monotone model does not hold there (a strongly "
                  "cohesive small bed can turn as a solid body); the fit pools those points; narrow --k-range");
    }
  }
  const std::string range = "K in [" + format_number(in.k_range.first) + ", " + format_number(in.k_range.second) + "]";
  const std::string at_lo = "K = " + format_number(in.k_range.first), at_hi = "K = " + format_number(in.k_range.second);
  if (in.targets.flow_index) {
    double lo = 0.0, hi = 0.0;
    for (const MonotoneCurve& c : f.curves) lo += achievable_rsd(c).first, hi += achievable_rsd(c).second;
    const double n = static_cast<double>(f.curves.size());
    warn_if_outside(w, "--target-flow-index", in.targets.flow_index->value, lo / n, hi / n, range, at_lo, at_hi);
    return w;
  }
  for (std::size_t i = 0; i < f.curves.size(); ++i) {
    const RsdTarget& t = in.targets.per_speed[i];
    const auto [lo, hi] = achievable_rsd(f.curves[i]);
    warn_if_outside(w, "target RSD at " + format_number(t.speed_rpm) + " rpm (" + t.source + ")", t.rsd_percent, lo, hi,
                    range, at_lo, at_hi);
  }
  return w;
}

std::vector<std::pair<double, std::optional<double>>> refined_points(const CalibrationModelInput& in,
                                                                    const std::vector<CalibrationRunResult>& runs) {
  std::vector<std::pair<double, std::optional<double>>> out;
  const CalibrationOptions& o = in.options;
  if (o.refine_points == 0) return out;
  if (!o.fit_mu_pp) {
    std::vector<double> design;
    for (const CalibrationRunResult& r : runs) design.push_back(r.K);
    std::sort(design.begin(), design.end());
    design.erase(std::unique(design.begin(), design.end()), design.end());
    for (double k : refined_design(design, fit_k(in, runs).estimate, o.refine_points, o.k_digits)) out.push_back({k, {}});
    return out;
  }
  // On the column(s) where the fit lies (the nearest, or both neighbours when it lies between two by
  // more than a quarter of their spacing): the K-only refinement of that column's K values around the
  // K estimate, so that the surrogate's columns gain resolution where it is read.
  const KMuFit f = fit_k_mu(in, runs);
  const std::vector<double>& mu = f.dilation.mu;
  const double v = f.best.y;
  std::size_t j = 0;
  for (std::size_t c = 1; c < mu.size(); ++c)
    if (std::abs(mu[c] - v) < std::abs(mu[j] - v)) j = c;
  std::vector<std::size_t> columns{j};
  const std::size_t other = v > mu[j] ? j + 1 : (j > 0 ? j - 1 : j);
  if (other != j && other < mu.size() && std::abs(v - mu[j]) > 0.25 * std::abs(mu[other] - mu[j]))
    columns.push_back(other);
  for (std::size_t c : columns)
    for (double k : refined_design(f.dilation.columns[c].K, f.k_estimate, o.refine_points, o.k_digits))
      out.push_back({k, mu[c]});
  return out;
}

namespace {
json runs_json(const std::vector<CalibrationRunResult>& runs) {
  json j = json::array();
  for (const CalibrationRunResult& r : runs) {
    j.push_back({{"run", r.name}, {"batch", r.batch}, {"bond_number", r.K},
                 {"mu_s_pp", r.mu_s_pp ? json(*r.mu_s_pp) : json(nullptr)}, {"speed_rpm", r.speed_rpm},
                 {"seed", r.seed}, {"rsd_percent", r.rsd_percent},
                 {"rsd_se_percent", r.rsd_se_percent ? json(*r.rsd_se_percent) : json(nullptr)},
                 {"dilation_percent", r.dilation_percent}});
  }
  return j;
}

json targets_json(const CalibrationTargets& t) {
  json j;
  for (const RsdTarget& s : t.per_speed)
    j["rsd_per_speed"].push_back({{"speed_rpm", s.speed_rpm}, {"rsd_percent", s.rsd_percent},
                                  {"se_percent", s.se_percent}, {"source", s.source}});
  if (t.flow_index) j["flow_index"] = {{"value_percent", t.flow_index->value}, {"se_percent", t.flow_index->se}};
  if (t.dilation_percent)
    j["dilation"] = {{"value_percent", t.dilation_percent->value}, {"se_percent", t.dilation_percent->se}};
  if (t.bed_mass_kg) j["recordings_bed_mass_kg"] = *t.bed_mass_kg;
  if (t.rig) j["recordings_rig"] = *t.rig;
  j["speeds_rpm"] = t.speeds_rpm;
  return j;
}

// The residual rows: per-speed targets (or the flow index), from the model's value and SE at each.
void add_rsd_residuals(const CalibrationModelInput& in, const std::vector<std::pair<double, double>>& model,
                       CalibrationReport& r) {
  if (in.targets.flow_index) {
    double mean = 0.0, var = 0.0;
    for (const auto& [m, se] : model) mean += m, var += se * se;
    const double n = static_cast<double>(model.size());
    r.residuals.push_back({"flow index", "--target-flow-index", in.targets.flow_index->value, in.targets.flow_index->se,
                           mean / n, std::sqrt(var) / n});
    return;
  }
  for (std::size_t i = 0; i < model.size(); ++i) {
    const RsdTarget& t = in.targets.per_speed[i];
    r.residuals.push_back({"RSD at " + format_number(t.speed_rpm) + " rpm", t.source, t.rsd_percent, t.se_percent,
                           model[i].first, model[i].second});
  }
}

// A column surrogate as {mu_s_pp, bond_number[], value_percent[], se_percent[]} per column.
json columns_json(const ColumnSurface& s) {
  json j = json::array();
  for (std::size_t c = 0; c < s.mu.size(); ++c)
    j.push_back({{"mu_s_pp", s.mu[c]}, {"bond_number", s.columns[c].K}, {"value_percent", s.columns[c].rsd},
                 {"se_percent", s.columns[c].se}});
  return j;
}

json profile_json(const Profile& p, std::size_t max_points) {
  json j = json::array();
  const std::size_t step = std::max<std::size_t>(1, p.x.size() / max_points);
  for (std::size_t i = 0; i < p.x.size(); i += step) j.push_back({p.x[i], p.chi2[i]});
  return j;
}

constexpr std::size_t kPlotCurvePoints = 200;     // points of each fitted curve in the plot
constexpr std::size_t kJsonProfilePoints = 200;   // points of each chi2 profile in calibration.json

// A per-speed target on its plot line.
void set_target(PlotCurve& line, const RsdTarget& t) {
  line.target = t.rsd_percent;
  line.target_se = t.se_percent;
}

// The dilation plot's lines: per design column its points and the surrogate along it, then the
// surrogate at the fitted mu_s_pp (v) with the target.
std::vector<PlotCurve> dilation_lines(const KMuFit& f, const std::vector<CalibrationRunResult>& runs,
                                      const std::vector<double>& grid, double v, const ValueTarget& target) {
  std::vector<PlotCurve> lines;
  const auto by_point = dilation_by_point(runs);
  for (double mu : f.dilation.mu) {
    PlotCurve c;
    c.label = "mu_s_pp = " + format_number(mu, 3);
    for (const auto& [key, m] : by_point)
      if (key.second == mu) c.K.push_back(key.first), c.mean.push_back(m.mean), c.se.push_back(m.se);
    for (double k : grid) c.curve_K.push_back(k), c.curve.push_back(f.dilation.at(std::log(k), mu).first);
    lines.push_back(c);
  }
  PlotCurve fit;
  fit.label = "at the fitted mu_s_pp = " + format_number(v, 3);
  fit.summary = true;
  fit.target = target.value;
  fit.target_se = target.se;
  for (double k : grid) fit.curve_K.push_back(k), fit.curve.push_back(f.dilation.at(std::log(k), v).first);
  lines.push_back(fit);
  return lines;
}

void report_k(const CalibrationModelInput& in, const std::vector<CalibrationRunResult>& runs, CalibrationReport& r) {
  const KFit f = fit_k(in, runs);
  r.K = fitted_value(f.estimate);
  r.chi2_min = f.estimate.chi2_min;
  std::vector<std::pair<double, double>> model;
  const std::vector<double> grid = log_spaced(in.k_range.first, in.k_range.second, kPlotCurvePoints);
  for (std::size_t i = 0; i < f.curves.size(); ++i) {
    const MonotoneCurve& c = f.curves[i];
    model.push_back(c.at(r.K.best));
    PlotCurve ps;
    const double rpm = in.targets.speeds_rpm[i];
    ps.label = format_number(rpm) + " rpm";
    if (!in.targets.flow_index) set_target(ps, in.targets.per_speed[i]);
    json design = json::array();
    for (const auto& [key, m] : rsd_by_point(runs, rpm)) {
      ps.K.push_back(key.first), ps.mean.push_back(m.mean), ps.se.push_back(m.se);
      design.push_back({{"bond_number", key.first}, {"rsd_mean_percent", m.mean}, {"rsd_se_percent", m.se}, {"runs", m.n}});
    }
    for (double k : grid) ps.curve_K.push_back(k), ps.curve.push_back(c.at(k).first);
    r.fit["per_speed"].push_back({{"speed_rpm", rpm}, {"design_points", design},
                                  {"monotone_fit", {{"bond_number", c.K}, {"rsd_percent", c.rsd}, {"se_percent", c.se}}}});
    r.rsd_plot.push_back(ps);
  }
  if (in.targets.flow_index) r.rsd_plot.push_back(flow_index_line(r.rsd_plot, *in.targets.flow_index));
  add_rsd_residuals(in, model, r);
  r.fit["method"] = "isotonic (non-decreasing) fit of the seeds' mean RSD vs K per speed, weights 1/SE^2, linear in "
                    "ln K between design points; chi2 over the targets; 68 % interval at delta chi2 = 1";
  r.fit["chi2_profile_K"] = profile_json(f.profile, kJsonProfilePoints);
}

void report_k_mu(const CalibrationModelInput& in, const std::vector<CalibrationRunResult>& runs, CalibrationReport& r) {
  const KMuFit f = fit_k_mu(in, runs);
  r.K = fitted_value(f.k_estimate);
  r.mu_s_pp = fitted_value(f.mu_estimate);
  r.chi2_min = f.k_estimate.chi2_min;
  const double u = std::log(r.K.best), v = r.mu_s_pp->best;
  std::vector<std::pair<double, double>> model;
  const std::vector<double> grid = log_spaced(in.k_range.first, in.k_range.second, kPlotCurvePoints);
  for (std::size_t i = 0; i < f.rsd.size(); ++i) {
    model.push_back(f.rsd[i].at(u, v));
    PlotCurve ps;
    const double rpm = in.targets.speeds_rpm[i];
    ps.label = format_number(rpm) + " rpm";
    if (!in.targets.flow_index) set_target(ps, in.targets.per_speed[i]);
    const auto by_point = rsd_by_point(runs, rpm);
    double nearest_mu = by_point.begin()->first.second;  // the design's mu closest to the fit
    for (const auto& [key, m] : by_point) {
      if (std::abs(key.second - v) < std::abs(nearest_mu - v)) nearest_mu = key.second;
    }
    for (const auto& [key, m] : by_point) {
      if (key.second == nearest_mu) ps.K.push_back(key.first), ps.mean.push_back(m.mean), ps.se.push_back(m.se);
    }
    for (double k : grid) ps.curve_K.push_back(k), ps.curve.push_back(f.rsd[i].at(std::log(k), v).first);
    r.fit["per_speed"].push_back({{"speed_rpm", rpm}, {"surrogate_columns", columns_json(f.rsd[i])},
                                  {"plotted_design_mu_s_pp", nearest_mu}});
    r.rsd_plot.push_back(ps);
  }
  if (in.targets.flow_index) r.rsd_plot.push_back(flow_index_line(r.rsd_plot, *in.targets.flow_index));
  r.dilation_plot = dilation_lines(f, runs, grid, v, *in.targets.dilation_percent);
  add_rsd_residuals(in, model, r);
  const auto [d, dse] = f.dilation.at(u, v);
  r.residuals.push_back({"dilation", "--target-dilation-percent", in.targets.dilation_percent->value,
                         in.targets.dilation_percent->se, d, dse});
  r.fit["method"] = "surrogates from the design's mu_s_pp columns: along each column the isotonic fit of the seeds' "
                    "mean RSD vs K per speed (weights 1/SE^2) and the mean dilation joined linearly, both linear in "
                    "ln K between points; linear in mu_s_pp between columns; chi2 minimised by NLopt LN_BOBYQA from "
                    "the best point of the profile grids; 68 % intervals from the profiles at delta chi2 = 1";
  r.fit["dilation_surrogate_columns"] = columns_json(f.dilation);
  for (const SurrogateCheck& c : surrogate_checks(in, f, runs)) {
    const SurfacePoint& p = c.points[c.misfit.worst];
    const double z = c.misfit.z[c.misfit.worst];
    r.fit["lack_of_fit"].push_back(
        {{"speed_rpm", c.speed_rpm}, {"pooled_se", "the seeds' scatter relative to each point's mean, pooled"},
         {"max_abs_z", std::isfinite(z) ? json(std::abs(z)) : json(nullptr)},  // null: no pool (one run per point)
         {"at_bond_number", std::exp(p.u)}, {"at_mu_s_pp", p.v}, {"runs_mean_percent", p.y},
         {"fit_percent", c.misfit.model_at_worst}, {"points_over_limit", c.misfit.over},
         {"limit_z", in.options.lack_of_fit_z}});
  }
  r.fit["chi2_profile_K"] = profile_json(f.k_profile, kJsonProfilePoints);
  r.fit["chi2_profile_mu_s_pp"] = profile_json(f.mu_profile, kJsonProfilePoints);
}
}  // namespace

CalibrationReport calibration_report(const CalibrationModelInput& in, const std::vector<CalibrationRunResult>& runs) {
  CalibrationReport r;
  r.mu_dynamic_gap = in.options.mu_dynamic_gap;
  if (in.options.fit_mu_pp) {
    report_k_mu(in, runs, r);
  } else {
    report_k(in, runs, r);
  }
  r.targets = static_cast<int>(r.residuals.size());
  r.runs = runs_json(runs);
  r.targets_json = targets_json(in.targets);
  return r;
}

}  // namespace vgdr::scenarios
