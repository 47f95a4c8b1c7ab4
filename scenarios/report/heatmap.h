// A gnuplot heat map of values on rectangular cells (e.g. pass bands over (low edge, high edge)),
// each cell drawn as a filled box coloured by its value, optionally annotated, with outlined
// marker rectangles. Like plot.h: <stem>.dat and <stem>.gp are kept beside <stem>.png.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vgdr::scenarios {

struct HeatmapCell {
  double x_lo = 0.0, x_hi = 0.0;  // cell extent on the x axis (> 0 on a log axis)
  double y_lo = 0.0, y_hi = 0.0;
  double value = 0.0;             // NaN: drawn grey; +-inf: clamped to the colour range
  std::string text;               // annotation (empty: the value formatted with value_format)
};

struct HeatmapMarker {
  double x_lo = 0.0, x_hi = 0.0, y_lo = 0.0, y_hi = 0.0;  // outlined rectangle
  std::string text;                                       // its key (legend) entry
  std::string color = "#e41a1c";
};

struct HeatmapSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::string value_label;  // colour-bar label
  bool log_x = true;
  bool log_y = true;
  std::vector<HeatmapCell> cells;
  std::vector<HeatmapMarker> markers;
  // Colour range; values outside are clamped. Absent: min..max of the finite values.
  std::optional<std::pair<double, double>> value_range;
  bool reverse_palette = false;  // true: low values bright (for "lower is better" metrics)
  std::vector<double> x_tics;  // tick positions (labelled with %g); empty: gnuplot's default
  std::vector<double> y_tics;
  // Tick labels for x_tics / y_tics (same length; empty: the positions with %g), shown verbatim.
  std::vector<std::string> x_tic_labels;
  std::vector<std::string> y_tic_labels;
  double x_tic_rotate_deg = 0.0;  // rotate the x tick labels (e.g. 45 for long labels)
  bool annotate = true;
  std::string value_format = "%.3g";  // printf format of annotations
  int width_px = 1100;
  int height_px = 800;
};

// The cells around log-spaced edge values (ascending, > 0), one per edge: bounded by the geometric
// midpoints between neighbours, the first and last extended by half a step (x 1.5 for a single edge).
std::vector<std::pair<double, double>> log_edge_cells(const std::vector<double>& edges);

// Writes <stem>.dat, <stem>.gp and renders <stem>.png in `folder` (which must exist). Returns an
// empty string on success, else a warning (gnuplot missing or failed); data and script are kept.
std::string write_heatmap(const std::filesystem::path& folder, const std::string& stem, const HeatmapSpec& spec);

}  // namespace vgdr::scenarios
