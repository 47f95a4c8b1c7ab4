#include "scenarios/studies/bond_sweep.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "dsp/statistics.h"
#include "scenarios/report/analysis_report.h"
#include "scenarios/report/plot.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/schema/schema.h"
#include "scenarios/studies/run_summary.h"
#include "scenarios/studies/sweep.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using json = nlohmann::json;

std::string bond_regime(std::size_t avalanches, double mean_drop_deg, const BondRegimeRule& rule) {
  if (avalanches == 0 || mean_drop_deg < rule.discrete_min_drop_deg) return "continuous";
  if (mean_drop_deg >= rule.system_min_drop_deg) return "system-size avalanches";
  return "discrete avalanches";
}

namespace {

struct Row {
  double K = 0.0;
  double K_used = 0.0;
  double rsd_percent = 0.0;
  double avalanches = 0.0;
  double mean_drop_deg = 0.0;
  double avalanche_rate_hz = 0.0;
  double com_angle_mean_deg = 0.0;
  double com_angle_sd_deg = 0.0;
  double inertia_sd_kg_m2 = 0.0;
  double inertia_rsd_percent = 0.0;
  double dilation_percent = 0.0;
  std::string regime;
};

std::string k_tag(double K) {
  char b[32];
  std::snprintf(b, sizeof b, "K%05.1f", K);
  return b;
}

// The child runs' overrides, one per K, each checked by reading its scenario before any run starts.
std::vector<ScenarioOverrides> checked_overrides(const fs::path& scenario_file, const BondSweepOptions& o) {
  if (o.bond_numbers.size() < 2) throw std::invalid_argument("--bond-numbers: give at least two values");
  for (double K : o.bond_numbers) {
    if (!(K >= 0.0) || K > 1000.0)
      throw std::invalid_argument("--bond-numbers: " + format_number(K) + " is outside [0, 1000]");
  }
  // Two runs sharing one folder would overwrite each other's results.
  refuse_colliding_values("--bond-numbers", o.bond_numbers, k_tag);
  check_study_farm_flags(o.farm);
  std::vector<ScenarioOverrides> overrides;
  for (double K : o.bond_numbers) {
    ScenarioOverrides ov;
    ov.set = o.set;
    for (const std::string& item : threads_set_items(o.farm)) ov.set.push_back(item);
    ov.set.push_back("material.bond_number=" + format_number(K));
    (void)read_scenario_with_overrides(scenario_file, ov);
    overrides.push_back(std::move(ov));
  }
  return overrides;
}

// The row of the run at Bond number K from its summary.json.
Row read_row(const fs::path& run_dir, double K) {
  const RunSummary s = RunSummary::read(run_dir);
  Row r;
  r.K = K;
  r.K_used = s.number({"material", "bond_number_used"});
  r.rsd_percent = s.number({"rsd_percent"});
  r.avalanches = s.number({"truth", "avalanches"});
  r.mean_drop_deg = s.number({"truth", "avalanche_mean_drop_deg"});
  r.avalanche_rate_hz = s.number({"truth", "avalanche_rate_hz"});
  r.com_angle_mean_deg = s.number({"truth", "com_angle_mean_deg"});
  r.com_angle_sd_deg = s.number({"truth", "com_angle_sd_deg"});
  r.inertia_sd_kg_m2 = s.number({"truth", "moment_of_inertia_sd_kg_m2"});
  r.inertia_rsd_percent = s.number({"truth", "moment_of_inertia_rsd_percent"});
  r.dilation_percent = s.number({"bed", "dilation_percent"});
  r.regime = bond_regime(static_cast<std::size_t>(r.avalanches), r.mean_drop_deg);
  return r;
}

json fit_json(const dsp::LinearFit& fit, const std::string& unit) {
  return {{"slope_" + unit, fit.slope}, {"intercept_" + unit, fit.intercept}, {"r_squared", fit.r_squared}};
}

// bond_sweep.json: the runs, the regime rule and both straight-line fits.
json bond_sweep_json(const fs::path& scenario_file, const std::vector<Row>& rows, const dsp::LinearFit& fit_inertia,
                     const dsp::LinearFit& fit_rsd) {
  json result;
  result["scenario"] = scenario_file.string();
  result["avalanche_definition"] = "drop of the bed's centre-of-mass angle about the drum axis by >= 1 deg";
  const BondRegimeRule rule;
  result["regime_rule"] = {{"discrete_min_drop_deg", rule.discrete_min_drop_deg},
                           {"system_min_drop_deg", rule.system_min_drop_deg}};
  for (const Row& r : rows) {
    result["runs"].push_back({{"bond_number", r.K}, {"bond_number_used", r.K_used}, {"rsd_percent", r.rsd_percent},
                              {"avalanches", r.avalanches}, {"avalanche_mean_drop_deg", r.mean_drop_deg},
                              {"avalanche_rate_hz", r.avalanche_rate_hz}, {"com_angle_mean_deg", r.com_angle_mean_deg},
                              {"com_angle_sd_deg", r.com_angle_sd_deg}, {"moment_of_inertia_sd_kg_m2", r.inertia_sd_kg_m2},
                              {"moment_of_inertia_rsd_percent", r.inertia_rsd_percent},
                              {"dilation_percent", r.dilation_percent}, {"regime", r.regime}});
  }
  result["fit_inertia_sd_vs_K"] = fit_json(fit_inertia, "kg_m2");
  result["fit_rsd_vs_K"] = fit_json(fit_rsd, "percent");
  return result;
}

void write_bond_sweep_csv(const fs::path& file, const std::vector<Row>& rows) {
  std::vector<std::vector<double>> cols(11);
  for (const Row& r : rows) {
    const double v[] = {r.K, r.K_used, r.rsd_percent, r.avalanches, r.mean_drop_deg, r.avalanche_rate_hz,
                        r.com_angle_mean_deg, r.com_angle_sd_deg, r.inertia_sd_kg_m2, r.inertia_rsd_percent,
                        r.dilation_percent};
    for (std::size_t c = 0; c < cols.size(); ++c) cols[c].push_back(v[c]);
  }
  write_csv(file,
            {"bond_number", "bond_number_used", "rsd_percent", "avalanches", "avalanche_mean_drop_deg",
             "avalanche_rate_hz", "com_angle_mean_deg", "com_angle_sd_deg", "moment_of_inertia_sd_kg_m2",
             "moment_of_inertia_rsd_percent", "dilation_percent"},
            cols);
}

// bond_sweep.md (also printed): the rule, one table row per run, the two fits.
std::string bond_sweep_markdown(const fs::path& scenario_file, const std::vector<Row>& rows,
                                const dsp::LinearFit& fit_inertia, const dsp::LinearFit& fit_rsd) {
  const BondRegimeRule rule;
  std::ostringstream md;
  md << "# Bond-number sweep: " << scenario_file.filename().string() << "\n\n"
     << "Avalanche = a drop of the bed's centre-of-mass angle about the drum axis by at least 1 deg (ground truth). "
     << "Regime: continuous when the mean drop is below " << rule.discrete_min_drop_deg
     << " deg, system-size avalanches at or above " << rule.system_min_drop_deg << " deg, discrete avalanches between.\n\n"
     << "| K | K used | RSD [%] | avalanches | mean drop [deg] | COM angle [deg] | SD(I) [kg m^2] | SD(I)/I [%] | "
        "dilation [%] | regime |\n|---|---|---|---|---|---|---|---|---|---|\n";
  char line[512];
  for (const Row& r : rows) {
    std::snprintf(line, sizeof line, "| %g | %.3g | %.3g | %.0f | %.2g | %.1f +- %.2f | %.3g | %.3g | %.3g | %s |\n",
                  r.K, r.K_used, r.rsd_percent, r.avalanches, r.mean_drop_deg, r.com_angle_mean_deg,
                  r.com_angle_sd_deg, r.inertia_sd_kg_m2, r.inertia_rsd_percent, r.dilation_percent, r.regime.c_str());
    md << line;
  }
  std::snprintf(line, sizeof line,
                "\nSD(I) vs K: slope %.4g kg m^2 per unit K, intercept %.4g kg m^2, R^2 = %.3f.\n"
                "RSD vs K: slope %.4g %% per unit K, R^2 = %.3f.\n",
                fit_inertia.slope, fit_inertia.intercept, fit_inertia.r_squared, fit_rsd.slope, fit_rsd.r_squared);
  md << line;
  return md.str();
}

// <stem>.png: the runs' y against K with the least-squares line; returns the plot's warning (or "").
std::string plot_vs_k(const fs::path& folder, const std::string& stem, const std::string& title,
                      const std::string& y_label, const std::vector<double>& Ks, const std::vector<double>& y,
                      const dsp::LinearFit& fit) {
  PlotSpec spec;
  spec.title = title;
  spec.x_label = "Bond number K";
  spec.y_label = y_label;
  PlotSeries pts;
  pts.title = "runs";
  pts.x = Ks;
  pts.y = y;
  pts.style = "linespoints";
  pts.color = "#1f4e9c";
  PlotSeries line_fit;
  char t[96];
  std::snprintf(t, sizeof t, "least-squares line, R^2 = %.3f", fit.r_squared);
  line_fit.title = t;
  line_fit.x = {Ks.front(), Ks.back()};
  line_fit.y = {fit.slope * Ks.front() + fit.intercept, fit.slope * Ks.back() + fit.intercept};
  line_fit.color = "#d62728";
  spec.series = {pts, line_fit};
  return write_plot(folder, stem, spec);
}

}  // namespace

int run_bond_sweep(const fs::path& scenario_file, const BondSweepOptions& o, const fs::path& out_dir,
                   RunFarm& farm) {
  const std::vector<ScenarioOverrides> overrides = checked_overrides(scenario_file, o);
  ResultsDir out(out_dir);
  std::vector<fs::path> dirs;
  std::vector<FarmRun> runs;
  for (std::size_t i = 0; i < o.bond_numbers.size(); ++i) {
    dirs.push_back(out.path(k_tag(o.bond_numbers[i])));
    runs.push_back(study_run(dirs.back().filename().string(), child_run_args(scenario_file, dirs.back(), overrides[i]),
                             dirs.back(), read_scenario_with_overrides(scenario_file, overrides[i])));
  }
  const Scenario first = read_scenario_with_overrides(scenario_file, overrides.front());
  run_study_runs(farm, runs, study_farm_settings(o.farm, first, scenario_file, out.staging_dir()), "bond-sweep");

  std::vector<Row> rows;
  for (std::size_t i = 0; i < dirs.size(); ++i) rows.push_back(read_row(dirs[i], o.bond_numbers[i]));
  std::vector<double> Ks, sdI, rsd;
  for (const Row& r : rows) {
    Ks.push_back(r.K);
    sdI.push_back(r.inertia_sd_kg_m2);
    rsd.push_back(r.rsd_percent);
  }
  const dsp::LinearFit fit_inertia = dsp::linear_fit(Ks, sdI);
  const dsp::LinearFit fit_rsd = dsp::linear_fit(Ks, rsd);
  write_file_atomically(out.path("bond_sweep.json"),
                        bond_sweep_json(scenario_file, rows, fit_inertia, fit_rsd).dump(2) + "\n");
  write_bond_sweep_csv(out.path("bond_sweep.csv"), rows);
  const std::string md = bond_sweep_markdown(scenario_file, rows, fit_inertia, fit_rsd);
  write_file_atomically(out.path("bond_sweep.md"), md);

  std::vector<std::string> warnings;
  for (const std::string& w :
       {plot_vs_k(out.staging_dir(), "sd_inertia_vs_K",
                  "SD of the moment of inertia of the particle assembly vs K (paper Fig. 10)",
                  "SD of moment of inertia about the drum axis [kg m^2]", Ks, sdI, fit_inertia),
        plot_vs_k(out.staging_dir(), "rsd_vs_K", "Filtered load-cell RSD vs K", "RSD [%]", Ks, rsd, fit_rsd)}) {
    if (!w.empty()) warnings.push_back(w);
  }
  out.commit();
  for (const auto& w : warnings) std::fprintf(stderr, "vgdr: warning: %s\n", w.c_str());
  std::fputs(md.c_str(), stdout);
  std::printf("results in %s\n", out.final_dir().string().c_str());
  return 0;
}

}  // namespace vgdr::scenarios
