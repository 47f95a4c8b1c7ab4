#include "scenarios/report/analysis_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "dsp/format.h"
#include "dsp/normalize.h"
#include "scenarios/report/plot.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/report/version.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
json peaks_json(const std::vector<dsp::Peak>& peaks) {
  json arr = json::array();
  for (const auto& p : peaks) arr.push_back({{"frequency_hz", p.frequency_hz}, {"power", p.power}});
  return arr;
}

void append_number(std::string& line, double v) {
  if (std::isnan(v)) return;  // an empty field: not measured
  line.append(format_number(v));
}

// Spectrum decimated in log-frequency for plotting: the maximum of each log bucket (peaks kept).
void decimate_log(const dsp::Spectrum& s, std::size_t buckets, std::vector<double>& f, std::vector<double>& p) {
  if (s.frequency_hz.size() < 2) return;
  const double f_min = s.frequency_hz[1], f_max = s.frequency_hz.back();
  const double ratio = std::log(f_max / f_min);
  std::size_t i = 1;
  for (std::size_t b = 0; b < buckets && i < s.frequency_hz.size(); ++b) {
    const double hi = f_min * std::exp(ratio * static_cast<double>(b + 1) / static_cast<double>(buckets));
    std::size_t best = i;
    while (i < s.frequency_hz.size() && s.frequency_hz[i] <= hi) {
      if (s.psd[i] > s.psd[best]) best = i;
      ++i;
    }
    if (best < s.frequency_hz.size() && s.frequency_hz[best] <= hi) {
      f.push_back(s.frequency_hz[best]);
      p.push_back(s.psd[best]);
    }
  }
}

PlotSeries series(std::string title, std::string style, std::string color, double line_width) {
  PlotSeries s;
  s.title = std::move(title);
  s.style = std::move(style);
  s.color = std::move(color);
  s.line_width = line_width;
  return s;
}

std::string si(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}
}  // namespace

void write_csv(const fs::path& file, const std::vector<std::string>& header,
               const std::vector<std::vector<double>>& columns) {
  write_staged_file(file, [&](std::ostream& out) {
    std::string line;
    for (std::size_t c = 0; c < header.size(); ++c) line += (c ? "," : "") + header[c];
    out << line << '\n';
    const std::size_t n = columns.empty() ? 0 : columns.front().size();
    for (std::size_t i = 0; i < n; ++i) {
      line.clear();
      for (std::size_t c = 0; c < columns.size(); ++c) {
        if (c) line += ',';
        append_number(line, columns[c][i]);
      }
      line += '\n';
      out.write(line.data(), static_cast<std::streamsize>(line.size()));
    }
  });
}

void decimate_envelope(const std::vector<double>& t, const std::vector<double>& y, std::size_t max_points,
                       std::vector<double>& t_out, std::vector<double>& y_out) {
  const std::size_t n = std::min(t.size(), y.size());
  if (n <= max_points || max_points < 4) {
    t_out.assign(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(n));
    y_out.assign(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(n));
    return;
  }
  const std::size_t buckets = max_points / 2;
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t lo = b * n / buckets, hi = (b + 1) * n / buckets;
    if (lo >= hi) continue;
    auto [mn, mx] = std::minmax_element(y.begin() + static_cast<std::ptrdiff_t>(lo),
                                        y.begin() + static_cast<std::ptrdiff_t>(hi));
    const std::size_t i_mn = static_cast<std::size_t>(mn - y.begin());
    const std::size_t i_mx = static_cast<std::size_t>(mx - y.begin());
    const std::size_t a = std::min(i_mn, i_mx), c = std::max(i_mn, i_mx);
    t_out.push_back(t[a]);
    y_out.push_back(y[a]);
    if (c != a) {
      t_out.push_back(t[c]);
      y_out.push_back(y[c]);
    }
  }
}

std::vector<double> analysed_raw_signal(const dsp::Recording& recording, const dsp::AnalysisOptions& options) {
  std::vector<double> x = dsp::to_newtons(recording, options.counts_calibration);
  if (options.density_kg_m3) return dsp::weight_to_volume_m3(x, *options.density_kg_m3);
  return x;
}

json json_or_null(const std::optional<double>& value) { return value ? json(*value) : json(nullptr); }

std::string plus_minus_text(const std::optional<double>& se) {
  if (!se) return "";
  char text[40];
  std::snprintf(text, sizeof text, " +- %.2g", *se);
  return text;
}

json analysis_summary_json(const dsp::AnalysisResult& r, const dsp::AnalysisOptions& options) {
  json j;
  j["vgdr_version"] = std::string(kVersion) + " (" + kGitDescribe + ")";
  j["source"] = r.source;
  if (r.speed_rpm) j["speed_rpm"] = *r.speed_rpm;
  j["sample_rate_hz"] = r.sample_rate_hz;
  j["n_samples"] = r.n_samples;
  j["record_length_s"] = r.duration_s;
  j["start_time_s"] = r.start_time_s;
  j["band_hz"] = {r.band_lo_hz, r.band_hi_hz};
  j["filter"] = dsp::to_string(r.filter);
  if (r.filter == dsp::FilterKind::butterworth) j["butterworth_order"] = options.butterworth.order;
  j["signal_unit"] = r.signal_unit;
  if (options.density_kg_m3) j["density_kg_m3"] = *options.density_kg_m3;
  if (options.bed_weight_N) j["bed_weight_N"] = *options.bed_weight_N;
  j["raw"] = {{"mean", r.raw_mean}, {"sd", r.raw_sd}};
  j["filtered"] = {{"mean", r.mean}, {"variance", r.variance}, {"sd", r.sd}};
  j["rsd_percent"] = r.rsd_percent;
  j["rsd_se_percent"] = json_or_null(r.rsd_se_percent);
  j["rsd_se"] = {{"blocks", r.rsd_se_blocks},
                 {"block_length_s", r.rsd_se_block_s},
                 {"block_rsd_percent", r.rsd_block_percent},
                 {"definition", "record-length standard error of rsd_percent, percentage points: batch means of "
                                "the band-passed signal's variance over blocks of 1 / band_lo (docs/dsp.md); null "
                                "below 2 blocks; not the spread between beds (seeds)"}};
  j["rsd_reference"] = {{"kind", dsp::to_string(r.rsd_reference)}, {"value", r.rsd_reference_value},
                        {"definition", "RSD = 100 * SD(band-passed signal) / reference; reference (kind, "
                                       "--rsd-reference) = mean bed weight (bed_weight, the default), the mean "
                                       "of the raw signal (raw_mean: includes dead weight and counterweight; "
                                       "also the fallback without a bed weight), the load cell's full scale "
                                       "(load_cell_full_scale), 100 g-force (sd_grams: the SD in grams) or "
                                       "100 cm3 (sd_cm3: the SD of the volume signal in cm3)"}};
  j["spectrum"] = {{"method", dsp::to_string(r.spectrum_method)}, {"resolution_hz", r.spectrum.resolution_hz}};
  j["peaks"] = peaks_json(r.peaks);
  j["peaks_in_band"] = peaks_json(r.peaks_in_band);
  const auto& a = r.avalanches;
  j["avalanches"] = {{"detector", "drop from a local maximum to the next local minimum larger than the "
                                  "threshold (hysteresis); see docs/dsp.md"},
                     {"threshold", a.threshold},
                     {"count", a.events.size()},
                     {"rate_hz", a.rate_hz},
                     {"mean_interval_s", a.mean_interval_s},
                     {"sd_interval_s", a.sd_interval_s},
                     {"mean_amplitude", a.mean_amplitude},
                     {"sd_amplitude", a.sd_amplitude},
                     {"histogram_edges", a.histogram_edges},
                     {"histogram_counts", a.histogram_counts}};
  j["warnings"] = r.warnings;
  return j;
}

void write_analysis_outputs(const fs::path& folder, const std::string& prefix, const dsp::AnalysisResult& r,
                            const std::vector<double>& raw, json summary,
                            std::vector<std::string>& warnings, std::span<const dsp::ExpectedLine> expected_lines) {
  const std::size_t n = r.filtered.size();
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = r.start_time_s + static_cast<double>(i) / r.sample_rate_hz;
  write_csv(folder / (prefix + "spectrum.csv"), {"frequency_hz", "psd_" + r.signal_unit + "2_per_hz"},
            {r.spectrum.frequency_hz, r.spectrum.psd});
  write_csv(folder / (prefix + "filtered.csv"), {"time_s", "raw_" + r.signal_unit, "filtered_" + r.signal_unit},
            {t, raw, r.filtered});

  // Power spectrum, log-log, band shaded, peaks labelled (paper Fig. 5).
  PlotSpec spec;
  spec.title = "Power spectrum" + (r.speed_rpm ? " at " + si(*r.speed_rpm) + " rpm" : std::string()) + " — " +
               fs::path(r.source).filename().string();
  spec.x_label = "frequency [Hz]";
  spec.y_label = "PSD [" + r.signal_unit + "^2/Hz]";
  spec.log_x = spec.log_y = true;
  spec.shaded_x_bands = {{r.band_lo_hz, r.band_hi_hz}};
  spec.shaded_band_title = "pass band " + si(r.band_lo_hz) + "–" + si(r.band_hi_hz) + " Hz";
  PlotSeries ps = series("PSD (" + std::string(dsp::to_string(r.spectrum_method)) + ")", "lines", "#1f4e9c", 1.0);
  decimate_log(r.spectrum, 3000, ps.x, ps.y);
  spec.series.push_back(std::move(ps));
  // Label the rig's own lines where they are known (frame mode, vibration, drum wobble: each the
  // strongest peak in its search window), then the strongest in-band peaks; without known lines, the
  // strongest peaks above and below the band. Labels stay at least a factor 1.5 apart in frequency.
  PlotSeries pk = series("labelled peaks", "points", "#c0392b", 2.0);
  const std::vector<dsp::LineMatch> matches = dsp::match_expected_lines(r.spectrum, expected_lines);
  if (!matches.empty()) {
    json lines = json::array();
    for (const auto& m : matches) {
      lines.push_back({{"name", m.line.name},
                       {"expected_hz", m.line.frequency_hz},
                       {"search_hz", {m.search_lo_hz, m.search_hi_hz}},
                       {"frequency_hz", m.peak ? json(m.peak->frequency_hz) : json()},
                       {"power", m.peak ? json(m.peak->power) : json()}});
      if (!m.peak) continue;
      pk.x.push_back(m.peak->frequency_hz);
      pk.y.push_back(m.peak->power);
      const std::string text = m.line.name + " " + si(m.peak->frequency_hz) + " Hz";
      spec.labels.push_back({m.peak->frequency_hz, m.peak->power, text});
    }
    summary["expected_lines"] = std::move(lines);
  }
  auto label_peaks = [&](double f_min_hz, double f_max_hz, std::size_t max_labels) {
    dsp::PeakOptions po;
    po.max_peaks = 60;
    po.f_min_hz = f_min_hz;
    po.f_max_hz = f_max_hz;
    std::size_t used = 0;
    for (const auto& p : dsp::find_peaks(r.spectrum, po)) {
      if (used == max_labels) break;
      bool crowded = false;
      for (double f : pk.x) crowded = crowded || (std::max(f, p.frequency_hz) / std::min(f, p.frequency_hz) < 1.5);
      if (crowded) continue;
      pk.x.push_back(p.frequency_hz);
      pk.y.push_back(p.power);
      spec.labels.push_back({p.frequency_hz, p.power, si(p.frequency_hz) + " Hz"});
      ++used;
    }
  };
  label_peaks(r.band_lo_hz, r.band_hi_hz, 3);  // avalanches
  if (matches.empty()) {
    label_peaks(r.band_hi_hz, std::numeric_limits<double>::infinity(), 3);  // frame mode, vibration
    label_peaks(0.0, r.band_lo_hz, 1);                                      // slow drift / wobble
  }
  spec.series.push_back(std::move(pk));
  if (auto w = write_plot(folder, prefix + "spectrum", spec); !w.empty()) warnings.push_back(w);

  // Raw vs filtered on one scale (paper Fig. 6): raw minus its mean so both share an axis.
  PlotSpec sig;
  sig.title = "Raw (mean removed) and band-passed signal, " + si(r.band_lo_hz) + "–" + si(r.band_hi_hz) + " Hz";
  sig.x_label = "time [s]";
  sig.y_label = "signal [" + r.signal_unit + "]";
  std::vector<double> raw0(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) raw0[i] = raw[i] - r.raw_mean;
  PlotSeries s_raw = series("raw − mean", "lines", "#4a7fd4", 0.8);
  decimate_envelope(t, raw0, 8000, s_raw.x, s_raw.y);
  PlotSeries s_f = series("filtered", "lines", "#d62728", 1.8);
  decimate_envelope(t, r.filtered, 8000, s_f.x, s_f.y);
  sig.series = {std::move(s_raw), std::move(s_f)};
  if (auto w = write_plot(folder, prefix + "signal", sig); !w.empty()) warnings.push_back(w);

  summary["outputs"] = {prefix + kRunSummaryFile, prefix + "spectrum.csv", prefix + "filtered.csv",
                        prefix + "spectrum.png", prefix + "signal.png"};
  if (!warnings.empty()) {
    for (const auto& w : warnings) summary["warnings"].push_back(w);
  }
  write_staged_file(folder / (prefix + kRunSummaryFile), [&](std::ostream& out) { out << summary.dump(2) << '\n'; });
}

std::string write_sd_vs_rpm_plot(const fs::path& folder, const std::string& stem,
                                 const std::vector<std::pair<std::string, std::vector<SpeedResult>>>& curves,
                                 bool plot_rsd) {
  PlotSpec spec;
  spec.title = plot_rsd ? "RSD of the band-passed load-cell signal vs drum speed"
                        : "SD of the band-passed load-cell signal vs drum speed";
  spec.x_label = "drum speed [rpm]";
  const std::string unit = curves.empty() || curves.front().second.empty() ? "" : curves.front().second.front().signal_unit;
  spec.y_label = plot_rsd ? "RSD [%]" : "SD [" + unit + "]";
  for (const auto& [label, speeds] : curves) {
    PlotSeries s = series(label, "linespoints", "", 2.0);
    bool any_spread = false;
    for (const auto& sr : speeds) {
      s.x.push_back(sr.speed_rpm);
      s.y.push_back(plot_rsd ? sr.rsd_percent : sr.sd);
      const double e = (plot_rsd ? sr.rsd_spread_percent : sr.sd_spread).value_or(0.0);
      s.y_error.push_back(e);
      any_spread = any_spread || e > 0;
    }
    if (!any_spread) s.y_error.clear();
    spec.series.push_back(std::move(s));
  }
  return write_plot(folder, stem, spec);
}

}  // namespace vgdr::scenarios
