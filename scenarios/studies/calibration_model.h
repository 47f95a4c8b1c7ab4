// The fit of `vgdr calibrate` from its runs' results (scenarios/studies/calibrate.h for the method):
// for K alone, the monotone curves per speed and the chi2 profile over K; with --fit mu_pp, the
// surrogates from the design's friction columns (fit_column_surface), their NLopt minimum and the two
// profiles. From it: the warnings for targets out of reach, the second batch's points and the report
// that is written.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "scenarios/studies/calibrate.h"
#include "scenarios/studies/calibration_output.h"

namespace vgdr::scenarios {

// One finished run, read from its summary.json.
struct CalibrationRunResult {
  std::string name;  // its folder
  int batch = 1;     // 1: the design, 2: the refined batch
  double K = 0.0;
  std::optional<double> mu_s_pp;
  double speed_rpm = 0.0;
  std::int64_t seed = 0;
  double rsd_percent = 0.0;
  std::optional<double> rsd_se_percent;  // its record-length SE
  double dilation_percent = 0.0;
};

// What the fit reads besides the runs.
struct CalibrationModelInput {
  const Scenario& base;
  const CalibrationTargets& targets;
  std::pair<double, double> k_range;
  std::pair<double, double> mu_range;  // with --fit mu_pp
  const CalibrationOptions& options;
};

// The first batch's warnings. K alone: per speed, where the mean RSD falls with K by more than 2 SE
// (monotonicity_violations: the monotone model does not hold there), and the targets no K in the range
// reaches, each with the nearest achievable value. With --fit mu_pp: the targets (flow index or RSD
// per speed, and the dilation) that the surrogates reach nowhere in the design box, each with the
// nearest achievable value and where (reach_in_box), an RSD that falls with K (a column's monotone fit
// misses its points by more than lack_of_fit_z pooled SEs), and a fit that lies on the box's edge.
std::vector<std::string> design_warnings(const CalibrationModelInput& in,
                                                     const std::vector<CalibrationRunResult>& runs);

// The second batch's points (K, mu_s_pp or none), from the first batch's fit; none when
// options.refine_points is 0.
std::vector<std::pair<double, std::optional<double>>> refined_points(const CalibrationModelInput& in,
                                                                    const std::vector<CalibrationRunResult>& runs);

// The fit on all runs, as the report the outputs are written from.
CalibrationReport calibration_report(const CalibrationModelInput& in, const std::vector<CalibrationRunResult>& runs);

}  // namespace vgdr::scenarios
