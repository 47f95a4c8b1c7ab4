#include "scenarios/report/heatmap.h"
#include "scenarios/report/plot.h"
#include "scenarios/report/results_dir.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace vgdr::scenarios {
namespace fs = std::filesystem;

namespace {
std::string quote(const std::string& s) { return gnuplot_quote(s); }

std::string format_value(const std::string& format, double v) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, format.c_str(), v);
  return buf;
}

double centre(double lo, double hi, bool log_axis) { return log_axis ? std::sqrt(lo * hi) : 0.5 * (lo + hi); }

// Viridis stops (matplotlib), used for the palette and for choosing a readable text colour.
constexpr const char* kViridis = "0 '#440154', 0.25 '#3b528b', 0.5 '#21918c', 0.75 '#5ec962', 1 '#fde725'";

// The extent of the cells on both axes and the colour range: spec.value_range or min..max of the
// finite values (0..1 when there is none), widened when it is a single value.
struct HeatmapRanges {
  double vmin, vmax, xmin, xmax, ymin, ymax;
};
HeatmapRanges heatmap_ranges(const HeatmapSpec& spec) {
  double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin;
  double xmin = vmin, xmax = -vmin, ymin = vmin, ymax = -vmin;
  for (const HeatmapCell& c : spec.cells) {
    if (std::isfinite(c.value)) {
      vmin = std::min(vmin, c.value);
      vmax = std::max(vmax, c.value);
    }
    xmin = std::min(xmin, c.x_lo);
    xmax = std::max(xmax, c.x_hi);
    ymin = std::min(ymin, c.y_lo);
    ymax = std::max(ymax, c.y_hi);
  }
  if (spec.value_range) std::tie(vmin, vmax) = *spec.value_range;
  if (!(vmin <= vmax)) vmin = 0.0, vmax = 1.0;  // no finite value
  if (vmin == vmax) {
    const double pad = vmin == 0.0 ? 0.5 : 0.1 * std::abs(vmin);
    vmin -= pad;
    vmax += pad;
  }
  return {vmin, vmax, xmin, xmax, ymin, ymax};
}

// <stem>.dat: the coloured cells (index 0), the cells without a value (index 1), the annotations (2).
void write_heatmap_data(std::ostream& out, const HeatmapSpec& spec, double vmin, double vmax) {
  out.precision(10);
  out << "# index 0: coloured cells: x y x_lo x_hi y_lo y_hi value(clamped to the colour range)\n";
  for (const HeatmapCell& c : spec.cells) {
    if (std::isnan(c.value)) continue;
    const double v = std::clamp(c.value, vmin, vmax);
    out << centre(c.x_lo, c.x_hi, spec.log_x) << ' ' << centre(c.y_lo, c.y_hi, spec.log_y) << ' ' << c.x_lo << ' '
        << c.x_hi << ' ' << c.y_lo << ' ' << c.y_hi << ' ' << v << '\n';
  }
  out << "\n\n# index 1: cells without a value (NaN)\n";
  bool any_nan = false;
  for (const HeatmapCell& c : spec.cells) {
    if (!std::isnan(c.value)) continue;
    any_nan = true;
    out << centre(c.x_lo, c.x_hi, spec.log_x) << ' ' << centre(c.y_lo, c.y_hi, spec.log_y) << ' ' << c.x_lo << ' '
        << c.x_hi << ' ' << c.y_lo << ' ' << c.y_hi << '\n';
  }
  if (!any_nan) out << "NaN NaN NaN NaN NaN NaN\n";  // keep the index non-empty
  out << "\n\n# index 2: annotations: x y text rgb\n";
  for (const HeatmapCell& c : spec.cells) {
    std::string text = c.text.empty() ? format_value(spec.value_format, c.value) : c.text;
    std::replace(text.begin(), text.end(), '"', '\'');
    double t = std::isnan(c.value) ? 1.0 : (std::clamp(c.value, vmin, vmax) - vmin) / (vmax - vmin);
    if (spec.reverse_palette) t = 1.0 - t;
    const int rgb = t < 0.45 ? 0xffffff : 0x000000;  // white on dark viridis, black on bright
    out << centre(c.x_lo, c.x_hi, spec.log_x) << ' ' << centre(c.y_lo, c.y_hi, spec.log_y) << ' ' << quote(text)
        << ' ' << rgb << '\n';
  }
}

// The gnuplot script of the heat map, drawing <dat_name> into <png_name>.
std::string heatmap_script(const HeatmapSpec& spec, const HeatmapRanges& r, const std::string& png_name,
                           const std::string& dat_name) {
  std::ostringstream g;
  g << gnuplot_png_header(png_name, spec.width_px, spec.height_px, spec.title);
  g << "set xlabel " << quote(spec.x_label) << " noenhanced\nset ylabel " << quote(spec.y_label) << " noenhanced\n";
  g << "set cblabel " << quote(spec.value_label) << " noenhanced\n";
  if (spec.log_x) g << "set logscale x\n";
  if (spec.log_y) g << "set logscale y\n";
  g << "set xrange [" << r.xmin << ":" << r.xmax << "]\nset yrange [" << r.ymin << ":" << r.ymax << "]\n";
  g << "set cbrange [" << r.vmin << ":" << r.vmax << "]\n";
  g << "set palette defined (" << kViridis << ")" << (spec.reverse_palette ? " negative" : "") << "\n";
  g << "set style textbox opaque fillcolor rgb 'white' noborder\n";
  // The key: one entry per outlined rectangle with a text, two per row, below the x label.
  std::size_t key_entries = 0;
  for (const HeatmapMarker& m : spec.markers) key_entries += m.text.empty() ? 0 : 1;
  g << "set tics front\n" << gnuplot_key_below_label(key_entries, 2) << " noenhanced\n";
  auto tics = [&g](const char* axis, const std::vector<double>& at, const std::vector<std::string>& labels) {
    if (at.empty()) return;
    g << "set " << axis << " (";
    for (std::size_t i = 0; i < at.size(); ++i) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.3g", at[i]);
      g << (i ? ", " : "") << quote(i < labels.size() ? labels[i] : std::string(buf)) << " " << at[i];
    }
    g << ")\n";
    if (!labels.empty()) g << "set " << axis << " noenhanced\n";
  };
  tics("xtics", spec.x_tics, spec.x_tic_labels);
  if (spec.x_tic_rotate_deg != 0.0) g << "set xtics rotate by " << spec.x_tic_rotate_deg << " right\n";
  tics("ytics", spec.y_tics, spec.y_tic_labels);
  int obj = 1;
  for (const HeatmapMarker& m : spec.markers)
    g << "set object " << obj++ << " rect from " << m.x_lo << "," << m.y_lo << " to " << m.x_hi << "," << m.y_hi
      << " front fillstyle empty border lc rgb " << quote(m.color) << " lw 3\n";
  const std::string d = quote(dat_name);
  g << "plot " << d << " index 0 using 1:2:3:4:5:6:7 with boxxyerror fillstyle solid 1.0 noborder fc palette notitle, \\\n"
    << "     " << d << " index 1 using 1:2:3:4:5:6 with boxxyerror fillstyle pattern 4 fc rgb '#999999' notitle";
  if (spec.annotate)
    g << ", \\\n     " << d << " index 2 using 1:2:3:4 with labels tc rgb variable font 'Sans,9' noenhanced notitle";
  for (const HeatmapMarker& m : spec.markers)  // key entries for the outlined rectangles
    if (!m.text.empty())
      g << ", \\\n     NaN with boxes fillstyle empty lc rgb " << quote(m.color) << " lw 3 title " << quote(m.text);
  g << "\n";
  return g.str();
}

}  // namespace

std::string write_heatmap(const fs::path& folder, const std::string& stem, const HeatmapSpec& spec) {
  const fs::path dat = folder / (stem + ".dat");
  const fs::path png = folder / (stem + ".png");
  const HeatmapRanges r = heatmap_ranges(spec);
  write_staged_file(dat, [&](std::ostream& out) { write_heatmap_data(out, spec, r.vmin, r.vmax); });
  return render_gnuplot_script(folder, stem, heatmap_script(spec, r, png.filename().string(), dat.filename().string()),
                               "heat-map");
}

std::vector<std::pair<double, double>> log_edge_cells(const std::vector<double>& edges) {
  std::vector<std::pair<double, double>> cells(edges.size());
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const double prev = i > 0 ? std::sqrt(edges[i - 1] * edges[i]) : 0.0;
    const double next = i + 1 < edges.size() ? std::sqrt(edges[i] * edges[i + 1]) : 0.0;
    double lo = prev, hi = next;
    if (i == 0) lo = edges.size() > 1 ? edges[0] * edges[0] / next : edges[0] / 1.5;
    if (i + 1 == edges.size()) hi = edges.size() > 1 ? edges[i] * edges[i] / prev : edges[i] * 1.5;
    cells[i] = {lo, hi};
  }
  return cells;
}

}  // namespace vgdr::scenarios
