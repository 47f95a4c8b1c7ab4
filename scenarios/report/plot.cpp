#include "scenarios/report/plot.h"

#include "dsp/format.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <cstdio>
#include <cstdlib>
#include <fstream>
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

// The labels' font (points) and, for label_lines_log_x, its mean character width and the graph's
// share of the image width (pngcairo, 'Sans,10', gnuplot's default margins; measured on the tiny
// run's spectrum plot: 7.1-7.4 px per character of its labels, the graph 1,073 of 1,200 px); a text
// line's height in character heights (gnuplot's offset unit).
constexpr int kLabelFontPt = 10;
constexpr double kLabelCharPx = 7.3;
constexpr double kGraphWidthFraction = 0.9;
constexpr double kLabelLineHeightChars = 1.2;

// Every label's text line: on a log-x axis, label_lines_log_x over the decades the axis spans (its
// range, else the series' x extent widened to whole decades, as gnuplot autoscales); else all 0.
std::vector<int> label_lines(const PlotSpec& spec) {
  std::vector<int> zero(spec.labels.size(), 0);
  if (!spec.log_x || spec.labels.size() < 2) return zero;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  if (spec.x_range) {
    lo = spec.x_range->first, hi = spec.x_range->second;
  } else {
    for (const auto& ser : spec.series)
      for (double x : ser.x)
        if (x > 0.0 && std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
    if (hi > 0.0) lo = std::pow(10.0, std::floor(std::log10(lo))), hi = std::pow(10.0, std::ceil(std::log10(hi)));
  }
  if (!(lo > 0.0 && hi > lo && std::isfinite(hi))) return zero;
  const double chars = kGraphWidthFraction * spec.width_px / kLabelCharPx;
  return label_lines_log_x(spec.labels, std::log10(hi / lo) / chars);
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

std::vector<int> label_lines_log_x(const std::vector<PlotLabel>& labels, double decades_per_char) {
  struct Span {
    double lo, hi;  // log10 x of the text's ends
    std::size_t label;
  };
  std::vector<Span> spans;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const PlotLabel& l = labels[i];
    if (!(l.x > 0.0 && std::isfinite(l.x))) continue;
    const double at = std::log10(l.x), width = (1.0 + static_cast<double>(l.text.size())) * decades_per_char;
    spans.push_back(l.right_aligned ? Span{at - width, at, i} : Span{at, at + width, i});
  }
  std::sort(spans.begin(), spans.end(),
            [](const Span& a, const Span& b) { return a.lo < b.lo || (a.lo == b.lo && a.label < b.label); });
  std::vector<int> line(labels.size(), 0);
  std::vector<double> line_end;  // per text line: the right end of its last text
  for (const Span& s : spans) {
    std::size_t k = 0;
    while (k < line_end.size() && line_end[k] > s.lo) ++k;
    if (k == line_end.size()) line_end.push_back(s.hi);
    else line_end[k] = s.hi;
    line[s.label] = static_cast<int>(k);
  }
  return line;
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

std::string render_gnuplot_script(const fs::path& folder, const std::string& stem, const std::string& script,
                                  const std::string& what) {
  const fs::path gp = folder / (stem + ".gp");
  {
    std::ofstream out(gp);
    if (!out) throw std::runtime_error("cannot write " + what + " script '" + gp.string() + "'");
    out << script;
  }
  const std::string cmd = "cd " + quote(folder.string()) + " && gnuplot " + quote(gp.filename().string()) +
                          " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) return "gnuplot failed or is not installed; " + what + " data and script kept: " + gp.string();
  return {};
}

std::string write_plot(const fs::path& folder, const std::string& stem, const PlotSpec& spec) {
  const fs::path dat = folder / (stem + ".dat");
  const fs::path png = folder / (stem + ".png");
  {
    std::ofstream out(dat);
    if (!out) throw std::runtime_error("cannot write plot data '" + dat.string() + "'");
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
  }
  std::ostringstream g;
  g << gnuplot_png_header(png.filename().string(), spec.width_px, spec.height_px, spec.title);
  g << "set xlabel " << quote(spec.x_label) << "\nset ylabel " << quote(spec.y_label) << "\n";
  if (!spec.y2_label.empty()) g << "set y2label " << quote(spec.y2_label) << "\nset y2tics\nset ytics nomirror\n";
  constexpr std::size_t kKeyColumns = 4;  // key entries per row below the x label
  std::size_t key_entries = spec.shaded_x_bands.empty() || spec.shaded_band_title.empty() ? 0 : 1;
  for (const auto& ser : spec.series) key_entries += ser.title.empty() ? 0 : 1;
  g << "set grid\n" << gnuplot_key_below_label(key_entries, kKeyColumns) << "\n";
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
  const std::vector<int> lines = label_lines(spec);
  for (std::size_t i = 0; i < spec.labels.size(); ++i) {
    const PlotLabel& l = spec.labels[i];
    g << "set label " << i + 1 << " " << quote(l.text) << " at " << l.x << "," << l.y
      << (l.right_aligned ? " right offset -0.5," : " offset 0.5,") << 0.8 + kLabelLineHeightChars * lines[i]
      << " font 'Sans," << kLabelFontPt << "' noenhanced\n";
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
    if (!ser.color.empty()) g << " lc rgb " << quote(ser.color);
    if (ser.second_y_axis) g << " axes x1y2";
    g << " title " << quote(ser.title) << " noenhanced";
  }
  g << "\n";
  return render_gnuplot_script(folder, stem, g.str(), "plot");
}

}  // namespace vgdr::scenarios
