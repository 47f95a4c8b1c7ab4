#include "scenarios/report/plot.h"

#include "dsp/format.h"

#include <cmath>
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
  int lab = 1;
  for (const auto& l : spec.labels) {
    g << "set label " << lab++ << " " << quote(l.text) << " at " << l.x << "," << l.y
      << (l.right_aligned ? " right offset -0.5,0.8" : " offset 0.5,0.8") << " font 'Sans,10' noenhanced\n";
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
