// The Table-4 map of `vgdr hopper-matrix` (regimes.png): one cell per (material row, wall angle x
// orifice column), each split into a left half, the paper's regime (Faqih et al. 2006, Table 4,
// from the material's paper_hopper_regimes), and a right half, vgdr's prediction (the cell's
// majority regime with its seed count such as "2/3"); a cell without a paper entry is the
// prediction alone. Regimes are categories with their own colours (Okabe-Ito, colour-blind safe)
// and a categorical legend. The layout, colours and script are pure functions (tested in
// tests/scenarios/hopper/regime_map_unit_test.cpp); write_regime_map renders them with gnuplot,
// keeping <stem>.dat and <stem>.gp beside <stem>.png like every figure (scenarios/report/plot.h).
#pragma once
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "particles/hopper/flow.h"

namespace vgdr::scenarios {

// What a half cell shows: a regime, or a prediction whose every run failed (ERR).
enum class MapCategory { mass_flow, funnel_flow, intermittent, no_flow, failed };
inline constexpr std::array<MapCategory, 5> kMapCategories{MapCategory::mass_flow, MapCategory::funnel_flow,
                                                           MapCategory::intermittent, MapCategory::no_flow,
                                                           MapCategory::failed};

// A category's code (drawn in the cell), legend text, fill colour and the text colour readable on
// it ("#RRGGBB").
struct MapCategoryStyle {
  const char* code;
  const char* legend;
  const char* fill_rgb;
  const char* text_rgb;
};

// The category of a regime; empty (every run of the cell failed): MapCategory::failed.
MapCategory map_category(std::optional<particles::hopper::HopperRegime> regime);
// The style of each category (Okabe-Ito: MF blue, FF bluish green, IF yellow, NF vermillion, ERR grey).
const MapCategoryStyle& map_category_style(MapCategory c);
// "#RRGGBB" as the integer gnuplot's `rgb variable` reads (0xRRGGBB); throws std::invalid_argument
// for other text.
int rgb_integer(const std::string& hex);

// One cell of the grid.
struct RegimeMapCell {
  std::optional<particles::hopper::HopperRegime> paper;      // empty: the paper has no entry
  std::optional<particles::hopper::HopperRegime> predicted;  // empty: every run failed (ERR)
  std::string seeds_text;  // the prediction's seed count ("2/3"); empty with one seed
};

// The grid: rows top to bottom, columns left to right, cells row-major (rows x columns of them).
struct RegimeMapInput {
  std::string title;
  std::string x_label;
  std::vector<std::string> row_labels;
  std::vector<std::string> column_labels;
  std::vector<RegimeMapCell> cells;
};

// Sizes of the figure. Lengths in cell units are fractions of a cell's width or height.
struct RegimeMapLayout {
  double cell_gap = 0.08;         // white space between neighbouring cells, cell units
  double half_gap = 0.03;         // white line between a cell's paper and prediction halves, cell units
  double code_raise = 0.12;       // a code above a seed count sits this far above the centre, cell heights
  double count_drop = 0.22;       // the seed count sits this far below the centre, cell heights
  int column_px = 96;             // width of a column, px
  int row_px = 80;                // height of a row, px
  int frame_width_px = 320;       // room for the row labels and the right margin, px
  int min_width_px = 1000;        // the title, the note and the legend's one row need this, px
  int frame_height_px = 260;      // room for the title, the note, the column labels and the legend, px
  int code_font_pt = 15;
  int count_font_pt = 10;
};

// A filled half (or whole) cell and its labels, in plot coordinates: column c spans x in [c, c + 1],
// row r (0 = top) spans y in [rows - 1 - r, rows - r].
struct MapBox {
  double x_lo = 0.0, x_hi = 0.0, y_lo = 0.0, y_hi = 0.0;
  MapCategory category = MapCategory::no_flow;
  bool paper = false;      // the paper's half; false: the prediction
  std::string count;       // the seed count drawn under the code (predictions with several seeds)
  double code_y = 0.0;     // where the code is drawn (x: the box centre)
  double count_y = 0.0;    // where the count is drawn
};

// The boxes of the map: per cell the paper's half then the prediction's (or the prediction alone).
// Precondition: cells.size() == rows x columns (else std::invalid_argument).
std::vector<MapBox> regime_map_boxes(const RegimeMapInput& in, const RegimeMapLayout& layout = {});

// The gnuplot data (index 0: boxes "x y x_lo x_hi y_lo y_hi rgb"; 1: codes "x y text rgb"; 2: seed
// counts) and script drawing `dat_name` into `png_name`, with a legend entry per category.
std::string regime_map_data(const std::vector<MapBox>& boxes);
std::string regime_map_script(const RegimeMapInput& in, const std::vector<MapBox>& boxes,
                              const RegimeMapLayout& layout, const std::string& png_name, const std::string& dat_name);

// Writes <stem>.dat and <stem>.gp into `folder` (which must exist) and renders <stem>.png. Returns an
// empty string on success, else a warning (gnuplot missing or failed; data and script kept).
std::string write_regime_map(const std::filesystem::path& folder, const std::string& stem, const RegimeMapInput& in,
                             const RegimeMapLayout& layout = {});

}  // namespace vgdr::scenarios
