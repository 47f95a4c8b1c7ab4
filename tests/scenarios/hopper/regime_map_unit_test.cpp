// The pure parts of hopper-matrix's Table-4 map and paper comparison: the categories' codes and
// colours, the cell layout (paper half, prediction half), the gnuplot data and script, the agreement
// counts, and the schema of a preset's paper_hopper_regimes (codes, cell coordinates, messages).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "scenarios/hopper/hopper_cells.h"
#include "scenarios/hopper/regime_map.h"
#include "scenarios/schema/bed_schema.h"
#include "scenarios/schema/scenario.h"

namespace vgdr::scenarios {
namespace {
namespace ph = particles::hopper;
using R = ph::HopperRegime;

// The Okabe-Ito palette (Okabe & Ito 2008), the colour-blind-safe set the map draws from.
const std::set<std::string> kOkabeIto{"#E69F00", "#56B4E9", "#009E73", "#F0E442", "#0072B2",
                                      "#D55E00", "#CC79A7", "#000000", "#999999"};

// WCAG relative luminance of "#RRGGBB" and the contrast ratio of two colours.
double luminance(const std::string& hex) {
  const int v = rgb_integer(hex);
  auto lin = [](int c8) {
    const double c = c8 / 255.0;
    return c <= 0.03928 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  return 0.2126 * lin((v >> 16) & 0xff) + 0.7152 * lin((v >> 8) & 0xff) + 0.0722 * lin(v & 0xff);
}
double contrast(const std::string& a, const std::string& b) {
  const double la = luminance(a), lb = luminance(b);
  return (std::max(la, lb) + 0.05) / (std::min(la, lb) + 0.05);
}

TEST(RegimeMap, EachRegimeHasItsCodeAndItsOwnColourBlindSafeColour) {
  EXPECT_EQ(map_category(R::mass_flow), MapCategory::mass_flow);
  EXPECT_EQ(map_category(R::funnel_flow), MapCategory::funnel_flow);
  EXPECT_EQ(map_category(R::intermittent), MapCategory::intermittent);
  EXPECT_EQ(map_category(R::no_flow), MapCategory::no_flow);
  EXPECT_EQ(map_category(std::nullopt), MapCategory::failed);
  for (R r : {R::mass_flow, R::funnel_flow, R::intermittent, R::no_flow})
    EXPECT_STREQ(map_category_style(map_category(r)).code, ph::regime_code(r));
  EXPECT_STREQ(map_category_style(MapCategory::failed).code, "ERR");
  std::set<std::string> fills;
  for (MapCategory c : kMapCategories) {
    const MapCategoryStyle& s = map_category_style(c);
    fills.insert(s.fill_rgb);
    EXPECT_TRUE(kOkabeIto.count(s.fill_rgb)) << s.fill_rgb;
    // The code is readable on its fill: WCAG's 3:1 for large text.
    EXPECT_GE(contrast(s.fill_rgb, s.text_rgb), 3.0) << s.code;
  }
  EXPECT_EQ(fills.size(), kMapCategories.size());
  EXPECT_EQ(rgb_integer("#0072B2"), 0x0072B2);
  EXPECT_THROW(rgb_integer("blue"), std::invalid_argument);
  EXPECT_THROW(rgb_integer("#12345G"), std::invalid_argument);
}

RegimeMapInput two_by_two() {
  RegimeMapInput in;
  in.title = "t";
  in.row_labels = {"powder_a", "beads"};
  in.column_labels = {"75°/0.5", "75°/1"};
  in.cells = {{R::funnel_flow, R::no_flow, "2/3"}, {R::mass_flow, std::nullopt, ""},
              {std::nullopt, R::mass_flow, "3/3"}, {std::nullopt, R::funnel_flow, ""}};
  return in;
}

TEST(RegimeMap, ACellIsSplitIntoThePapersHalfAndThePredictionOrIsThePredictionAlone) {
  const RegimeMapLayout l;
  const std::vector<MapBox> b = regime_map_boxes(two_by_two(), l);
  ASSERT_EQ(b.size(), 6u);  // 2 + 2 halves in the top row, 1 + 1 whole cells below
  // Top row (row 0) spans y in [1, 2]; its first cell: paper FF left, vgdr NF right with "2/3".
  EXPECT_TRUE(b[0].paper);
  EXPECT_EQ(b[0].category, MapCategory::funnel_flow);
  EXPECT_DOUBLE_EQ(b[0].x_lo, 0.5 * l.cell_gap);
  EXPECT_DOUBLE_EQ(b[0].x_hi, 0.5 - 0.5 * l.half_gap);
  EXPECT_DOUBLE_EQ(b[0].y_lo, 1.0 + 0.5 * l.cell_gap);
  EXPECT_DOUBLE_EQ(b[0].y_hi, 2.0 - 0.5 * l.cell_gap);
  EXPECT_DOUBLE_EQ(b[0].code_y, 1.5);  // no count: the code at the centre
  EXPECT_FALSE(b[1].paper);
  EXPECT_EQ(b[1].category, MapCategory::no_flow);
  EXPECT_DOUBLE_EQ(b[1].x_lo, 0.5 + 0.5 * l.half_gap);
  EXPECT_DOUBLE_EQ(b[1].x_hi, 1.0 - 0.5 * l.cell_gap);
  EXPECT_EQ(b[1].count, "2/3");
  const double h = 1.0 - l.cell_gap;
  EXPECT_DOUBLE_EQ(b[1].code_y, 1.5 + l.code_raise * h);
  EXPECT_DOUBLE_EQ(b[1].count_y, 1.5 - l.count_drop * h);
  // Every run failed: ERR on the prediction's side.
  EXPECT_EQ(b[3].category, MapCategory::failed);
  EXPECT_DOUBLE_EQ(b[3].x_lo, 1.5 + 0.5 * l.half_gap);
  // No paper entry: one box over the whole cell, bottom row y in [0, 1].
  EXPECT_FALSE(b[4].paper);
  EXPECT_DOUBLE_EQ(b[4].x_lo, 0.5 * l.cell_gap);
  EXPECT_DOUBLE_EQ(b[4].x_hi, 1.0 - 0.5 * l.cell_gap);
  EXPECT_DOUBLE_EQ(b[4].y_lo, 0.5 * l.cell_gap);
  EXPECT_EQ(b[5].category, MapCategory::funnel_flow);
  RegimeMapInput bad = two_by_two();
  bad.cells.pop_back();
  EXPECT_THROW(regime_map_boxes(bad, l), std::invalid_argument);
}

TEST(RegimeMap, DataAndScriptCarryTheColoursCodesCountsAndACategoricalLegend) {
  const RegimeMapInput in = two_by_two();
  const std::vector<MapBox> b = regime_map_boxes(in);
  const std::string dat = regime_map_data(b);
  EXPECT_NE(dat.find(" " + std::to_string(rgb_integer(map_category_style(MapCategory::funnel_flow).fill_rgb)) + "\n"),
            std::string::npos) << dat;
  EXPECT_NE(dat.find("\"ERR\""), std::string::npos) << dat;
  EXPECT_NE(dat.find("\"2/3\""), std::string::npos) << dat;
  EXPECT_NE(dat.find("\"3/3\""), std::string::npos) << dat;
  const std::string gp = regime_map_script(in, b, RegimeMapLayout{}, "regimes.png", "regimes.dat");
  for (MapCategory c : kMapCategories) {
    const MapCategoryStyle& s = map_category_style(c);
    EXPECT_NE(gp.find("lc rgb \"" + std::string(s.fill_rgb) + "\" title \"" + s.legend + "\""), std::string::npos)
        << s.legend << "\n" << gp;
  }
  EXPECT_NE(gp.find("\"powder_a\" 1.5"), std::string::npos) << gp;  // the first row is drawn at the top
  EXPECT_NE(gp.find("\"75°/1\" 1.5"), std::string::npos) << gp;
  EXPECT_NE(gp.find("index 2"), std::string::npos) << gp;
  EXPECT_EQ(gp.find("cbrange"), std::string::npos) << "no continuous colour bar";
  // One seed: no counts, no third data set.
  RegimeMapInput one = in;
  for (RegimeMapCell& c : one.cells) c.seeds_text.clear();
  const std::vector<MapBox> b1 = regime_map_boxes(one);
  EXPECT_EQ(regime_map_script(one, b1, RegimeMapLayout{}, "r.png", "r.dat").find("index 2"), std::string::npos);
}

TEST(HopperAgreement, CountsSameRegimeAndFlowVersusNoFlowOverTheCellsWithAPaperEntry) {
  EXPECT_TRUE(hopper_flows(R::mass_flow));
  EXPECT_TRUE(hopper_flows(R::funnel_flow));
  EXPECT_TRUE(hopper_flows(R::intermittent));
  EXPECT_FALSE(hopper_flows(R::no_flow));
  const HopperAgreement a = count_agreement({{R::funnel_flow, R::funnel_flow},   // same regime, same flow
                                             {R::mass_flow, R::funnel_flow},     // both flow
                                             {R::no_flow, R::funnel_flow},       // neither
                                             {R::intermittent, R::no_flow},      // neither
                                             {R::no_flow, R::no_flow},           // both
                                             {std::nullopt, R::no_flow},         // no paper entry: skipped
                                             {R::no_flow, std::nullopt}});       // every run failed
  EXPECT_EQ(a.paper_cells, 6);
  EXPECT_EQ(a.compared, 5);
  EXPECT_EQ(a.same_regime, 2);
  EXPECT_EQ(a.same_flow, 3);
  const HopperAgreement none = count_agreement({});
  EXPECT_EQ(none.paper_cells + none.compared + none.same_regime + none.same_flow, 0);
}

TEST(HopperAgreement, TheMapsSeedCountIsTheMajoritysCountOverTheSeeds) {
  std::vector<HopperSeedRun> runs{{true, R::no_flow, 0.0, 0.0}, {true, R::funnel_flow, 0.9, 0.01},
                                  {true, R::no_flow, 0.0, 0.0}};
  EXPECT_EQ(hopper_majority_count_text(summarize_hopper_cell(runs)), "2/3");
  EXPECT_EQ(hopper_majority_count_text(summarize_hopper_cell({runs[0]})), "");
  EXPECT_EQ(hopper_majority_count_text(summarize_hopper_cell({{false, R::no_flow, 0, 0}, {false, R::no_flow, 0, 0}})), "");
}

// Binds the [material] table of `text` (named "preset.toml" in messages).
MaterialSpec bind_text(const std::string& text) {
  const toml::value root = parse_toml_text(text, "preset.toml");
  MaterialSpec m;
  TableReader reader(root, "preset.toml", "");
  bind_material(reader.table("material"), m);
  return m;
}

std::string with_cells(const std::string& cells) { return "[material]\nname = \"p\"\npaper_hopper_regimes = [\n" + cells + "]\n"; }

// The message of the ScenarioError that binding `text` throws ("" if none).
std::string bind_error(const std::string& text) {
  try {
    bind_text(text);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(PaperHopperRegimes, APresetListsItsCellsAndTheGridFindsThem) {
  const MaterialSpec m = bind_text(with_cells("{ wall_angle_deg = 35, orifice_in = 0.5, regime = \"FF\" },\n"
                                              "{ wall_angle_deg = 75, orifice_in = 0.75, regime = \"MF\" }\n"));
  ASSERT_EQ(m.paper_hopper_regimes.size(), 2u);
  EXPECT_EQ(paper_regime_at(m.paper_hopper_regimes, 35.0, 0.5), R::funnel_flow);
  EXPECT_EQ(paper_regime_at(m.paper_hopper_regimes, 75.0, 0.75), R::mass_flow);
  EXPECT_EQ(paper_regime_at(m.paper_hopper_regimes, 75.0, 0.5), std::nullopt);
  EXPECT_TRUE(bind_text("[material]\nname = \"q\"\n").paper_hopper_regimes.empty());
  EXPECT_EQ(hopper_regime_from_code("IF"), R::intermittent);
  EXPECT_EQ(hopper_regime_from_code("if"), std::nullopt);
}

TEST(PaperHopperRegimes, TheFourPaperPowdersCarryTheSevenCellsOfTable4AndGlassBeadsNone) {
  // The cells of Table 4 (docs/hopper.md): 35..75 deg at 0.5 in., 75 deg at 0.75 and 1.0 in.
  const std::vector<std::pair<double, double>> table4{{35, 0.5}, {45, 0.5}, {55, 0.5}, {65, 0.5},
                                                      {75, 0.5}, {75, 0.75}, {75, 1.0}};
  for (const char* name : {"fast_flo_lactose", "avicel_ph102", "avicel_ph101", "regular_lactose"}) {
    const MaterialSpec m = load_material_preset(name);
    EXPECT_EQ(m.paper_hopper_regimes.size(), table4.size()) << name;
    for (const auto& [a, o] : table4) EXPECT_TRUE(paper_regime_at(m.paper_hopper_regimes, a, o)) << name << " " << a;
  }
  EXPECT_TRUE(load_material_preset("glass_beads").paper_hopper_regimes.empty());
}

TEST(PaperHopperRegimes, TheScenarioValuesCarryTheListAsTomlThatReadsBackToTheSameCells) {
  const Scenario s = read_scenario(default_scenario_file());  // Avicel PH101's preset
  ASSERT_FALSE(s.material.paper_hopper_regimes.empty());
  const std::string values = scenario_values_text(s);
  const std::string key = "material.paper_hopper_regimes = ";
  const std::size_t at = values.find(key);
  ASSERT_NE(at, std::string::npos) << values;
  const std::string list = values.substr(at + key.size(), values.find('\n', at) - at - key.size());
  EXPECT_EQ(list, paper_hopper_regimes_toml(s.material.paper_hopper_regimes));
  const MaterialSpec back = bind_text("[material]\npaper_hopper_regimes = " + list + "\n");
  ASSERT_EQ(back.paper_hopper_regimes.size(), s.material.paper_hopper_regimes.size());
  for (const PaperHopperRegime& c : s.material.paper_hopper_regimes)
    EXPECT_EQ(paper_regime_at(back.paper_hopper_regimes, c.wall_angle_deg, c.orifice_in), c.regime);
  EXPECT_EQ(paper_hopper_regimes_toml({}), "[]");
  EXPECT_EQ(values.find("paper_hopper_regimes["), std::string::npos) << "no per-element keys";
}

TEST(PaperHopperRegimes, ABadCodeOrCellIsAnErrorNamingFileKeyValueAndTheAllowedSet) {
  const std::string ok = "{ wall_angle_deg = 35, orifice_in = 0.5, regime = \"FF\" },\n";
  std::string e = bind_error(with_cells(ok + "{ wall_angle_deg = 45, orifice_in = 0.5, regime = \"XF\" }\n"));
  EXPECT_NE(e.find("preset.toml:5: key 'material.paper_hopper_regimes[1].regime'"), std::string::npos) << e;
  EXPECT_NE(e.find("value \"XF\" is not one of \"MF\", \"FF\", \"IF\", \"NF\""), std::string::npos) << e;
  e = bind_error(with_cells("{ wall_angle_deg = 95, orifice_in = 0.5, regime = \"NF\" }\n"));
  EXPECT_NE(e.find("key 'material.paper_hopper_regimes[0].wall_angle_deg'"), std::string::npos) << e;
  EXPECT_NE(e.find("95"), std::string::npos) << e;
  EXPECT_NE(e.find("[15, 85]"), std::string::npos) << e;
  e = bind_error(with_cells("{ wall_angle_deg = 45, orifice_in = -1, regime = \"NF\" }\n"));
  EXPECT_NE(e.find("paper_hopper_regimes[0].orifice_in'"), std::string::npos) << e;
  EXPECT_NE(e.find("(0, inf)"), std::string::npos) << e;
  e = bind_error(with_cells("{ wall_angle_deg = 45, regime = \"NF\" }\n"));
  EXPECT_NE(e.find("preset.toml:3: key 'material.paper_hopper_regimes': element 0 has no key 'orifice_in'"),
            std::string::npos) << e;
  e = bind_error(with_cells(ok + ok));
  EXPECT_NE(e.find("element 1 repeats the cell of element 0 (wall_angle_deg = 35, orifice_in = 0.5)"),
            std::string::npos) << e;
  e = bind_error(with_cells(ok + "{ wall_angle_deg = 45, orifice_in = 0.5, regime = \"NF\", seeds = 3 }\n"));
  EXPECT_NE(e.find("paper_hopper_regimes[1].seeds'"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  e = bind_error("[material]\npaper_hopper_regimes = [35, 45]\n");
  EXPECT_NE(e.find("key 'material.paper_hopper_regimes': element 0: expected a table"), std::string::npos) << e;
  e = bind_error("[material]\npaper_hopper_regimes = \"FF\"\n");
  EXPECT_NE(e.find("expected a list of tables"), std::string::npos) << e;
}

}  // namespace
}  // namespace vgdr::scenarios
