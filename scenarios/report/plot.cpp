#include "scenarios/report/plot.h"

#include "dsp/format.h"
#include "scenarios/report/results_dir.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace vgdr::scenarios {
namespace fs = std::filesystem;

std::string gnuplot_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

namespace {
std::string quote(const std::string& s) { return gnuplot_quote(s); }

// The labels' font (points) and, for place_labels_log_x, its mean character width and text line
// height and the graph's share of the image (pngcairo, 'Sans,10', gnuplot's default margins with the key
// below; measured on the spectrum plots: 7.1-7.4 px per character of their labels, lines 14 px apart,
// the graph 1,073 of 1,200 px wide and 549 of 700 px high).
constexpr int kLabelFontPt = 10;
constexpr double kLabelCharPx = 7.3;
constexpr double kLabelLinePx = 14.0;
constexpr double kGraphWidthFraction = 0.9;
constexpr double kGraphHeightFraction = 0.78;

// The range [lo, hi] a log axis shows: its set range, else the positive finite values of the series
// (x or y) widened to whole decades, as gnuplot autoscales; nullopt when there is none.
std::optional<std::pair<double, double>> log_axis_extent(const PlotSpec& spec, bool x_axis) {
  const auto& range = x_axis ? spec.x_range : spec.y_range;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  if (range) {
    lo = range->first, hi = range->second;
  } else {
    for (const auto& ser : spec.series)
      for (double v : x_axis ? ser.x : ser.y)
        if (v > 0.0 && std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (hi > 0.0) lo = std::pow(10.0, std::floor(std::log10(lo))), hi = std::pow(10.0, std::ceil(std::log10(hi)));
  }
  if (!(lo > 0.0 && hi > lo && std::isfinite(hi))) return std::nullopt;
  return std::make_pair(lo, hi);
}

// Every label's placement: on a log-x axis place_labels_log_x (heights compared on a log-y axis); else
// the default.
std::vector<LabelPlacement> label_placements(const PlotSpec& spec) {
  const auto x = spec.log_x ? log_axis_extent(spec, true) : std::nullopt;
  if (!x) return std::vector<LabelPlacement>(spec.labels.size());
  LabelScales scales;
  scales.x_hi = x->second;
  scales.x_decades_per_char =
      std::log10(x->second / x->first) * kLabelCharPx / (kGraphWidthFraction * spec.width_px);
  if (const auto y = spec.log_y ? log_axis_extent(spec, false) : std::nullopt) {
    scales.y_decades_per_line =
        std::log10(y->second / y->first) * kLabelLinePx / (kGraphHeightFraction * spec.height_px);
  }
  return place_labels_log_x(spec.labels, scales);
}

// The ticks of a log axis: log_axis_ticks over its range when it has one and they exist, else
// gnuplot's powers of ten labelled 10^k.
void log_axis_format(std::ostream& g, const char* axis, const std::optional<std::pair<double, double>>& range) {
  const std::vector<double> ticks = range ? log_axis_ticks(range->first, range->second) : std::vector<double>{};
  if (ticks.empty()) {
    g << "set format " << axis << " '10^{%L}'\n";
    return;
  }
  g << "set " << axis << "tics (";
  for (std::size_t i = 0; i < ticks.size(); ++i) g << (i ? ", " : "") << quote(format_number(ticks[i])) << ' ' << ticks[i];
  g << ")\n";
}
}  // namespace

std::vector<double> log_axis_ticks(double lo, double hi, double max_decades) {
  if (!(lo > 0.0 && hi > lo && std::isfinite(hi)) || std::log10(hi / lo) > max_decades) return {};
  auto ticks_with = [&](const std::vector<int>& mantissas) {
    std::vector<double> out;
    for (int k = static_cast<int>(std::floor(std::log10(lo))); k <= static_cast<int>(std::ceil(std::log10(hi))); ++k)
      for (int m : mantissas) {
        const double v = m * std::pow(10.0, k);
        const double slack = 1e-9 * v;  // a tick at an end of the range, e.g. 1 of [1, 30], is inside
        if (v >= lo - slack && v <= hi + slack) out.push_back(v);
      }
    return out;
  };
  std::vector<double> ticks = ticks_with({1, 2, 5});
  if (ticks.size() < 3) ticks = ticks_with({1, 2, 3, 4, 5, 6, 7, 8, 9});
  return ticks;
}

std::vector<LabelPlacement> place_labels_log_x(const std::vector<PlotLabel>& labels, const LabelScales& scales) {
  struct Text {
    double lo, hi;  // log10 x of the text's ends
    double base;    // height of its point in text lines (log10 y / decades per line; 0 without heights)
    std::size_t label;
  };
  std::vector<LabelPlacement> place(labels.size());
  std::vector<Text> texts;
  const bool heights = scales.y_decades_per_line > 0.0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const PlotLabel& l = labels[i];
    if (!(l.x > 0.0 && std::isfinite(l.x)) || (heights && !(l.y > 0.0 && std::isfinite(l.y)))) continue;
    const double at = std::log10(l.x), width = (1.0 + static_cast<double>(l.text.size())) * scales.x_decades_per_char;
    const double base = heights ? std::log10(l.y) / scales.y_decades_per_line : 0.0;
    place[i].right_aligned = at + width > std::log10(scales.x_hi);
    texts.push_back(place[i].right_aligned ? Text{at - width, at, base, i} : Text{at, at + width, base, i});
  }
  std::sort(texts.begin(), texts.end(),
            [](const Text& a, const Text& b) { return a.lo < b.lo || (a.lo == b.lo && a.label < b.label); });
  const auto height = [&](const Text& t) { return t.base + kLabelLineSpacing * place[t.label].line; };
  for (std::size_t n = 0; n < texts.size(); ++n) {
    const Text& t = texts[n];
    for (bool clash = true; clash;) {
      clash = false;
      for (std::size_t m = 0; m < n && !clash; ++m)
        clash = texts[m].hi > t.lo && std::abs(height(texts[m]) - height(t)) < 1.0;
      if (clash) ++place[t.label].line;
    }
  }
  return place;
}

std::string gnuplot_png_header(const std::string& png_name, int width_px, int height_px, const std::string& title) {
  std::ostringstream g;
  g << "set terminal pngcairo size " << width_px << "," << height_px << " enhanced font 'Sans,12'\n";
  g << "set output " << quote(png_name) << "\n";
  g << "set title " << quote(title) << " noenhanced\n";
  return g.str();
}

std::string gnuplot_key_below_label(std::size_t entries, std::size_t columns) {
  const std::size_t rows = (entries + columns - 1) / columns;
  return "set bmargin " + std::to_string(4 + rows) +
         "\nset key at screen 0.5, screen 0.01 center bottom horizontal maxcols " + std::to_string(columns);
}

std::size_t key_columns_that_fit(int width_px, std::size_t longest_title_chars, std::size_t max_columns) {
  const double column_px = kKeyCharWidth_px * static_cast<double>(longest_title_chars + kKeySampleChars);
  const auto fit = static_cast<std::size_t>(std::max(0.0, std::floor(static_cast<double>(width_px) / column_px)));
  return std::clamp<std::size_t>(fit, 1, std::max<std::size_t>(1, max_columns));
}

std::string render_gnuplot_script(const fs::path& folder, const std::string& stem, const std::string& script,
                                  const std::string& what) {
  const fs::path gp = folder / (stem + ".gp");
  write_staged_file(gp, [&](std::ostream& out) { out << script; });
  const std::string cmd = "cd " + quote(folder.string()) + " && gnuplot " + quote(gp.filename().string()) +
                          " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) return "gnuplot failed or is not installed; " + what + " data and script kept: " + gp.string();
  return {};
}

std::string write_plot(const fs::path& folder, const std::string& stem, const PlotSpec& spec) {
  const fs::path dat = folder / (stem + ".dat");
  const fs::path png = folder / (stem + ".png");
  write_staged_file(dat, [&](std::ostream& out) {
    out.precision(10);
    for (std::size_t s = 0; s < spec.series.size(); ++s) {
      const auto& ser = spec.series[s];
      out << "# series " << s << ": " << ser.title << "\n";
      const bool err = !ser.y_error.empty();
      for (std::size_t i = 0; i < ser.x.size() && i < ser.y.size(); ++i) {
        if (!std::isfinite(ser.x[i]) || !std::isfinite(ser.y[i])) continue;
        if ((spec.log_x && ser.x[i] <= 0) || (spec.log_y && ser.y[i] <= 0)) continue;
        out << ser.x[i] << ' ' << ser.y[i];
        if (err) out << ' ' << ser.y_error[i];
        out << '\n';
      }
      out << "\n\n";  // gnuplot data-set separator (index s)
    }
  });
  std::ostringstream g;
  g << gnuplot_png_header(png.filename().string(), spec.width_px, spec.height_px, spec.title);
  g << "set xlabel " << quote(spec.x_label) << "\nset ylabel " << quote(spec.y_label) << "\n";
  if (!spec.y2_label.empty()) g << "set y2label " << quote(spec.y2_label) << "\nset y2tics\nset ytics nomirror\n";
  constexpr std::size_t kKeyColumns = 4;  // key entries per row below the x label
  const bool band_entry = !spec.shaded_x_bands.empty() && !spec.shaded_band_title.empty();
  std::size_t key_entries = band_entry ? 1 : 0;
  std::size_t longest = band_entry ? spec.shaded_band_title.size() : 0;
  for (const auto& ser : spec.series) {
    key_entries += ser.title.empty() ? 0 : 1;
    longest = std::max(longest, ser.title.size());
  }
  const std::size_t columns = key_columns_that_fit(spec.width_px, longest, kKeyColumns);
  g << "set grid\n" << gnuplot_key_below_label(key_entries, columns) << "\n";
  if (spec.log_x) {
    g << "set logscale x\n";
    log_axis_format(g, "x", spec.x_range);
  }
  if (spec.log_y) {
    g << "set logscale y\n";
    log_axis_format(g, "y", spec.y_range);
  }
  if (spec.x_range) g << "set xrange [" << spec.x_range->first << ":" << spec.x_range->second << "]\n";
  if (spec.y_range) g << "set yrange [" << spec.y_range->first << ":" << spec.y_range->second << "]\n";
  int obj = 1;
  for (const auto& [lo, hi] : spec.shaded_x_bands) {
    g << "set object " << obj++ << " rect from " << lo << ", graph 0 to " << hi
      << ", graph 1 behind fillcolor rgb '#cfe8cf' fillstyle solid 0.6 noborder\n";
  }
  const std::vector<LabelPlacement> placed = label_placements(spec);
  for (std::size_t i = 0; i < spec.labels.size(); ++i) {
    const PlotLabel& l = spec.labels[i];
    g << "set label " << i + 1 << " " << quote(l.text) << " at " << l.x << "," << l.y
      << (placed[i].right_aligned ? " right offset -0.5," : " offset 0.5,")
      << 0.8 + kLabelLineSpacing * placed[i].line << " font 'Sans," << kLabelFontPt << "' noenhanced\n";
  }
  g << "plot ";
  bool first = true;
  if (!spec.shaded_x_bands.empty() && !spec.shaded_band_title.empty()) {
    // A legend entry for the shaded band (an invisible filled curve).
    g << "NaN with filledcurves fillcolor rgb '#cfe8cf' title " << quote(spec.shaded_band_title);
    first = false;
  }
  for (std::size_t s = 0; s < spec.series.size(); ++s) {
    const auto& ser = spec.series[s];
    if (!first) g << ", \\\n     ";
    first = false;
    g << quote(dat.filename().string()) << " index " << s;
    if (!ser.y_error.empty()) {
      g << " using 1:2:3 with yerrorlines";
    } else {
      g << " using 1:2 with " << ser.style;
    }
    g << " lw " << ser.line_width;
    if (ser.dash_type != 1) g << " dt " << ser.dash_type;
    if (!ser.color.empty()) g << " lc rgb " << quote(ser.color);
    if (ser.second_y_axis) g << " axes x1y2";
    g << " title " << quote(ser.title) << " noenhanced";
  }
  g << "\n";
  return render_gnuplot_script(folder, stem, g.str(), "plot");
}

}  // namespace vgdr::scenarios
