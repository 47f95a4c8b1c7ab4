// What `vgdr calibrate` found and how it is written: calibrated_material.toml (a material preset with
// the fitted values and, in comments, their 68 % intervals, the targets, the scale the calibration holds
// at and the command that made it), calibration.json (every run, the fit, the residual per speed) and
// rsd_vs_K.png (RSD vs K per speed, and the flow index when it is the target: the runs' means with their
// SE, the fitted curve, the target, the fitted K and its interval) and, with --fit mu_pp,
// dilation_vs_K.png (the dilation per design friction column, the surrogate at the fitted friction, the
// target).
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/report/plot.h"
#include "scenarios/schema/scenario.h"
#include "scenarios/studies/calibration_fit.h"

namespace vgdr::scenarios {

// One fitted parameter: its best value and the 68 % interval (an end is open where the profile stays
// within delta chi2 = 1 up to the design range's end: the true 68 % end lies beyond, or at, it).
struct FittedValue {
  double best = 0.0;
  double lo = 0.0;
  double hi = 0.0;
  bool lo_open = false;
  bool hi_open = false;
};
FittedValue fitted_value(const ProfileEstimate& e);

// A target and the model at the fitted parameters: residual = model - target, pull = residual /
// sqrt(model_se^2 + target_se^2).
struct Residual {
  std::string what;    // "RSD at 5 rpm", "flow index", "dilation"
  std::string source;  // the recording or the flag it came from
  double target = 0.0, target_se = 0.0, model = 0.0, model_se = 0.0;
};

// One line of a calibration plot against the Bond number K [-]: the design points (K, mean, SE of the
// mean), the fitted model along K and, when the line has one, its target with the target's SE. Values
// in %: the RSD of the band-passed load cell relative to the bed weight, the flow index (the mean RSD
// over the speeds) or the dilation.
struct PlotCurve {
  std::string label;                    // "5 rpm", "flow index", "mu_s_pp = 0.3"
  std::vector<double> K, mean, se;      // design points (with --fit mu_pp, the RSD's: the nearest column's)
  std::vector<double> curve_K, curve;   // the fitted model (empty: points only)
  std::optional<double> target, target_se;
  bool summary = false;  // a line summarising the others (the flow index, the fit at the fitted friction)
};

// The flow-index line of a calibration against a flow-index target: the design points are the K values
// every speed has, each with the mean of the speeds' means and SE sqrt(sum SE^2) / n; the curve is the
// mean of the speeds' curves (all on one K grid). Preconditions: `speeds` not empty, their curves on the
// same K grid.
PlotCurve flow_index_line(const std::vector<PlotCurve>& speeds, const ValueTarget& target);

struct CalibrationReport {
  FittedValue K;
  std::optional<FittedValue> mu_s_pp;
  double mu_dynamic_gap = 0.1;
  double chi2_min = 0.0;
  int targets = 0;  // number of chi2 terms
  std::vector<Residual> residuals;
  std::vector<PlotCurve> rsd_plot;       // per speed, then the flow index when it is the target
  std::vector<PlotCurve> dilation_plot;  // with --fit mu_pp: per design column, then at the fitted mu_s_pp
  std::vector<std::string> warnings;
  nlohmann::json runs = nlohmann::json::array();  // every run: name, batch, K, mu, rpm, seed, rsd, SE, dilation
  nlohmann::json fit;                             // the method's details (design points, curves, profiles)
  nlohmann::json targets_json;                    // the targets as given
};

// The text of calibrated_material.toml: `base` with bond_number (and mu_s_pp, mu_d_pp) replaced by
// the fitted values, name "<name>_calibrated", and comments giving the intervals, targets, scale
// (grain size, drum, rig) and `command`. It binds as a preset (bind_material).
std::string calibrated_material_toml(const Scenario& base, const CalibrationReport& r, const std::string& command);

// calibration.json's object.
nlohmann::json calibration_json(const std::filesystem::path& scenario_file, const CalibrationReport& r,
                                const std::string& command);

// The plot of `lines` against K (log axis over the first curve's K range): each line's design points with
// error bars and its curve in one colour (the flow index, and a line at the fitted friction, in black),
// each target dashed in its line's colour with its value and SE in the legend, the fitted K as a vertical
// line and its 68 % interval shaded.
PlotSpec calibration_plot_spec(const std::vector<PlotCurve>& lines, const FittedValue& K, const std::string& title,
                               const std::string& y_label);

// rsd_vs_K.png and, when r.dilation_plot has lines, dilation_vs_K.png (each with .dat, .gp) in `folder`;
// returns the plots' warnings joined by "; " ("" when both rendered).
std::string write_calibration_plots(const std::filesystem::path& folder, const CalibrationReport& r);

}  // namespace vgdr::scenarios
