// What `vgdr calibrate` found and how it is written: calibrated_material.toml (a material preset with
// the fitted values and, in comments, their 68 % intervals, the targets, the scale the calibration holds
// at and the command that made it), calibration.json (every run, the fit, the residual per speed) and
// rsd_vs_K.png (RSD vs K per speed: the runs' means with their SE, the fitted curve, the target, the
// fitted K and its interval).
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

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

// One speed of the RSD-vs-K plot: the design points (K, mean RSD, SE), the fitted curve, the target.
struct PlotSpeed {
  double speed_rpm = 0.0;
  std::vector<double> K, mean, se;        // design points (at the fitted mu with --fit mu_pp: the nearest)
  std::vector<double> curve_K, curve_rsd;  // the fitted model
  std::optional<double> target;           // per-speed target [%], when there is one
};

struct CalibrationReport {
  FittedValue K;
  std::optional<FittedValue> mu_s_pp;
  double mu_dynamic_gap = 0.1;
  double chi2_min = 0.0;
  int targets = 0;  // number of chi2 terms
  std::vector<Residual> residuals;
  std::vector<PlotSpeed> plot;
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

// rsd_vs_K.png (.dat, .gp) in `folder`; returns the plot's warning ("" when rendered).
std::string write_calibration_plot(const std::filesystem::path& folder, const CalibrationReport& r);

}  // namespace vgdr::scenarios
