#include "scenarios/hopper/regime_map.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "dsp/format.h"
#include "scenarios/report/plot.h"
#include "scenarios/report/results_dir.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
namespace ph = particles::hopper;

namespace {
// Okabe & Ito (2008) colour-blind-safe palette: blue, bluish green, yellow, vermillion, and grey for
// a failed cell; the text colour has the higher contrast on each fill.
constexpr std::array<MapCategoryStyle, 5> kStyles{{
    {"MF", "MF mass flow", "#0072B2", "#FFFFFF"},
    {"FF", "FF funnel flow", "#009E73", "#000000"},
    {"IF", "IF intermittent", "#F0E442", "#000000"},
    {"NF", "NF no flow", "#D55E00", "#FFFFFF"},
    {"ERR", "ERR every run failed", "#999999", "#000000"},
}};

MapBox make_box(double x_lo, double x_hi, double y_lo, double y_hi, MapCategory c, bool paper,
                const std::string& count, const RegimeMapLayout& l) {
  MapBox b{x_lo, x_hi, y_lo, y_hi, c, paper, count, 0.0, 0.0};
  const double mid = 0.5 * (y_lo + y_hi), h = y_hi - y_lo;
  b.code_y = count.empty() ? mid : mid + l.code_raise * h;
  b.count_y = mid - l.count_drop * h;
  return b;
}

// The box's centre x, its code, its text colour: one label row.
void label_row(std::ostream& out, const MapBox& b, const std::string& text, double y) {
  const MapCategoryStyle& s = map_category_style(b.category);
  out << 0.5 * (b.x_lo + b.x_hi) << ' ' << y << ' ' << gnuplot_quote(text) << ' ' << rgb_integer(s.text_rgb) << '\n';
}

// `set xtics (...)` / `set ytics (...)` at the cell centres.
void tic_labels(std::ostream& g, const char* axis, const std::vector<std::string>& labels, bool reversed) {
  g << "set " << axis << " (";
  const std::size_t n = labels.size();
  for (std::size_t i = 0; i < n; ++i)
    g << (i ? ", " : "") << gnuplot_quote(labels[i]) << ' ' << (reversed ? double(n - 1 - i) : double(i)) + 0.5;
  g << ") scale 0 noenhanced\n";
}
}  // namespace

MapCategory map_category(std::optional<ph::HopperRegime> regime) {
  if (!regime) return MapCategory::failed;
  switch (*regime) {
    case ph::HopperRegime::mass_flow: return MapCategory::mass_flow;
    case ph::HopperRegime::funnel_flow: return MapCategory::funnel_flow;
    case ph::HopperRegime::intermittent: return MapCategory::intermittent;
    case ph::HopperRegime::no_flow: return MapCategory::no_flow;
  }
  return MapCategory::failed;
}

const MapCategoryStyle& map_category_style(MapCategory c) { return kStyles[static_cast<std::size_t>(c)]; }

int rgb_integer(const std::string& hex) {
  const bool ok = hex.size() == 7 && hex[0] == '#' &&
                  hex.find_first_not_of("0123456789abcdefABCDEF", 1) == std::string::npos;
  if (!ok) throw std::invalid_argument("rgb_integer: \"" + hex + "\" is not a colour #RRGGBB");
  return std::stoi(hex.substr(1), nullptr, 16);
}

std::vector<MapBox> regime_map_boxes(const RegimeMapInput& in, const RegimeMapLayout& l) {
  const std::size_t rows = in.row_labels.size(), cols = in.column_labels.size();
  if (in.cells.size() != rows * cols)
    throw std::invalid_argument("regime_map_boxes: " + std::to_string(in.cells.size()) + " cells for " +
                                std::to_string(rows) + " rows x " + std::to_string(cols) + " columns");
  std::vector<MapBox> boxes;
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c) {
      const RegimeMapCell& cell = in.cells[r * cols + c];
      const double x0 = double(c) + 0.5 * l.cell_gap, x1 = double(c + 1) - 0.5 * l.cell_gap;
      const double y0 = double(rows - 1 - r) + 0.5 * l.cell_gap, y1 = double(rows - r) - 0.5 * l.cell_gap;
      const double mid = double(c) + 0.5;
      double pred_lo = x0;
      if (cell.paper) {
        boxes.push_back(make_box(x0, mid - 0.5 * l.half_gap, y0, y1, map_category(cell.paper), true, "", l));
        pred_lo = mid + 0.5 * l.half_gap;
      }
      boxes.push_back(make_box(pred_lo, x1, y0, y1, map_category(cell.predicted), false, cell.seeds_text, l));
    }
  return boxes;
}

std::string regime_map_data(const std::vector<MapBox>& boxes) {
  std::ostringstream out;
  out.precision(10);
  out << "# index 0: boxes: x y x_lo x_hi y_lo y_hi fill_rgb (paper's half left, vgdr's right)\n";
  for (const MapBox& b : boxes)
    out << 0.5 * (b.x_lo + b.x_hi) << ' ' << 0.5 * (b.y_lo + b.y_hi) << ' ' << b.x_lo << ' ' << b.x_hi << ' ' << b.y_lo
        << ' ' << b.y_hi << ' ' << rgb_integer(map_category_style(b.category).fill_rgb) << '\n';
  out << "\n\n# index 1: regime codes: x y text text_rgb\n";
  for (const MapBox& b : boxes) label_row(out, b, map_category_style(b.category).code, b.code_y);
  out << "\n\n# index 2: seed counts of the predictions: x y text text_rgb\n";
  for (const MapBox& b : boxes)
    if (!b.count.empty()) label_row(out, b, b.count, b.count_y);
  return out.str();
}

std::string regime_map_script(const RegimeMapInput& in, const std::vector<MapBox>& boxes, const RegimeMapLayout& l,
                              const std::string& png_name, const std::string& dat_name) {
  const std::size_t rows = in.row_labels.size(), cols = in.column_labels.size();
  std::ostringstream g;
  g << gnuplot_png_header(png_name, std::max(l.min_width_px, l.frame_width_px + l.column_px * static_cast<int>(cols)),
                          l.frame_height_px + l.row_px * static_cast<int>(rows), in.title);
  g << "set label 1 " << gnuplot_quote("left half: the paper (Faqih et al. 2006, Table 4); right half: vgdr (majority, "
                                       "seeds with it); whole cell: vgdr, no paper entry")
    << " at graph 0.5, graph 1 center offset 0,1 noenhanced font 'Sans,10'\nset title offset 0,1.5\n";
  g << "set xlabel " << gnuplot_quote(in.x_label) << " noenhanced\n";
  g << "set xrange [0:" << cols << "]\nset yrange [0:" << rows << "]\nunset border\nset tmargin 5\nset bmargin 6\n";
  tic_labels(g, "xtics", in.column_labels, false);
  tic_labels(g, "ytics", in.row_labels, true);
  g << "set key at screen 0.5, screen 0.01 center bottom horizontal maxrows 1 reverse Left width -4 noenhanced "
       "samplen 1.5 font 'Sans,11'\n";
  const std::string d = gnuplot_quote(dat_name);
  g << "plot " << d << " index 0 using 1:2:3:4:5:6:7 with boxxyerror fillstyle solid 1.0 noborder lc rgb variable notitle, \\\n"
    << "     " << d << " index 1 using 1:2:3:4 with labels tc rgb variable font 'Sans Bold," << l.code_font_pt
    << "' noenhanced notitle";
  bool counts = false;
  for (const MapBox& b : boxes) counts = counts || !b.count.empty();
  if (counts)
    g << ", \\\n     " << d << " index 2 using 1:2:3:4 with labels tc rgb variable font 'Sans," << l.count_font_pt
      << "' noenhanced notitle";
  for (MapCategory c : kMapCategories) {
    const MapCategoryStyle& s = map_category_style(c);
    g << ", \\\n     NaN with boxes fillstyle solid 1.0 noborder lc rgb " << gnuplot_quote(s.fill_rgb) << " title "
      << gnuplot_quote(s.legend);
  }
  g << "\n";
  return g.str();
}

std::string write_regime_map(const fs::path& folder, const std::string& stem, const RegimeMapInput& in,
                             const RegimeMapLayout& layout) {
  const std::vector<MapBox> boxes = regime_map_boxes(in, layout);
  const fs::path dat = folder / (stem + ".dat");
  write_staged_file(dat, [&](std::ostream& out) { out << regime_map_data(boxes); });
  return render_gnuplot_script(folder, stem, regime_map_script(in, boxes, layout, stem + ".png", dat.filename().string()),
                               "regime-map");
}

}  // namespace vgdr::scenarios
