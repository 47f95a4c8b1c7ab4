#include "scenarios/studies/calibration_output.h"

#include "scenarios/schema/paper_hopper.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "dsp/format.h"
#include "scenarios/report/plot.h"
#include "scenarios/run/run_command.h"

namespace vgdr::scenarios {
using nlohmann::json;

FittedValue fitted_value(const ProfileEstimate& e) { return {e.best, e.lo, e.hi, e.lo_open, e.hi_open}; }

namespace {
// A TOML basic string: quotes, backslashes and control characters escaped.
std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// "6.25 (68 %: 5.1 .. 7.4)" with "<=" / ">=" marking an open end.
std::string interval_text(const FittedValue& v) {
  return format_number(v.best, 4) + " (68 % interval: " + (v.lo_open ? "<= " : "") + format_number(v.lo, 3) +
         " .. " + (v.hi_open ? ">= " : "") + format_number(v.hi, 3) + ")";
}

json fitted_json(const FittedValue& v) {
  return {{"best", v.best}, {"lo_68", v.lo}, {"hi_68", v.hi}, {"lo_open", v.lo_open}, {"hi_open", v.hi_open}};
}

// The comment lines of the preset: what was fitted, to what, at which scale, by which command.
std::string preset_comments(const Scenario& base, const CalibrationReport& r, const std::string& command) {
  std::ostringstream c;
  c << "# Material preset made by `vgdr calibrate` (docs/calibration.md). Command:\n#   " << command << "\n"
    << "# Fitted: bond_number K = " << interval_text(r.K);
  const double d_ref = base.material.bond_number_reference_diameter_m, d = nominal_diameter_m(base.bed);
  if (d_ref > 0.0 && d_ref != d) {
    c << ", K at grains of " << format_number(d_ref) << " m (the preset's reference size; the runs' " << format_number(d)
      << " m grains used K x d_ref / d = " << format_number(r.K.best * d_ref / d, 4) << ")";
  } else {
    c << ", K at grains of " << format_number(d) << " m";
  }
  if (r.mu_s_pp) c << "; mu_s_pp = " << interval_text(*r.mu_s_pp) << ", mu_d_pp = mu_s_pp - " << r.mu_dynamic_gap;
  c << ". chi2 = " << format_number(r.chi2_min, 3) << " over " << r.targets << " targets.\n# Targets (model at the fit):\n";
  for (const Residual& t : r.residuals) {
    c << "#   " << t.what << ": " << format_number(t.target, 4) << " +- " << format_number(t.target_se, 2) << " ("
      << t.source << "); model " << format_number(t.model, 4) << " +- " << format_number(t.model_se, 2) << "\n";
  }
  c << "# Scale it holds at: grains " << base.bed.size_kind << " d = " << format_number(nominal_diameter_m(base.bed))
    << " m, drum " << format_number(base.drum.diameter_m) << " m x " << format_number(base.drum.length_m) << " m"
    << (base.drum.periodic ? " (periodic slice)" : " (closed)") << ", fill " << format_number(base.bed.fill_fraction)
    << ", rig " << rig_fingerprint(base) << " (the scenario " << base.file << "), band "
    << format_number(base.analysis.band_lo_hz) << "-" << format_number(base.analysis.band_hi_hz) << " Hz, record "
    << format_number(base.run.record_duration_s) << " s.\n"
    << "# Everything else is the scenario's material. At another grain size the preset's K*d rule\n"
    << "# (bond_number_reference_diameter_m) rescales K; whether that carries the fit is not measured here.\n";
  return c.str();
}
}  // namespace

std::string calibrated_material_toml(const Scenario& base, const CalibrationReport& r, const std::string& command) {
  const MaterialSpec& m = base.material;
  const double mu_s = r.mu_s_pp ? r.mu_s_pp->best : m.dem.mu_s_pp;
  const double mu_d = r.mu_s_pp ? dynamic_friction(r.mu_s_pp->best, r.mu_dynamic_gap) : m.dem.mu_d_pp;
  std::ostringstream t;
  t << preset_comments(base, r, command) << "[material]\n"
    << "name = " << toml_string(m.name + "_calibrated") << "\n"
    << "description = " << toml_string("calibrated by vgdr calibrate from " + m.name + ": K " + interval_text(r.K)) << "\n"
    << "density_kg_m3 = " << format_number(m.dem.density_kg_m3) << "\n"
    << "bulk_density_kg_m3 = " << format_number(m.bulk_density_kg_m3) << "\n"
    << "paper_flow_index = " << format_number(m.paper_flow_index) << "\n"
    << "paper_bond_number = " << format_number(m.paper_bond_number) << "\n"
    << "K1_N_m = " << format_number(m.dem.K1_N_m) << "\n"
    << "restitution = " << format_number(m.dem.restitution) << "\n"
    << "tangential_stiffness_ratio = " << format_number(m.dem.tangential_stiffness_ratio) << "\n"
    << "mu_s_pp = " << format_number(mu_s) << "\n"
    << "mu_d_pp = " << format_number(mu_d) << "\n"
    << "mu_s_pw = " << format_number(m.dem.mu_s_pw) << "\n"
    << "mu_d_pw = " << format_number(m.dem.mu_d_pw) << "\n"
    << "bond_number = " << format_number(r.K.best) << "\n"
    << "bond_number_reference_diameter_m = " << format_number(m.bond_number_reference_diameter_m) << "\n"
    << "cohesion_range_m = " << format_number(m.dem.cohesion_range_m) << "\n";
  // The powder's own Table 4 cells travel with it, so a hopper map of the calibrated file compares them.
  if (!m.paper_hopper_regimes.empty()) {
    t << "# The paper's Table 4 cells of the scenario's material, carried for hopper-matrix's comparison;\n"
         "# the fit does not read them (its targets are the lines at the top).\n";
    t << "paper_hopper_regimes = " << paper_hopper_regimes_toml(m.paper_hopper_regimes) << "\n";
  }
  return t.str();
}

json calibration_json(const std::filesystem::path& scenario_file, const CalibrationReport& r,
                      const std::string& command) {
  json j;
  j["command"] = command;
  j["scenario"] = scenario_file.string();
  j["targets"] = r.targets_json;
  j["fitted"]["bond_number"] = fitted_json(r.K);
  if (r.mu_s_pp) {
    j["fitted"]["mu_s_pp"] = fitted_json(*r.mu_s_pp);
    j["fitted"]["mu_d_pp_rule"] = "mu_s_pp - " + format_number(r.mu_dynamic_gap);
  }
  j["chi2_min"] = r.chi2_min;
  j["chi2_terms"] = r.targets;
  j["residuals"] = json::array();
  for (const Residual& t : r.residuals) {
    const double pull = (t.model - t.target) / std::sqrt(t.model_se * t.model_se + t.target_se * t.target_se);
    j["residuals"].push_back({{"what", t.what}, {"source", t.source}, {"target", t.target}, {"target_se", t.target_se},
                              {"model", t.model}, {"model_se", t.model_se}, {"residual", t.model - t.target},
                              {"pull", std::isfinite(pull) ? json(pull) : json(nullptr)}});
  }
  j["fit"] = r.fit;
  j["runs"] = r.runs;
  j["warnings"] = r.warnings;
  return j;
}

PlotCurve flow_index_line(const std::vector<PlotCurve>& speeds, const ValueTarget& target) {
  if (speeds.empty()) throw std::invalid_argument("flow_index_line: no speeds");
  PlotCurve fi;
  fi.label = "flow index";
  fi.summary = true;
  fi.target = target.value;
  fi.target_se = target.se;
  const double n = static_cast<double>(speeds.size());
  for (std::size_t k = 0; k < speeds.front().K.size(); ++k) {
    const double K = speeds.front().K[k];
    double sum = 0.0, var = 0.0;
    bool everywhere = true;
    for (const PlotCurve& s : speeds) {
      const auto at = std::find(s.K.begin(), s.K.end(), K);
      if (at == s.K.end()) { everywhere = false; break; }
      const auto m = static_cast<std::size_t>(at - s.K.begin());
      sum += s.mean[m];
      var += s.se[m] * s.se[m];
    }
    if (!everywhere) continue;
    fi.K.push_back(K), fi.mean.push_back(sum / n), fi.se.push_back(std::sqrt(var) / n);
  }
  fi.curve_K = speeds.front().curve_K;
  fi.curve.assign(fi.curve_K.size(), 0.0);
  for (const PlotCurve& s : speeds) {
    if (s.curve.size() != fi.curve.size()) throw std::invalid_argument("flow_index_line: the speeds' curves differ in length");
    for (std::size_t k = 0; k < s.curve.size(); ++k) fi.curve[k] += s.curve[k] / n;
  }
  return fi;
}

PlotSpec calibration_plot_spec(const std::vector<PlotCurve>& lines, const FittedValue& K, const std::string& title,
                               const std::string& y_label) {
  static const char* const palette[] = {"#1f4e9c", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf"};
  constexpr std::size_t kColours = sizeof palette / sizeof *palette;
  constexpr int kDashed = 2;  // gnuplot dashtype of the targets
  PlotSpec spec;
  spec.title = title;
  spec.x_label = "Bond number K";
  spec.y_label = y_label;
  spec.log_x = true;
  spec.shaded_x_bands = {{K.lo, K.hi}};
  spec.shaded_band_title = "68 % interval of K";
  if (!lines.empty() && !lines.front().curve_K.empty())
    spec.x_range = std::pair{lines.front().curve_K.front(), lines.front().curve_K.back()};  // the design range
  double y_lo = 1e300, y_hi = -1e300;
  std::size_t coloured = 0;
  for (const PlotCurve& c : lines) {
    const std::string color = c.summary ? "#000000" : palette[coloured++ % kColours];
    if (!c.K.empty()) spec.series.push_back({c.label + ": runs", c.K, c.mean, "points", color, 1.5, false, c.se});
    if (!c.curve_K.empty()) spec.series.push_back({c.label + ": fit", c.curve_K, c.curve, "lines", color, 2.0, false, {}});
    for (std::size_t k = 0; k < c.mean.size(); ++k) {
      y_lo = std::min(y_lo, c.mean[k] - c.se[k]);
      y_hi = std::max(y_hi, c.mean[k] + c.se[k]);
    }
    for (double y : c.curve) y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
    if (!c.target || c.curve_K.empty()) continue;
    std::string text = c.label + ": target " + format_number(*c.target, 4) + " %";
    if (c.target_se) text += " +- " + format_number(*c.target_se, 2) + " %";
    PlotSeries target{text, {c.curve_K.front(), c.curve_K.back()}, {*c.target, *c.target}, "lines", color, 1.5, false, {}};
    target.dash_type = kDashed;
    spec.series.push_back(target);
    y_lo = std::min(y_lo, *c.target), y_hi = std::max(y_hi, *c.target);
  }
  if (y_hi > y_lo) {
    spec.series.push_back({"fitted K = " + format_number(K.best, 3), {K.best, K.best}, {y_lo, y_hi}, "lines",
                           "#000000", 2.5, false, {}});
  }
  return spec;
}

std::string write_calibration_plots(const std::filesystem::path& folder, const CalibrationReport& r) {
  const std::string title = r.mu_s_pp ? "RSD vs K per speed at the fitted mu_s_pp = " + format_number(r.mu_s_pp->best, 3) +
                                            " (runs: the nearest design mu_s_pp, mean +- SE over seeds)"
                                      : "RSD vs K per speed (runs: mean +- SE over seeds)";
  std::string warnings = write_plot(
      folder, "rsd_vs_K", calibration_plot_spec(r.rsd_plot, r.K, title, "RSD of the band-passed load cell [% of bed weight]"));
  if (r.dilation_plot.empty()) return warnings;
  const std::string w = write_plot(
      folder, "dilation_vs_K",
      calibration_plot_spec(r.dilation_plot, r.K,
                            "Dilation vs K per design mu_s_pp (runs: mean +- SE over speeds and seeds) and at the "
                            "fitted mu_s_pp",
                            "dilation of the bed [%]"));
  if (!w.empty()) warnings += (warnings.empty() ? "" : "; ") + w;
  return warnings;
}

}  // namespace vgdr::scenarios
