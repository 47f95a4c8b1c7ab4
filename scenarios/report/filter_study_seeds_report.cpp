#include "scenarios/report/filter_study_seeds_report.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>
#include <sstream>

#include "dsp/format.h"
#include "scenarios/report/heatmap.h"
#include "scenarios/report/plot.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/studies/farm/farm_schedule.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using dsp::GroupSummary;
using dsp::SeedSpread;
using dsp::SeedStudySummary;
using dsp::StudyResult;

namespace {

std::string num(double v, int digits = 3) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  return format_number(v, digits);
}

// "0.123 ± 0.004" (the SD over seeds), "0.123" for one seed, "n/a" without a value.
std::string spread(const SeedSpread& s, int digits = 3) {
  if (s.n == 0) return "n/a";
  return s.n >= 2 ? num(s.mean, digits) + " ± " + num(s.sd, 2) : num(s.mean, digits);
}

// As spread(), in per cent of a fraction: "+8.1 ± 1.2 %" (a share, `signed_` false: "8.1 ± 1.2 %").
std::string spread_pct(const SeedSpread& s, bool signed_ = true) {
  if (s.n == 0) return "n/a";
  std::string text = (signed_ && s.mean >= 0 ? "+" : "") + format_fixed(100 * s.mean, 1);
  if (s.n >= 2) text += " ± " + format_fixed(100 * s.sd, 1);
  return text + " %";
}

std::string band_text(const dsp::Band& b) { return num(b.lo_hz) + "–" + num(b.hi_hz) + " Hz"; }

std::string csv_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return format_number(v, 9);
}

std::string filter_name(const StudyResult& s, std::size_t f) { return dsp::to_string(s.options.filters[f]); }

std::string groups_table(const SeedStudySummary& m, std::size_t f) {
  std::ostringstream o;
  o << "| material | rpm | seeds | paper r(F, T) | paper RSD error (band truth) | paper adequate | best band | "
       "best r(F, e) vs paper | best RSD error | seeds' best high edge [Hz] | truth peak [Hz] |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const GroupSummary& g : m.groups) {
    if (g.filter != f) continue;
    o << "| " << g.material << " | " << num(g.speed_rpm) << " | " << g.runs.size() << " | "
      << spread(g.paper.corr_filtered) << " | " << spread_pct(g.paper.rsd_error_band) << " | "
      << g.paper_adequate_seeds << " of " << g.runs.size() << " | " << band_text(g.best.band)
      << (g.best.eligible ? "" : " (none eligible)") << " | " << spread(g.best.score) << " vs "
      << spread(g.paper.score) << " | " << spread_pct(g.best.rsd_error_band) << " | " << spread(g.best_hi_hz) << " | "
      << spread(g.truth_peak_hz) << " |\n";
  }
  return o.str();
}

std::string reasons_list(const SeedStudySummary& m, std::size_t f) {
  std::ostringstream o;
  for (const GroupSummary& g : m.groups) {
    if (g.filter != f || g.paper_reasons.empty()) continue;
    o << "- **" << g.material << " " << num(g.speed_rpm) << " rpm** (paper band adequate in " << g.paper_adequate_seeds
      << " of " << g.runs.size() << " seeds):\n";
    for (const std::string& r : g.paper_reasons) o << "  - " << r << "\n";
  }
  const std::string text = o.str();
  return text.empty() ? "The paper band passes every check on every seed.\n" : text;
}

std::string lines_table(const StudyResult& s, const SeedStudySummary& m) {
  std::ostringstream o;
  o << "| material | rpm | wobble line [Hz] | share of the in-band variance | the windows' share of the band's "
       "bins | prominence (share / bins' share) | RSD change with a notch | RSD error against the band truth: "
       "plain / notched / notched against the notched truth | block RSD CV |\n"
       "|---|---|---|---|---|---|---|---|---|\n";
  for (const GroupSummary& g : m.groups) {
    if (g.filter != 0) continue;
    const auto& wobble = s.runs[g.runs.front()].structure.wobble_hz;
    o << "| " << g.material << " | " << num(g.speed_rpm) << " | " << (wobble ? num(*wobble) : "none") << " | "
      << spread_pct(g.line_share, false) << " | " << spread_pct(g.line_window_fraction, false) << " | "
      << spread(g.line_prominence, 2) << " | " << spread_pct(g.notch_rsd_change) << " | "
      << (s.options.filters[0] == dsp::FilterKind::brickwall ? spread_pct(g.paper.rsd_error_band) : "n/a") << " / "
      << spread_pct(g.notch_rsd_error) << " / " << spread_pct(g.notch_rsd_error_band) << " | "
      << spread_pct(g.block_rsd_cv, false) << " |\n";
  }
  return o.str();
}

std::string blocks_table(const StudyResult& s, const SeedStudySummary& m) {
  std::ostringstream o;
  o << "| run | block RSDs in the paper band [%], in record order |\n|---|---|\n";
  for (std::size_t r = 0; r < s.runs.size() && r < m.run_block_rsd_percent.size(); ++r) {
    if (m.run_block_rsd_percent[r].empty()) continue;
    o << "| " << s.runs[r].label << " |";
    for (double v : m.run_block_rsd_percent[r]) o << " " << num(v);
    o << " |\n";
  }
  return o.str();
}

std::string low_edge_table(const StudyResult& s, const SeedStudySummary& m, std::size_t f) {
  std::ostringstream o;
  o << "| rpm | low edge [Hz] | r(F, e) | RSD error (band truth) | wobble residual / var T |\n|---|---|---|---|---|\n";
  for (const dsp::LowEdgeRow& row : m.low_edges) {
    if (row.filter != f) continue;
    o << "| " << num(row.speed_rpm) << " | " << num(row.lo_hz) << (row.lo_hz == s.options.grid.paper_lo_hz ? " (paper)" : "")
      << " | " << spread(row.score) << " | " << spread_pct(row.rsd_error_band) << " | "
      << spread_pct(row.wobble_residual_fraction) << " |\n";
  }
  return o.str();
}

}  // namespace
}  // namespace vgdr::scenarios

namespace vgdr::scenarios {
namespace {

// "0.1 Hz to 2.66 × (rpm / 60)^0.02 Hz".
std::string rule_text(const dsp::SpeedBandRule& rule) {
  return num(rule.lo_hz) + " Hz to " + num(rule.hi_coefficient) + " × (rpm / 60)^" + num(rule.exponent, 2) + " Hz";
}

// Whether the out-of-sample `what` beats the paper band's flow-index error on every material.
std::string beats_line(const std::string& what, bool beats) {
  return what + (beats ? " **beats** the paper band's flow-index error on every material."
                       : " does **not** beat the paper band's flow-index error on every material "
                         "(or could not be chosen out of sample).");
}

// One band for every speed and the speed rule on the flow index, and whether each beats the paper band
// on every material.
std::string rule_section(const SeedStudySummary& m, std::size_t f) {
  std::ostringstream o;
  const dsp::SpeedBandRule& rule = m.rules[f];
  const dsp::FixedBandChoice& fixed = m.fixed_bands[f];
  if (!(fixed.band.hi_hz > 0) || !(rule.hi_coefficient > 0))
    return "No band could be chosen (no cohesive group with a finite score).\n";
  o << "Best fixed band (one band at every speed) over every material and speed: **" << band_text(fixed.band)
    << "** (mean r(F, e) " << num(fixed.mean_score) << "; "
    << (fixed.eligible_everywhere ? "eligible in every material and speed" : "not eligible in every material and speed")
    << ").\n\n";
  o << "Rule fitted on every material's best band per speed: **" << rule_text(rule) << "** (exponent 1: a high "
    << "edge proportional to the drum speed, 0: one high edge for every speed; "
    << num(rule.hi_coefficient * std::pow(5.0 / 60, rule.exponent)) << " Hz at 5 rpm, "
    << num(rule.hi_coefficient * std::pow(20.0 / 60, rule.exponent)) << " Hz at 20 rpm).\n\n";
  if (m.flow_index.empty()) return o.str() + "No material has all four flow-index speeds: no flow-index comparison.\n";
  o << "| material | band choice | flow index [%] | bed-signal flow index [%] | error |\n|---|---|---|---|---|\n";
  for (const dsp::FlowIndexRow& r : m.flow_index) {
    if (r.filter != f) continue;
    std::string choice = r.choice;
    if (r.choice == "speed rule, fitted without it")
      choice += r.flow_index_percent.n ? " (" + rule_text(r.rule) + ")" : " (one material: none)";
    if (r.choice == "best fixed band, chosen without it")
      choice += r.flow_index_percent.n ? " (" + band_text(r.band) + ")" : " (one material: none)";
    o << "| " << r.material << " | " << choice << " | " << spread(r.flow_index_percent) << " | "
      << spread(r.truth_flow_index_percent) << " | " << spread_pct(r.relative_error) << " |\n";
  }
  // By how much: the mean |flow-index error| over the materials of each choice.
  o << "\nMean |flow-index error| over the materials:";
  for (const char* choice : {"paper band", "best band per speed", "speed rule", "speed rule, fitted without it",
                             "best fixed band", "best fixed band, chosen without it"}) {
    std::vector<double> abs_err;
    for (const dsp::FlowIndexRow& r : m.flow_index)
      if (r.filter == f && r.choice == choice && std::isfinite(r.relative_error.mean))
        abs_err.push_back(std::abs(r.relative_error.mean));
    o << " " << choice << " "
      << (abs_err.empty() ? std::string("n/a") : format_fixed(100 * dsp::seed_spread(abs_err).mean, 1) + " %") << ";";
  }
  o << "\n\n" << beats_line("The rule fitted without each material", m.rule_beats_paper_on_all[f]) << "\n"
    << beats_line("The best fixed band chosen without each material", m.fixed_beats_paper_on_all[f]) << "\n";
  return o.str();
}

// CPU per run, the total, and the study's wall time modelled on P ranks of 2 slots (longest first).
std::string cost_section(const std::vector<double>& cpu_s) {
  std::ostringstream o;
  if (cpu_s.empty()) return "Not measured (no run timing).\n";
  const double total = std::accumulate(cpu_s.begin(), cpu_s.end(), 0.0);
  o << cpu_s.size() << " runs, " << num(total, 4) << " CPU-s of simulation (" << num(total / 3600, 3) << " CPU-h; "
    << num(total / static_cast<double>(cpu_s.size()), 3) << " s per run on average, the longest "
    << num(*std::max_element(cpu_s.begin(), cpu_s.end()), 3) << " s).\n\n";
  o << "| ranks × 2 runs at once | modelled wall | efficiency |\n|---|---|---|\n";
  for (int p : {1, 2, 4, 8, 16}) {
    const FarmModel fm = model_farm(cpu_s, p, 2);
    o << "| " << p << " | " << num(fm.makespan_s / 3600, 3) << " h | " << format_fixed(100 * fm.efficiency, 0) << " % |\n";
  }
  o << "\n(One rank = one machine of 2 cores running 2 one-thread runs; the model hands the costliest run to the "
       "next free slot, as the run farm does.)\n";
  return o.str();
}

}  // namespace

std::string filter_study_seeds_markdown(const StudyResult& s, const SeedStudySummary& m,
                                        const std::vector<double>& run_cpu_s) {
  std::ostringstream o;
  o << "# The filter study over seeds\n\n" << s.runs.size() << " runs. Every number is the mean ± SD over the seeds "
    << "of a material and speed (docs/filter-study.md, \"The study over presets, speeds and seeds\").\n\n";
  for (std::size_t f = 0; f < s.options.filters.size(); ++f) {
    o << "## " << filter_name(s, f) << ": the paper band and the best band per material and speed\n\n"
      << groups_table(m, f) << "\n### Why the paper band fails where it does\n\n" << reasons_list(m, f) << "\n";
  }
  o << "## The drum-locked lines in the paper band (brick-wall) and a notch at them\n\n" << lines_table(s, m) << "\n";
  o << "## Stationarity: each record's block RSDs\n\n" << blocks_table(s, m) << "\n";
  for (std::size_t f = 0; f < s.options.filters.size(); ++f)
    o << "## " << filter_name(s, f) << ": the low edge, with the paper's high edge\n\n" << low_edge_table(s, m, f) << "\n";
  for (std::size_t f = 0; f < s.options.filters.size(); ++f)
    o << "## " << filter_name(s, f) << ": one band for every speed, or a band that follows the drum speed, on the "
      << "flow index\n\n"
      << rule_section(m, f) << "\n";
  o << "## Cost\n\n" << cost_section(run_cpu_s);
  if (!m.notes.empty()) {
    o << "\n## Notes\n\n";
    for (const std::string& n : m.notes) o << "- " << n << "\n";
  }
  return o.str();
}

}  // namespace vgdr::scenarios

namespace vgdr::scenarios {
namespace {

std::string groups_csv(const StudyResult& s, const SeedStudySummary& m) {
  std::ostringstream o;
  o << "material,speed_rpm,filter,seeds,paper_corr_filtered_mean,paper_corr_filtered_sd,paper_rsd_error_band_mean,"
       "paper_rsd_error_band_sd,paper_score_mean,paper_score_sd,paper_adequate_seeds,best_lo_hz,best_hi_hz,"
       "best_eligible,best_score_mean,best_score_sd,best_rsd_error_band_mean,best_rsd_error_band_sd,"
       "seed_best_hi_hz_mean,seed_best_hi_hz_sd,truth_peak_hz_mean,line_share_mean,line_share_sd,"
       "notch_rsd_change_mean,notch_rsd_error_mean,notch_rsd_error_band_mean,block_rsd_cv_mean,"
       "line_window_fraction_mean,line_prominence_mean\n";
  for (const GroupSummary& g : m.groups) {
    const double v[] = {g.paper.corr_filtered.mean, g.paper.corr_filtered.sd, g.paper.rsd_error_band.mean,
                        g.paper.rsd_error_band.sd, g.paper.score.mean, g.paper.score.sd,
                        static_cast<double>(g.paper_adequate_seeds), g.best.band.lo_hz, g.best.band.hi_hz,
                        g.best.eligible ? 1.0 : 0.0, g.best.score.mean, g.best.score.sd, g.best.rsd_error_band.mean,
                        g.best.rsd_error_band.sd, g.best_hi_hz.mean, g.best_hi_hz.sd, g.truth_peak_hz.mean,
                        g.line_share.mean, g.line_share.sd, g.notch_rsd_change.mean, g.notch_rsd_error.mean,
                        g.notch_rsd_error_band.mean,
                        g.block_rsd_cv.mean, g.line_window_fraction.mean, g.line_prominence.mean};
    o << g.material << "," << csv_number(g.speed_rpm) << "," << filter_name(s, g.filter) << "," << g.runs.size();
    for (double x : v) o << "," << csv_number(x);
    o << "\n";
  }
  return o.str();
}

// A row of a fitted speed rule (a rule that could not be fitted, out of sample with one material, is
// left at its zero coefficient).
bool is_rule(const dsp::FlowIndexRow& r) { return r.choice.rfind("speed rule", 0) == 0 && r.rule.hi_coefficient > 0; }

std::string flow_index_csv(const StudyResult& s, const SeedStudySummary& m) {
  std::ostringstream o;
  o << "filter,material,choice,rule_hi_coefficient,seeds,flow_index_percent_mean,flow_index_percent_sd,"
       "truth_flow_index_percent_mean,relative_error_mean,relative_error_sd,band_lo_hz,band_hi_hz,rule_exponent\n";
  for (const dsp::FlowIndexRow& r : m.flow_index) {
    o << filter_name(s, r.filter) << "," << r.material << ",\"" << r.choice << "\","
      << csv_number(is_rule(r) ? r.rule.hi_coefficient : std::nan("")) << ","
      << r.flow_index_percent.n << "," << csv_number(r.flow_index_percent.mean) << ","
      << csv_number(r.flow_index_percent.sd) << "," << csv_number(r.truth_flow_index_percent.mean) << ","
      << csv_number(r.relative_error.mean) << "," << csv_number(r.relative_error.sd) << ","
      << csv_number(r.band.hi_hz > 0 ? r.band.lo_hz : std::nan("")) << ","
      << csv_number(r.band.hi_hz > 0 ? r.band.hi_hz : std::nan("")) << ","
      << csv_number(is_rule(r) ? r.rule.exponent : std::nan("")) << "\n";
  }
  return o.str();
}

std::string low_edge_csv(const StudyResult& s, const SeedStudySummary& m) {
  std::ostringstream o;
  o << "filter,speed_rpm,lo_hz,runs,score_mean,score_sd,rsd_error_band_mean,rsd_error_band_sd,"
       "wobble_residual_fraction_mean\n";
  for (const dsp::LowEdgeRow& r : m.low_edges)
    o << filter_name(s, r.filter) << "," << csv_number(r.speed_rpm) << "," << csv_number(r.lo_hz) << "," << r.score.n
      << "," << csv_number(r.score.mean) << "," << csv_number(r.score.sd) << "," << csv_number(r.rsd_error_band.mean)
      << "," << csv_number(r.rsd_error_band.sd) << "," << csv_number(r.wobble_residual_fraction.mean) << "\n";
  return o.str();
}

std::pair<std::pair<double, double>, std::pair<double, double>> band_cell(const StudyResult& s, const dsp::Band& b) {
  const auto x = log_edge_cells(s.grid.lo_edges_hz), y = log_edge_cells(s.grid.hi_edges_hz);
  const auto i = std::find(s.grid.lo_edges_hz.begin(), s.grid.lo_edges_hz.end(), b.lo_hz) - s.grid.lo_edges_hz.begin();
  const auto j = std::find(s.grid.hi_edges_hz.begin(), s.grid.hi_edges_hz.end(), b.hi_hz) - s.grid.hi_edges_hz.begin();
  return {x[static_cast<std::size_t>(i)], y[static_cast<std::size_t>(j)]};
}

// Per speed and filter: every band's mean score over the cohesive runs at that speed; the paper band in
// red, each material's best band at that speed in orange.
HeatmapSpec speed_heatmap(const StudyResult& s, const SeedStudySummary& m, std::size_t f, double rpm) {
  HeatmapSpec spec;
  spec.title = filter_name(s, f) + ", " + num(rpm) + " rpm: mean r(filtered load, bed signal) over the presets and seeds";
  spec.x_label = "low band edge [Hz]";
  spec.y_label = "high band edge [Hz]";
  spec.value_label = "r(F, e)";
  spec.x_tics = s.grid.lo_edges_hz;
  spec.y_tics = s.grid.hi_edges_hz;
  spec.value_format = "%.2f";
  for (std::size_t b = 0; b < s.grid.bands.size(); ++b) {
    std::vector<double> v;
    for (const GroupSummary& g : m.groups)
      if (g.filter == f && g.speed_rpm == rpm)
        for (std::size_t r : g.runs) v.push_back(s.metrics_at(r, f, b).corr_broadband_truth);
    const auto [x, y] = band_cell(s, s.grid.bands[b]);
    spec.cells.push_back({x.first, x.second, y.first, y.second, dsp::seed_spread(v).mean, {}});
  }
  const auto [px, py] = band_cell(s, s.grid.bands[s.grid.paper_index]);
  spec.markers.push_back({px.first, px.second, py.first, py.second,
                          "paper band " + band_text(s.grid.bands[s.grid.paper_index]), "#e41a1c"});
  for (const GroupSummary& g : m.groups) {
    if (g.filter != f || g.speed_rpm != rpm) continue;
    const auto [bx, by] = band_cell(s, g.best.band);
    spec.markers.push_back({bx.first, bx.second, by.first, by.second,
                            "best for " + g.material + ": " + band_text(g.best.band), "#ff7f00"});
  }
  return spec;
}

// Per filter: the paper band's and each group's best band's RSD error against the band-limited bed
// signal [%] over the drum speed, one colour per material (seed mean; the seed SD as error bars, none
// with one seed), with the eligibility bounds +-ranking.max_rsd_error: the study's verdict per speed.
PlotSpec paper_vs_best_plot(const StudyResult& s, const SeedStudySummary& m, std::size_t f) {
  static constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2"};
  PlotSpec spec;
  spec.title = filter_name(s, f) + ": RSD error of the paper band " + band_text(s.grid.bands[s.grid.paper_index]) +
               " (solid) and of the best band per speed (dashed) against the band-limited bed signal";
  spec.x_label = "drum speed [rpm]";
  spec.y_label = "RSD error SD(F) / SD(T) - 1 [%] (seed mean +- SD)";
  std::vector<std::string> materials;
  double lo_rpm = 1e300, hi_rpm = -1e300;
  for (const GroupSummary& g : m.groups) {
    if (g.filter != f) continue;
    if (std::find(materials.begin(), materials.end(), g.material) == materials.end()) materials.push_back(g.material);
    lo_rpm = std::min(lo_rpm, g.speed_rpm), hi_rpm = std::max(hi_rpm, g.speed_rpm);
  }
  if (materials.empty()) return spec;
  const double bound = 100 * s.options.ranking.max_rsd_error;
  const double pad = hi_rpm > lo_rpm ? 0.05 * (hi_rpm - lo_rpm) : 1.0;  // [rpm]; one speed: +-1 rpm
  spec.x_range = std::pair{lo_rpm - pad, hi_rpm + pad};
  auto series = [](std::string title, std::string style, std::string colour, double width, int dash) {
    PlotSeries p;
    p.title = std::move(title), p.style = std::move(style), p.color = std::move(colour);
    p.line_width = width, p.dash_type = dash;
    return p;
  };
  for (const double y : {bound, -bound}) {
    PlotSeries edge = series(y > 0 ? "eligible: |error| <= " + num(bound) + " %" : "", "lines", "#bbbbbb", 3.0, 1);
    edge.x = {lo_rpm - pad, hi_rpm + pad}, edge.y = {y, y};
    spec.series.push_back(std::move(edge));
  }
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const std::string colour = kColours[i % std::size(kColours)];
    PlotSeries paper = series(materials[i] + ", paper band", "linespoints", colour, 1.5, 1);
    PlotSeries best = series(materials[i] + ", best band", "linespoints", colour, 1.5, 2);
    for (const GroupSummary& g : m.groups) {
      if (g.filter != f || g.material != materials[i]) continue;
      for (auto [line, spread] : {std::pair{&paper, &g.paper.rsd_error_band}, std::pair{&best, &g.best.rsd_error_band}}) {
        line->x.push_back(g.speed_rpm);
        line->y.push_back(100 * spread->mean);
        line->y_error.push_back(std::isfinite(spread->sd) ? 100 * spread->sd : 0.0);
      }
    }
    spec.series.push_back(std::move(paper));
    spec.series.push_back(std::move(best));
  }
  double y_lo = -bound, y_hi = bound;  // the bounds and every point with its error bar, with a margin
  for (const PlotSeries& ser : spec.series)
    for (std::size_t k = 0; k < ser.y.size(); ++k) {
      const double e = k < ser.y_error.size() ? ser.y_error[k] : 0.0;
      if (std::isfinite(ser.y[k])) y_lo = std::min(y_lo, ser.y[k] - e), y_hi = std::max(y_hi, ser.y[k] + e);
    }
  const double margin = 0.08 * (y_hi - y_lo);
  spec.y_range = std::pair{y_lo - margin, y_hi + margin};
  return spec;
}

}  // namespace

std::vector<std::string> write_filter_study_seeds(const fs::path& folder, const StudyResult& s,
                                                  const SeedStudySummary& m, const std::vector<double>& run_cpu_s) {
  fs::create_directories(folder);
  write_file_atomically(folder / "seeds.md", filter_study_seeds_markdown(s, m, run_cpu_s));
  write_file_atomically(folder / "seed_groups.csv", groups_csv(s, m));
  write_file_atomically(folder / "seed_flow_index.csv", flow_index_csv(s, m));
  write_file_atomically(folder / "seed_low_edge.csv", low_edge_csv(s, m));
  std::vector<double> speeds;
  for (const GroupSummary& g : m.groups)
    if (std::find(speeds.begin(), speeds.end(), g.speed_rpm) == speeds.end()) speeds.push_back(g.speed_rpm);
  std::sort(speeds.begin(), speeds.end());
  std::vector<std::string> warnings;
  for (std::size_t f = 0; f < s.options.filters.size(); ++f) {
    const PlotSpec verdict = paper_vs_best_plot(s, m, f);
    if (!verdict.series.empty()) {  // none without a cohesive group
      const std::string w = write_plot(folder, "paper_vs_best_" + filter_name(s, f), verdict);
      if (!w.empty()) warnings.push_back(w);
    }
    for (double rpm : speeds) {
      std::string tag = num(rpm);
      std::replace(tag.begin(), tag.end(), '.', 'p');
      const std::string w =
          write_heatmap(folder, "heatmap_rpm" + tag + "_" + filter_name(s, f) + "_score", speed_heatmap(s, m, f, rpm));
      if (!w.empty()) warnings.push_back(w);
    }
  }
  return warnings;
}

}  // namespace vgdr::scenarios
