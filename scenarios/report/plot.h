// A small writer of gnuplot data + script that renders PNG plots (pngcairo terminal), and the gnuplot
// runner every figure goes through (plots here, heat maps in heatmap.h). The data file and the script
// are kept beside the PNG so a user can restyle a figure.
#pragma once
#include <filesystem>
#include <optional>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace vgdr::scenarios {

struct PlotSeries {
  std::string title;
  std::vector<double> x;
  std::vector<double> y;
  std::string style = "lines";  // gnuplot style: "lines", "points", "linespoints", "impulses"
  std::string color;            // e.g. "#1f77b4"; empty: gnuplot's default cycle
  double line_width = 1.5;
  bool second_y_axis = false;   // plot against y2 (right axis)
  // Optional symmetric error bars (same length as y) drawn with "yerrorlines".
  std::vector<double> y_error;
  int dash_type = 1;            // gnuplot dashtype: 1 solid, 2 dashed, 3 dotted, ...
};

// A text at a point of the plot (e.g. a peak's annotation); write_plot places it (place_labels_log_x).
struct PlotLabel {
  double x = 0.0;
  double y = 0.0;
  std::string text;
};

// Where a label's text goes: beside its point to the right, or ending at it (right_aligned), on text
// line `line` (0: the usual one just above the point, k: k lines higher).
struct LabelPlacement {
  bool right_aligned = false;
  int line = 0;
};

// The scales of a log-x plot that placing its labels needs: the x axis's high end, the decades of x
// one character of label text spans, and, for a log-y axis, the decades of y one text line spans (0:
// the labels' heights are not compared, as if all were at one height: conservative).
struct LabelScales {
  double x_hi = 1.0;
  double x_decades_per_char = 0.0;
  double y_decades_per_line = 0.0;
};

// The placement of each label on a log-x plot: its text runs to the right of its point unless it would
// then end past x_hi (then it ends at the point); taken in order of the texts' left ends, each goes on
// the lowest text line on which it keeps at least one line's height from every text placed before that
// it overlaps horizontally. A text spans one character's gap plus one character per byte of its text;
// line k is k x kLabelLineSpacing lines above line 0. Labels with x <= 0 or a non-finite x, or y <= 0
// where heights are compared, get the default placement and are not avoided.
// Precondition: x_decades_per_char > 0, y_decades_per_line >= 0.
inline constexpr double kLabelLineSpacing = 1.2;
std::vector<LabelPlacement> place_labels_log_x(const std::vector<PlotLabel>& labels, const LabelScales& scales);

struct PlotSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::string y2_label;
  bool log_x = false;
  bool log_y = false;
  std::optional<std::pair<double, double>> x_range;  // a log axis with a range gets log_axis_ticks
  std::optional<std::pair<double, double>> y_range;
  std::vector<std::pair<double, double>> shaded_x_bands;  // e.g. the pass band [f_lo, f_hi]
  std::string shaded_band_title;                          // legend text for the shaded band
  std::vector<PlotLabel> labels;                          // e.g. peak annotations
  std::vector<PlotSeries> series;
  int width_px = 1200;
  int height_px = 700;
};

// A gnuplot string literal: "text" with quotes and backslashes escaped.
std::string gnuplot_quote(const std::string& text);

// The first lines of every PNG script: the pngcairo terminal of width_px x height_px, the output file
// png_name (relative to the script's folder) and the title (not enhanced).
std::string gnuplot_png_header(const std::string& png_name, int width_px, int height_px, const std::string& title);

// The key below the x label, `columns` entries per row, with the bottom margin grown by one text line per
// key row so that the two never overlap (gnuplot's own "outside bottom" key does, from two rows): the
// lines "set bmargin N" and "set key at screen 0.5, screen 0.01 center bottom horizontal maxcols C",
// the second without its line end (for options the caller appends). Precondition: columns > 0.
std::string gnuplot_key_below_label(std::size_t entries, std::size_t columns);

// How many key columns gnuplot fits across a PNG width_px wide in the header's Sans 12: its column is
// about kKeyCharWidth_px per character of the longest title plus kKeySampleChars for the line sample and
// the gaps (measured on rendered keys: a 34-character title gives 2 columns at 1200 px). At least 1, at
// most max_columns. With more columns assumed than gnuplot draws, the key's rows outgrow the bottom
// margin and cover the x axis.
inline constexpr double kKeyCharWidth_px = 10.0;
inline constexpr std::size_t kKeySampleChars = 8;
std::size_t key_columns_that_fit(int width_px, std::size_t longest_title_chars, std::size_t max_columns);

// The one place that runs gnuplot: writes `script` as <stem>.gp in `folder` and runs gnuplot on it in
// that folder. `what` names the figure in the messages ("plot", "heat-map"). Returns an empty string on
// success, else a warning (gnuplot missing or failed; the data and script are kept). Throws
// std::runtime_error when the script cannot be written.
std::string render_gnuplot_script(const std::filesystem::path& folder, const std::string& stem,
                                  const std::string& script, const std::string& what);

// Readable ticks of a logarithmic axis over [lo, hi]: the values 1, 2, 5 x 10^k inside the range (1..9 x
// 10^k when that gives fewer than three), for a range of at most `max_decades` decades. Empty when
// 0 < lo < hi does not hold or the range is wider (gnuplot's ticks at the powers of ten are then kept).
inline constexpr double kMaxDecadesOfLogTicks = 3.0;
std::vector<double> log_axis_ticks(double lo, double hi, double max_decades = kMaxDecadesOfLogTicks);

// Writes <stem>.dat, <stem>.gp and renders <stem>.png in `folder`. Returns an empty string on
// success, else a warning (gnuplot missing or failed) — the data and script are written anyway.
std::string write_plot(const std::filesystem::path& folder, const std::string& stem, const PlotSpec& spec);

}  // namespace vgdr::scenarios
