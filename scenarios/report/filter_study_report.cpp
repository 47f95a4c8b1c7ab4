#include "scenarios/report/filter_study_report.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "scenarios/report/heatmap.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/schema/schema.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using dsp::BandAggregate;
using dsp::BandMetrics;
using dsp::StudyResult;

namespace {

// Fixed number of significant digits for prose and tables.
std::string sig(double v, int digits = 3) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  return format_number(v, digits);
}

std::string fixed(double v, int decimals) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  return format_fixed(v, decimals);
}

std::string pct(double fraction, int decimals = 1) {
  return std::isfinite(fraction) ? fixed(100.0 * fraction, decimals) + " %" : sig(fraction);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string band_name(const dsp::Band& b) { return sig(b.lo_hz, 3) + "–" + sig(b.hi_hz, 3) + " Hz"; }

void write_text(const fs::path& file, const std::string& text) {
  write_staged_file(file, [&](std::ostream& out) { out << text; });
}

bool is_paper(const StudyResult& s, std::size_t band) { return band == s.grid.paper_index; }

std::size_t edge_index(const std::vector<double>& edges, double v) {
  return static_cast<std::size_t>(std::find(edges.begin(), edges.end(), v) - edges.begin());
}

struct HeatmapMetric {
  std::string stem;
  std::string title;
  std::string value_label;
  std::function<double(const BandAggregate&)> value;
  std::optional<std::pair<double, double>> range;
  bool reverse = false;  // lower is better
  std::string format;
};

std::vector<HeatmapMetric> heatmap_metrics() {
  return {
      {"score", "ranking score: mean corr(filtered load, broadband truth); (parentheses) = ineligible",
       "mean Pearson r", [](const BandAggregate& a) { return a.mean_corr_broadband; }, std::nullopt, false, "%.3f"},
      {"corr_filtered", "mean corr(filtered load, band-limited truth)", "mean Pearson r",
       [](const BandAggregate& a) { return a.mean_corr_filtered; }, std::nullopt, false, "%.3f"},
      {"rsd_error_band", "max |RSD error| against the band-limited truth", "max |RSD error| [%] (clamped at 50)",
       [](const BandAggregate& a) { return 100.0 * a.max_abs_rsd_error_band; }, std::make_pair(0.0, 50.0), true,
       "%.1f"},
      {"rsd_error_broadband", "max |RSD error| against the broadband truth", "max |RSD error| [%] (clamped at 100)",
       [](const BandAggregate& a) { return 100.0 * a.max_abs_rsd_error_broadband; }, std::make_pair(0.0, 100.0), true,
       "%.1f"},
      {"snr", "min in-band SNR (truth power / residual power)", "SNR [dB] (clamped to -10..40)",
       [](const BandAggregate& a) { return a.min_snr_db; }, std::make_pair(-10.0, 40.0), false, "%.1f"},
      {"truth_fraction", "mean share of the truth variance inside the band", "truth variance in band [%]",
       [](const BandAggregate& a) { return 100.0 * a.mean_truth_fraction; }, std::make_pair(0.0, 100.0), false,
       "%.0f"},
      {"separation", "separation ratio: min cohesive SD / max control SD (filtered load)",
       "separation ratio (clamped at 10)", [](const BandAggregate& a) { return a.separation_ratio; },
       std::make_pair(0.0, 10.0), false, "%.2f"},
      {"frame_leakage", "frame-mode leakage (max over runs)", "leakage [dB] (clamped to -120..0)",
       [](const BandAggregate& a) { return a.max_frame_leakage_db; }, std::make_pair(-120.0, 0.0), true, "%.1f"},
      {"vibration_leakage", "vibration-peak leakage (max over runs)", "leakage [dB] (clamped to -120..0)",
       [](const BandAggregate& a) { return a.max_vibration_leakage_db; }, std::make_pair(-120.0, 0.0), true,
       "%.1f"},
  };
}

const BandAggregate* best_of(const StudyResult& s, std::size_t f) {
  if (s.ranking[f].empty()) return nullptr;
  return &s.aggregate_at(f, s.ranking[f].front());
}

std::string run_line(const dsp::RunInfo& r) {
  std::string line = "- **" + r.label + "**" + (r.is_control ? " (control)" : " (cohesive)") + ": " +
                     std::to_string(r.n_samples) + " samples at " + sig(r.sample_rate_hz, 6) + " Hz";
  if (r.bed_weight_N > 0) line += ", bed weight " + sig(r.bed_weight_N, 4) + " N";
  if (!r.has_truth) return line + ", no truth channel\n";
  line += ", truth `" + r.truth_name + "` × " + sig(r.truth_to_load_factor, 4) + " N/unit (" +
          dsp::to_string(r.scaling) + "; regression slope " + sig(r.regression_slope, 4) + ", r = " +
          fixed(r.regression_correlation, 3) + "), truth peak " + sig(r.truth_peak_hz, 3) + " Hz, centroid " +
          sig(r.truth_centroid_hz, 3) + " Hz";
  line += "; frame mode " + sig(r.structure.frame_mode_hz, 3) + " Hz, vibration " + sig(r.structure.vibration_hz, 4) +
          " Hz";
  if (r.structure.wobble_hz) line += ", wobble " + sig(*r.structure.wobble_hz, 3) + " Hz";
  return line + "\n";
}

std::string aggregate_row(const StudyResult& s, const BandAggregate& a) {
  return "| " + (a.rank ? std::to_string(a.rank) : std::string("–")) + " | " + band_name(a.band) +
         (is_paper(s, a.band_index) ? " (paper)" : "") + " | " + (a.eligible ? "yes" : "no") + " | " +
         fixed(a.mean_corr_broadband, 4) + " | " + fixed(a.mean_corr_filtered, 4) + " | " +
         pct(a.max_abs_rsd_error_band) + " | " + pct(a.max_abs_rsd_error_broadband) + " | " + fixed(a.min_snr_db, 1) +
         " | " + pct(a.mean_truth_fraction, 0) + " | " + fixed(a.separation_ratio, 2) + " | " +
         fixed(a.max_frame_leakage_db, 1) + " | " + fixed(a.max_vibration_leakage_db, 1) + " | " +
         (a.eligible ? "" : a.ineligible_reason) + " |\n";
}

constexpr const char* kAggregateHeader =
    "| rank | band | eligible | score r(F, e) | r(F, T) | max \\|RSD err\\| band | max \\|RSD err\\| broadband | "
    "min SNR [dB] | truth in band | separation | frame leak [dB] | vibration leak [dB] | why not |\n"
    "|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";


// One line per paper-band assessment (run x filter): the verdict, the RSDs and the reasons.
std::string adequacy_list(const StudyResult& s) {
  std::ostringstream md;
  if (s.paper_band_assessments.empty()) md << "No cohesive run with a truth channel was assessed.\n";
  for (const auto& a : s.paper_band_assessments) {
    const BandMetrics& m =
        s.metrics_at(a.run_index,
                     static_cast<std::size_t>(std::find(s.options.filters.begin(), s.options.filters.end(), a.filter) -
                                              s.options.filters.begin()),
                     a.band_index);
    md << "- " << s.runs[a.run_index].label << ", " << dsp::to_string(a.filter) << ": "
       << (a.adequate ? "**adequate**" : "**inadequate**") << " (RSD " << fixed(m.rsd_load_percent, 3)
       << " % vs truth " << fixed(m.rsd_truth_band_percent, 3) << " % band-limited, "
       << fixed(m.rsd_truth_broadband_percent, 3) << " % broadband; r(F, T) = " << fixed(m.corr_filtered_truth, 4)
       << ")";
    if (a.reasons.empty()) {
      md << "\n";
      continue;
    }
    md << ":\n";
    for (const auto& why : a.reasons) md << "  - " << why << "\n";
  }
  return md.str();
}

// Per run, each filter's metrics on the paper band.
std::string filter_comparison_table(const StudyResult& s) {
  std::ostringstream md;
  md << "| run | filter | RSD [%] | RSD error band | r(F, T) | r(F, e) | SNR [dB] | frame leak [dB] |\n"
        "|---|---|---:|---:|---:|---:|---:|---:|\n";
  for (std::size_t r = 0; r < s.runs.size(); ++r) {
    for (std::size_t f = 0; f < s.options.filters.size(); ++f) {
      const BandMetrics& m = s.metrics_at(r, f, s.grid.paper_index);
      md << "| " << s.runs[r].label << " | " << dsp::to_string(m.filter) << " | " << fixed(m.rsd_load_percent, 3)
         << " | " << pct(m.rsd_error_band) << " | " << fixed(m.corr_filtered_truth, 4) << " | "
         << fixed(m.corr_broadband_truth, 4) << " | " << fixed(m.snr_db, 1) << " | " << fixed(m.frame_leakage_db, 1)
         << " |\n";
    }
  }
  return md.str();
}
}  // namespace

const std::vector<std::string>& filter_study_band_columns() {
  static const std::vector<std::string> columns{
      "run", "material", "speed_rpm", "is_control", "filter", "lo_hz", "hi_hz", "is_paper_band",
      "sd_load_N", "sd_truth_band_N", "sd_truth_broadband_N", "corr_filtered_truth", "corr_broadband_truth",
      "rsd_load_percent", "rsd_truth_band_percent", "rsd_truth_broadband_percent", "rsd_error_band",
      "rsd_error_broadband", "snr_db", "truth_fraction_in_band", "residual_truth_correlation", "frame_leakage_db",
      "vibration_leakage_db", "wobble_leakage_db", "frame_residual_fraction", "vibration_residual_fraction",
      "wobble_residual_fraction"};
  return columns;
}

std::string filter_study_bands_markdown(const StudyResult& s) {
  std::ostringstream md;
  md << "# Filter study: best bands\n\n";
  md << "Score = mean over cohesive runs of the correlation of the filtered load with the broadband truth "
        "(docs/filter-study.md). Eligible: max |RSD error| against the band-limited truth ≤ "
     << pct(s.options.ranking.max_rsd_error, 0) << " on every cohesive run and separation ratio ≥ "
     << sig(s.options.ranking.min_separation_ratio) << " (when there are controls).\n";
  for (std::size_t f = 0; f < s.options.filters.size(); ++f) {
    md << "\n## " << dsp::to_string(s.options.filters[f]) << "\n\n" << kAggregateHeader;
    const std::size_t n = std::min(s.options.ranking.best_count, s.ranking[f].size());
    bool paper_listed = false;
    for (std::size_t i = 0; i < n; ++i) {
      const BandAggregate& a = s.aggregate_at(f, s.ranking[f][i]);
      paper_listed = paper_listed || is_paper(s, a.band_index);
      md << aggregate_row(s, a);
    }
    if (!paper_listed) md << aggregate_row(s, s.aggregate_at(f, s.grid.paper_index));
  }
  return md.str();
}

std::string filter_study_report_markdown(const StudyResult& s) {
  std::ostringstream md;
  const std::size_t n_bands = s.grid.bands.size();
  md << "# Filter-choice study: is " << band_name(s.grid.bands[s.grid.paper_index]) << " the right band?\n\n";
  md << s.runs.size() << " runs × " << s.options.filters.size() << " filters × " << n_bands
     << " bands (low edges " << sig(s.grid.lo_edges_hz.front()) << "–" << sig(s.grid.lo_edges_hz.back())
     << " Hz, high edges " << sig(s.grid.hi_edges_hz.front()) << "–" << sig(s.grid.hi_edges_hz.back())
     << " Hz, log-spaced). Method and metric definitions: docs/filter-study.md.\n\n## Runs\n\n";
  for (const auto& r : s.runs) md << run_line(r);

  md << "\n## Findings\n\n";
  for (std::size_t f = 0; f < s.options.filters.size(); ++f) {
    const char* name = dsp::to_string(s.options.filters[f]);
    const BandAggregate* best = best_of(s, f);
    md << "### " << name << "\n\n";
    if (!best) {
      md << "No cohesive run with a truth channel: nothing to rank.\n\n";
      continue;
    }
    const BandAggregate& paper = s.aggregate_at(f, s.grid.paper_index);
    std::size_t eligible = 0;
    for (std::size_t b = 0; b < n_bands; ++b) eligible += s.aggregate_at(f, b).eligible ? 1 : 0;
    md << "- " << eligible << " of " << s.ranking[f].size() << " bands are eligible.\n";
    md << "- Best band: **" << band_name(best->band) << "**" << (best->eligible ? "" : " (no band is eligible)")
       << ": correlation with the broadband truth " << fixed(best->mean_corr_broadband, 4)
       << " (with the band-limited truth " << fixed(best->mean_corr_filtered, 4) << "), max |RSD error| "
       << pct(best->max_abs_rsd_error_band) << " against the band-limited truth and "
       << pct(best->max_abs_rsd_error_broadband) << " against the broadband truth, min SNR "
       << fixed(best->min_snr_db, 1) << " dB, " << pct(best->mean_truth_fraction, 0)
       << " of the truth variance in band, separation ratio " << fixed(best->separation_ratio, 2) << ".\n";
    if (best->mean_truth_fraction < 0.5)
      md << "- Even the best band holds only " << pct(best->mean_truth_fraction, 0)
         << " of the bed signal's variance: no band of the grid measures this bed signal well.\n";
    md << "- Paper band " << band_name(paper.band) << ": rank **" << paper.rank << "** of " << s.ranking[f].size()
       << (paper.eligible ? " (eligible)" : " (not eligible: " + paper.ineligible_reason + ")")
       << ", score " << fixed(paper.mean_corr_broadband, 4) << " (best band: " << fixed(best->mean_corr_broadband, 4)
       << "), max |RSD error| "
       << pct(paper.max_abs_rsd_error_band) << " / " << pct(paper.max_abs_rsd_error_broadband)
       << " (band-limited / broadband truth), min SNR " << fixed(paper.min_snr_db, 1) << " dB, separation ratio "
       << fixed(paper.separation_ratio, 2) << ", frame leakage " << fixed(paper.max_frame_leakage_db, 1)
       << " dB, vibration leakage " << fixed(paper.max_vibration_leakage_db, 1) << " dB.\n\n";
  }

  md << "## Is " << band_name(s.grid.bands[s.grid.paper_index]) << " adequate for each run?\n\n";
  md << adequacy_list(s);
  if (s.options.filters.size() > 1) md << "\n## Brick-wall vs Butterworth on the paper band\n\n" << filter_comparison_table(s);

  md << "\n## Files\n\n- `bands.csv`: every run × filter × band; `aggregates.csv`: per filter × band, with rank; "
        "`runs.csv`: per run.\n- `bands.md`: the best bands.\n- Heat maps (x = low edge, y = high edge, paper band "
        "outlined in red, best band in orange):";
  for (std::size_t f = 0; f < s.options.filters.size(); ++f)
    for (const auto& hm : heatmap_metrics())
      md << " `heatmap_" << dsp::to_string(s.options.filters[f]) << "_" << hm.stem << ".png`";
  md << "\n";
  return md.str();
}

namespace {

// bands.csv: one row per run x filter x band with every metric.
std::string bands_csv(const StudyResult& s) {
  const std::size_t n_bands = s.grid.bands.size();
  std::ostringstream csv;
  const auto& cols = filter_study_band_columns();
  for (std::size_t i = 0; i < cols.size(); ++i) csv << (i ? "," : "") << cols[i];
  csv << "\n";
  for (std::size_t r = 0; r < s.runs.size(); ++r) {
    const dsp::RunInfo& run = s.runs[r];
    for (std::size_t f = 0; f < s.options.filters.size(); ++f) {
      for (std::size_t b = 0; b < n_bands; ++b) {
        const BandMetrics& m = s.metrics_at(r, f, b);
        csv << csv_field(run.label) << ',' << csv_field(run.material) << ','
            << (run.speed_rpm ? format_number(*run.speed_rpm) : "") << ',' << (run.is_control ? 1 : 0) << ','
            << dsp::to_string(m.filter) << ',' << format_number(m.band.lo_hz) << ',' << format_number(m.band.hi_hz) << ','
            << (is_paper(s, b) ? 1 : 0);
        for (double v : {m.sd_load_N, m.sd_truth_band_N, m.sd_truth_broadband_N, m.corr_filtered_truth,
                         m.corr_broadband_truth, m.rsd_load_percent, m.rsd_truth_band_percent,
                         m.rsd_truth_broadband_percent, m.rsd_error_band, m.rsd_error_broadband, m.snr_db,
                         m.truth_fraction_in_band, m.residual_truth_correlation, m.frame_leakage_db,
                         m.vibration_leakage_db, m.wobble_leakage_db, m.frame_residual_fraction,
                         m.vibration_residual_fraction, m.wobble_residual_fraction})
          csv << ',' << format_number(v);
        csv << "\n";
      }
    }
  }
  return csv.str();
}

// aggregates.csv: one row per filter x band, with its rank.
std::string aggregates_csv(const StudyResult& s) {
  const std::size_t n_bands = s.grid.bands.size();
  std::ostringstream csv;
  csv << "filter,lo_hz,hi_hz,is_paper_band,rank,eligible,cohesive_runs,mean_corr_broadband,mean_corr_filtered,"
         "min_corr_filtered,max_abs_rsd_error_band,max_abs_rsd_error_broadband,min_snr_db,mean_truth_fraction,"
         "max_frame_leakage_db,max_vibration_leakage_db,separation_ratio,ineligible_reason\n";
  for (std::size_t f = 0; f < s.options.filters.size(); ++f) {
    for (std::size_t b = 0; b < n_bands; ++b) {
      const BandAggregate& a = s.aggregate_at(f, b);
      csv << dsp::to_string(a.filter) << ',' << format_number(a.band.lo_hz) << ',' << format_number(a.band.hi_hz) << ','
          << (is_paper(s, b) ? 1 : 0) << ',' << a.rank << ',' << (a.eligible ? 1 : 0) << ',' << a.cohesive_runs;
      for (double v : {a.mean_corr_broadband, a.mean_corr_filtered, a.min_corr_filtered, a.max_abs_rsd_error_band,
                       a.max_abs_rsd_error_broadband, a.min_snr_db, a.mean_truth_fraction, a.max_frame_leakage_db,
                       a.max_vibration_leakage_db, a.separation_ratio})
        csv << ',' << format_number(v);
      csv << ',' << csv_field(a.ineligible_reason) << "\n";
    }
  }
  return csv.str();
}

// runs.csv: one row per run.
std::string runs_csv(const StudyResult& s) {
  std::ostringstream csv;
  csv << "run,material,speed_rpm,is_control,has_truth,truth_name,sample_rate_hz,n_samples,bed_weight_N,"
         "truth_scaling,truth_to_load_factor,regression_slope,regression_correlation,truth_peak_hz,"
         "truth_centroid_hz,frame_mode_hz,vibration_hz,wobble_hz\n";
  for (const auto& r : s.runs) {
    csv << csv_field(r.label) << ',' << csv_field(r.material) << ',' << (r.speed_rpm ? format_number(*r.speed_rpm) : "") << ','
        << (r.is_control ? 1 : 0) << ',' << (r.has_truth ? 1 : 0) << ',' << csv_field(r.truth_name) << ','
        << format_number(r.sample_rate_hz) << ',' << r.n_samples << ',' << format_number(r.bed_weight_N) << ','
        << dsp::to_string(r.scaling) << ',' << format_number(r.truth_to_load_factor) << ',' << format_number(r.regression_slope) << ','
        << format_number(r.regression_correlation) << ',' << format_number(r.truth_peak_hz) << ',' << format_number(r.truth_centroid_hz) << ','
        << format_number(r.structure.frame_mode_hz) << ',' << format_number(r.structure.vibration_hz) << ','
        << (r.structure.wobble_hz ? format_number(*r.structure.wobble_hz) : "") << "\n";
  }
  return csv.str();
}

// The heat-map cell of band b on the (low edge, high edge) grid of log cells.
struct BandCells {
  std::vector<std::pair<double, double>> x, y;
  std::pair<std::pair<double, double>, std::pair<double, double>> of(const StudyResult& s, const dsp::Band& b) const {
    return {x[edge_index(s.grid.lo_edges_hz, b.lo_hz)], y[edge_index(s.grid.hi_edges_hz, b.hi_hz)]};
  }
};

// The heat map of `metric` for filter f over (low edge, high edge), the paper band outlined in red and
// the best band in orange; none when no band has a value (e.g. separation without controls).
std::optional<HeatmapSpec> band_heatmap(const StudyResult& s, std::size_t f, const HeatmapMetric& metric,
                                        const BandCells& cells) {
  const char* filter = dsp::to_string(s.options.filters[f]);
  const BandAggregate* best = best_of(s, f);
  HeatmapSpec spec;
  spec.title = std::string(filter) + ": " + metric.title;
  spec.x_label = "low band edge [Hz]";
  spec.y_label = "high band edge [Hz]";
  spec.value_label = metric.value_label;
  spec.value_range = metric.range;
  spec.reverse_palette = metric.reverse;
  spec.value_format = metric.format;
  spec.x_tics = s.grid.lo_edges_hz;
  spec.y_tics = s.grid.hi_edges_hz;
  bool any_value = false;
  for (std::size_t b = 0; b < s.grid.bands.size(); ++b) {
    const BandAggregate& a = s.aggregate_at(f, b);
    const auto [x, y] = cells.of(s, a.band);
    HeatmapCell c{x.first, x.second, y.first, y.second, metric.value(a), {}};
    any_value = any_value || !std::isnan(c.value);
    if (metric.stem == "score" && !a.eligible && !std::isnan(c.value)) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "(%.3f)", c.value);
      c.text = buf;
    }
    spec.cells.push_back(std::move(c));
  }
  if (!any_value) return std::nullopt;
  const auto [px, py] = cells.of(s, s.grid.bands[s.grid.paper_index]);
  const bool paper_is_best = best && best->band_index == s.grid.paper_index;
  spec.markers.push_back({px.first, px.second, py.first, py.second,
                          (paper_is_best ? "paper band = best band " : "paper band ") +
                              band_name(s.grid.bands[s.grid.paper_index]),
                          "#e41a1c"});
  if (best && !paper_is_best) {
    const auto [bx, by] = cells.of(s, best->band);
    spec.markers.push_back({bx.first, bx.second, by.first, by.second,
                            "best band " + band_name(best->band) + (best->eligible ? "" : " (none eligible)"),
                            "#ff7f00"});
  }
  return spec;
}

}  // namespace

std::vector<std::string> write_filter_study(const fs::path& folder, const StudyResult& s) {
  std::vector<std::string> warnings;
  fs::create_directories(folder);
  write_text(folder / "bands.csv", bands_csv(s));
  write_text(folder / "aggregates.csv", aggregates_csv(s));
  write_text(folder / "runs.csv", runs_csv(s));
  write_text(folder / "bands.md", filter_study_bands_markdown(s));
  write_text(folder / "report.md", filter_study_report_markdown(s));
  const BandCells cells{log_edge_cells(s.grid.lo_edges_hz), log_edge_cells(s.grid.hi_edges_hz)};
  for (std::size_t f = 0; f < s.options.filters.size(); ++f) {
    const char* filter = dsp::to_string(s.options.filters[f]);
    for (const HeatmapMetric& metric : heatmap_metrics()) {
      const std::optional<HeatmapSpec> spec = band_heatmap(s, f, metric, cells);
      if (!spec) continue;
      const std::string w = write_heatmap(folder, std::string("heatmap_") + filter + "_" + metric.stem, *spec);
      if (!w.empty()) warnings.push_back(w);
    }
  }
  return warnings;
}

}  // namespace vgdr::scenarios

namespace vgdr::scenarios {

std::vector<VariantSummaryRow> filter_study_variant_summary(const std::vector<FilterStudyVariantResult>& variants) {
  std::vector<VariantSummaryRow> rows;
  for (const auto& v : variants) {
    const StudyResult& s = v.study;
    double fmin = std::numeric_limits<double>::infinity(), fmax = -fmin;
    for (const auto& r : s.runs) {
      fmin = std::min(fmin, r.structure.frame_mode_hz);
      fmax = std::max(fmax, r.structure.frame_mode_hz);
    }
    for (std::size_t f = 0; f < s.options.filters.size(); ++f) {
      VariantSummaryRow row;
      row.variant = v.name;
      row.filter = dsp::to_string(s.options.filters[f]);
      row.frame_mode_min_hz = fmin;
      row.frame_mode_max_hz = fmax;
      const BandAggregate& paper = s.aggregate_at(f, s.grid.paper_index);
      row.paper_rank = paper.rank;
      row.paper_eligible = paper.eligible;
      row.paper_score = paper.mean_corr_broadband;
      row.paper_min_corr_filtered = paper.min_corr_filtered;
      row.paper_max_abs_rsd_error = paper.max_abs_rsd_error_band;
      for (const auto& a : s.paper_band_assessments) {
        if (a.filter != s.options.filters[f]) continue;
        ++row.assessed_runs;
        row.paper_adequate_runs += a.adequate ? 1 : 0;
      }
      if (const BandAggregate* best = best_of(s, f)) {
        row.best_band = best->band;
        row.best_eligible = best->eligible;
        row.best_score = best->mean_corr_broadband;
        row.best_max_abs_rsd_error = best->max_abs_rsd_error_band;
        for (const auto& a : s.paper_band_assessments) {
          if (a.filter != s.options.filters[f]) continue;
          row.best_adequate_runs += dsp::assess_band(s, a.run_index, f, best->band_index, s.options.adequacy).adequate;
        }
      } else {
        row.best_band = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
      }
      rows.push_back(row);
    }
  }
  return rows;
}

namespace {
std::string verdict(std::size_t adequate, std::size_t assessed) {
  if (assessed == 0) return "not assessed";
  if (adequate == assessed) return "adequate (" + std::to_string(adequate) + "/" + std::to_string(assessed) + ")";
  return "**inadequate** (" + std::to_string(adequate) + "/" + std::to_string(assessed) + " adequate)";
}
std::string hz_range(double lo, double hi) {
  return std::abs(hi - lo) <= 0.005 * std::abs(hi) ? sig(lo, 3) + " Hz" : sig(lo, 3) + "–" + sig(hi, 3) + " Hz";
}
}  // namespace

std::string filter_study_variants_markdown(const std::vector<FilterStudyVariantResult>& variants) {
  std::ostringstream md;
  const auto rows = filter_study_variant_summary(variants);
  md << "\n# Robustness variants\n\n"
        "Each variant repeats the runs on a changed rig or at another speed and is evaluated as a study of its "
        "own (its files in `variants/<name>/`; the baseline's are this folder's). Paper band adequate = "
        "`assess_band` passes for every cohesive run (docs/filter-study.md); n/N counts the runs.\n\n"
        "| variant | filter | frame mode | best band | best score | best band adequate | paper rank | paper "
        "eligible | paper band verdict | paper r(F, e) | paper min r(F, T) | paper max \\|RSD err\\| |\n"
        "|---|---|---|---|---:|---|---:|---|---|---:|---:|---:|\n";
  for (const auto& r : rows) {
    md << "| " << r.variant << " | " << r.filter << " | " << hz_range(r.frame_mode_min_hz, r.frame_mode_max_hz)
       << " | " << (std::isnan(r.best_band.lo_hz) ? std::string("–") : band_name(r.best_band))
       << (r.best_eligible ? "" : " (none eligible)") << " | " << fixed(r.best_score, 4) << " | "
       << (r.assessed_runs ? std::to_string(r.best_adequate_runs) + "/" + std::to_string(r.assessed_runs) : "–")
       << " | " << (r.paper_rank ? std::to_string(r.paper_rank) : "–") << " | " << (r.paper_eligible ? "yes" : "no")
       << " | " << verdict(r.paper_adequate_runs, r.assessed_runs) << " | " << fixed(r.paper_score, 4) << " | "
       << fixed(r.paper_min_corr_filtered, 4) << " | " << pct(r.paper_max_abs_rsd_error) << " |\n";
  }
  for (const auto& v : variants) {
    const StudyResult& s = v.study;
    const std::string paper_name = band_name(s.grid.bands[s.grid.paper_index]);
    md << "\n## Variant " << v.name << "\n\n" << v.description << "\n\n";
    for (const auto& r : s.runs) md << run_line(r);
    md << "\n";
    for (std::size_t f = 0; f < s.options.filters.size(); ++f) {
      const char* name = dsp::to_string(s.options.filters[f]);
      const BandAggregate* best = best_of(s, f);
      const BandAggregate& paper = s.aggregate_at(f, s.grid.paper_index);
      std::size_t adequate = 0, assessed = 0;
      for (const auto& a : s.paper_band_assessments) {
        if (a.filter != s.options.filters[f]) continue;
        ++assessed;
        adequate += a.adequate ? 1 : 0;
      }
      md << "- **" << name << "**: " << paper_name << " is " << verdict(adequate, assessed) << ", rank "
         << paper.rank << " of " << s.ranking[f].size()
         << (paper.eligible ? " (eligible)" : " (not eligible: " + paper.ineligible_reason + ")") << ", score "
         << fixed(paper.mean_corr_broadband, 4) << ", max |RSD error| " << pct(paper.max_abs_rsd_error_band)
         << ", separation " << fixed(paper.separation_ratio, 2) << ", frame leakage "
         << fixed(paper.max_frame_leakage_db, 1) << " dB.";
      if (best) {
        md << " Best band **" << band_name(best->band) << "**" << (best->eligible ? "" : " (no band is eligible)")
           << ": score " << fixed(best->mean_corr_broadband, 4) << ", max |RSD error| "
           << pct(best->max_abs_rsd_error_band) << ", " << pct(best->mean_truth_fraction, 0)
           << " of the truth variance in band.";
        if (best->band_index != s.grid.paper_index && adequate < assessed) {
          std::size_t best_ok = 0;
          for (const auto& a : s.paper_band_assessments) {
            if (a.filter != s.options.filters[f]) continue;
            best_ok += dsp::assess_band(s, a.run_index, f, best->band_index, s.options.adequacy).adequate;
          }
          md << " The best band is adequate for " << best_ok << " of " << assessed << " cohesive runs"
             << (best_ok == assessed ? ": use it here." : ": no grid band is adequate for every run.");
        }
      }
      md << "\n";
    }
    md << "\nPaper band per run:\n\n" << adequacy_list(s);
    if (s.options.filters.size() > 1) {
      md << "\nBrick-wall vs Butterworth on the paper band:\n\n" << filter_comparison_table(s);
    }
  }
  return md.str();
}

void write_filter_study_variants(const fs::path& folder, const std::vector<FilterStudyVariantResult>& variants) {
  if (variants.empty()) throw std::invalid_argument("write_filter_study_variants: no variants");
  std::ostringstream csv;
  csv << "variant,filter,frame_mode_min_hz,frame_mode_max_hz,best_lo_hz,best_hi_hz,best_eligible,best_score,"
         "best_max_abs_rsd_error_band,best_adequate_runs,paper_rank,paper_eligible,paper_adequate_runs,"
         "assessed_runs,paper_score,paper_min_corr_filtered,paper_max_abs_rsd_error_band\n";
  for (const auto& r : filter_study_variant_summary(variants)) {
    csv << csv_field(r.variant) << ',' << r.filter << ',' << format_number(r.frame_mode_min_hz) << ','
        << format_number(r.frame_mode_max_hz) << ',' << format_number(r.best_band.lo_hz) << ',' << format_number(r.best_band.hi_hz) << ','
        << (r.best_eligible ? 1 : 0) << ',' << format_number(r.best_score) << ',' << format_number(r.best_max_abs_rsd_error) << ','
        << r.best_adequate_runs << ',' << r.paper_rank << ',' << (r.paper_eligible ? 1 : 0) << ','
        << r.paper_adequate_runs << ',' << r.assessed_runs << ',' << format_number(r.paper_score) << ','
        << format_number(r.paper_min_corr_filtered) << ',' << format_number(r.paper_max_abs_rsd_error) << "\n";
  }
  fs::create_directories(folder);
  write_text(folder / "variants.csv", csv.str());
  write_text(folder / "report.md",
             filter_study_report_markdown(variants.front().study) + filter_study_variants_markdown(variants));
}

}  // namespace vgdr::scenarios
