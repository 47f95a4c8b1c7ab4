// `vgdr hopper-matrix` end to end on a tiny hopper (the small test vessel, 250 grains, 1 s): the
// Table-4 map (regimes.png with its .dat/.gp), the paper column and agreement counts of cells.csv and
// regimes.md from the presets' paper_hopper_regimes; with --material-file a calibrated material (as
// `vgdr calibrate` writes it) runs with its K and the K*d inch rule, stated in regimes.md, and compares
// with the paper only when its file lists paper regimes; a missing or malformed material file is an
// error naming it, before any run.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "dsp/format.h"
#include "scenarios/schema/hopper_schema.h"
#include "scenarios/schema/paper_hopper.h"
#include "scenarios/schema/scenario.h"
#include "scenarios/schema/scenario_overrides.h"
#include "scenarios/studies/calibration_output.h"
#include "tests/scenarios/cli_test_util.h"
#include "tests/scenarios/hopper/tiny_hopper.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;
namespace sc = vgdr::scenarios;


// cells.csv as rows of named fields (no field of these tests holds a comma inside quotes but "label").
std::vector<std::map<std::string, std::string>> read_cells(const fs::path& file) {
  std::istringstream in(read_text(file));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream h(line); std::getline(h, line, ',');) names.push_back(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::string f;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) fields.push_back(std::exchange(f, {}));
      else f += c;
    }
    fields.push_back(f);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < names.size() && i < fields.size(); ++i) row[names[i]] = fields[i];
    rows.push_back(row);
  }
  return rows;
}

// Whether `row`'s agreement columns follow from its majority and paper regimes.
void expect_consistent_agreement(const std::map<std::string, std::string>& row) {
  const std::string paper = row.at("paper_regime"), pred = row.at("majority_regime");
  if (paper.empty() || pred == "ERR") {
    EXPECT_EQ(row.at("same_regime_as_paper"), "");
    EXPECT_EQ(row.at("same_flow_as_paper"), "");
    return;
  }
  EXPECT_EQ(row.at("same_regime_as_paper"), paper == pred ? "1" : "0");
  EXPECT_EQ(row.at("same_flow_as_paper"), (paper == "NF") == (pred == "NF") ? "1" : "0");
}

TEST(HopperMapCli, TheMapShowsThePaperBesideThePredictionAndTheTablesCountTheAgreement) {
  TempDir tmp;
  const fs::path out = tmp / "m";
  // Avicel PH101 has paper entries at 75 deg / 0.5 and 1.0 in. (Table 4); glass beads have none.
  const auto r = run_vgdr("hopper-matrix --materials avicel_ph101,glass_beads --angles 75 --orifices-in 0.5,1.0 "
                          "--scenario " + tiny_hopper(tmp).string() + " --jobs 2 --quiet --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = read_cells(out / "cells.csv");
  ASSERT_EQ(rows.size(), 4u);
  const sc::MaterialSpec ph101 = sc::load_material_preset("avicel_ph101");
  int same_regime = 0, same_flow = 0;
  for (const auto& row : rows) {
    expect_consistent_agreement(row);
    if (row.at("material") == "glass_beads") {
      EXPECT_EQ(row.at("paper_regime"), "");
      continue;
    }
    const auto paper = sc::paper_regime_at(ph101.paper_hopper_regimes, 75.0, std::stod(row.at("orifice_in")));
    ASSERT_TRUE(paper);
    EXPECT_EQ(row.at("paper_regime"), particles::hopper::regime_code(*paper));
    same_regime += row.at("same_regime_as_paper") == "1";
    same_flow += row.at("same_flow_as_paper") == "1";
  }
  const std::string md = read_text(out / "regimes.md");
  EXPECT_NE(md.find("## Against the paper"), std::string::npos) << md;
  EXPECT_NE(md.find("| avicel_ph101 | 2 | 2 | " + std::to_string(same_regime) + " of 2 | " + std::to_string(same_flow) +
                    " of 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| glass_beads | 0 | 0 | 0 of 0 | 0 of 0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("D/d = orifice_in x 8 (hopper.particle_diameters_per_inch"), std::string::npos) << md;
  // The map: 2 halves in each Avicel cell, the glass-bead cells whole: 6 boxes; a categorical legend.
  const std::string dat = read_text(out / "regimes.dat");
  const std::size_t boxes_end = dat.find("\n\n\n");
  ASSERT_NE(boxes_end, std::string::npos) << dat;
  const std::string boxes = dat.substr(0, boxes_end);
  EXPECT_EQ(std::count(boxes.begin(), boxes.end(), '\n'), 6) << dat;
  const std::string gp = read_text(out / "regimes.gp");
  for (const char* legend : {"MF mass flow", "FF funnel flow", "IF intermittent", "NF no flow"})
    EXPECT_NE(gp.find(legend), std::string::npos) << gp;
  EXPECT_EQ(gp.find("cbrange"), std::string::npos) << gp;
  if (r.output.find("gnuplot") == std::string::npos) {
    EXPECT_TRUE(fs::exists(out / "regimes.png"));
  }
}

// A calibrated material as `vgdr calibrate` writes it (calibrated_material_toml), fitted K = `K`, from
// the tiny calibration scenario (Avicel PH101 preset), without the preset's paper regimes (as the file
// of a powder the paper did not test).
std::string calibrated_material_text(double K) {
  const sc::Scenario base = sc::read_scenario(std::string(VGDR_TEST_DATA_DIR) + "/tiny_calibration.toml");
  sc::CalibrationReport rep;
  rep.K = {K, 0.8 * K, 1.25 * K, false, false};
  std::string text = sc::calibrated_material_toml(base, rep, "vgdr calibrate (test)");
  const std::size_t line = text.find("paper_hopper_regimes = ");
  if (line != std::string::npos) text.erase(line, text.find('\n', line) + 1 - line);
  return text;
}

TEST(HopperMapCli, ACalibratedFileCarriesItsPresetsPaperRegimes) {
  const sc::Scenario base = sc::read_scenario(std::string(VGDR_TEST_DATA_DIR) + "/tiny_calibration.toml");
  ASSERT_FALSE(base.material.paper_hopper_regimes.empty());
  sc::CalibrationReport rep;
  rep.K = {4.5, 3.6, 5.6, false, false};
  const std::string text = sc::calibrated_material_toml(base, rep, "vgdr calibrate (test)");
  EXPECT_NE(text.find("paper_hopper_regimes = " + sc::paper_hopper_regimes_toml(base.material.paper_hopper_regimes) +
                      "\n"),
            std::string::npos)
      << text;
  // Read back as a scenario's material preset (a path ending in .toml), the cells are the preset's.
  TempDir tmp;
  const fs::path file = tmp / "calibrated_material.toml";
  write_text(file, text);
  sc::ScenarioOverrides as_preset;
  as_preset.material = file.string();
  const sc::Scenario back =
      sc::read_scenario_with_overrides(std::string(VGDR_TEST_DATA_DIR) + "/tiny_calibration.toml", as_preset);
  EXPECT_EQ(back.material.name, "avicel_ph101_calibrated");
  ASSERT_EQ(back.material.paper_hopper_regimes.size(), base.material.paper_hopper_regimes.size());
  for (std::size_t i = 0; i < back.material.paper_hopper_regimes.size(); ++i) {
    EXPECT_EQ(back.material.paper_hopper_regimes[i].wall_angle_deg, base.material.paper_hopper_regimes[i].wall_angle_deg);
    EXPECT_EQ(back.material.paper_hopper_regimes[i].orifice_in, base.material.paper_hopper_regimes[i].orifice_in);
    EXPECT_EQ(back.material.paper_hopper_regimes[i].regime, base.material.paper_hopper_regimes[i].regime);
  }
}

TEST(HopperMapCli, AMaterialFileRunsWithItsKAndTheKdInchRuleAndComparesOnlyWhenItListsPaperRegimes) {
  TempDir tmp;
  const double K = 4.5;
  const fs::path plain = tmp / "calibrated_material.toml", with_paper = tmp / "with_paper.toml";
  write_text(plain, calibrated_material_text(K));
  std::string text = calibrated_material_text(K);
  text.replace(text.find("name = \"avicel_ph101_calibrated\""), std::string("name = \"avicel_ph101_calibrated\"").size(),
               "name = \"with_paper\"");
  write_text(with_paper, text + "paper_hopper_regimes = [ { wall_angle_deg = 75, orifice_in = 0.5, regime = \"IF\" } ]\n");
  const fs::path out = tmp / "m";
  const auto r = run_vgdr("hopper-matrix --material-file " + plain.string() + "," + with_paper.string() +
                          " --angles 75 --orifices-in 0.5 --scenario " + tiny_hopper(tmp).string() +
                          " --jobs 2 --quiet --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The cells ran the file's K and D/d = 0.5 in x 0.0254 m / 3 mm.
  const double dd = 0.5 * sc::kMetresPerInch / 3e-3;
  for (const char* run : {"run_0", "run_1"}) {
    const auto s = read_json(out / run / "summary.json");
    EXPECT_DOUBLE_EQ(s["material"]["bond_number"].get<double>(), K) << run;
    EXPECT_NEAR(s["geometry"]["orifice_over_d"].get<double>(), dd, 1e-9) << run;
  }
  const std::string md = read_text(out / "regimes.md");
  EXPECT_NE(md.find("D/d = orifice_in x 0.0254 m / d = orifice_in x " + format_number(dd / 0.5) + " (d = 0.003 m"),
            std::string::npos) << md;
  EXPECT_NE(md.find("avicel_ph101_calibrated K = " + format_number(K)), std::string::npos) << md;
  EXPECT_NE(md.find("| avicel_ph101_calibrated | 0 | 0 | 0 of 0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| with_paper | 1 | 1 | "), std::string::npos) << md;
  const auto rows = read_cells(out / "cells.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("paper_regime"), "");
  EXPECT_EQ(rows[1].at("paper_regime"), "IF");
  for (const auto& row : rows) expect_consistent_agreement(row);
}

TEST(HopperMapCli, AMissingOrMalformedMaterialFileIsAnErrorNamingItBeforeAnyRun) {
  TempDir tmp;
  const std::string base = " --angles 75 --orifices-in 0.5 --scenario " + tiny_hopper(tmp).string() + " --quiet --out " +
                           (tmp / "m").string();
  const fs::path missing = tmp / "no_such_material.toml";
  auto r = run_vgdr("hopper-matrix --material-file " + missing.string() + base);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find(missing.string()), std::string::npos) << r.output;
  const fs::path bad = tmp / "bad_material.toml";
  write_text(bad, calibrated_material_text(4.5) + "paper_hopper_regimes = [ { wall_angle_deg = 75, orifice_in = 0.5, "
                                                  "regime = \"mass\" } ]\n");
  r = run_vgdr("hopper-matrix --material-file " + bad.string() + base);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(bad.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("paper_hopper_regimes[0].regime"), std::string::npos) << r.output;
  write_text(bad, "[material]\nbond_number = \"four\"\n");
  r = run_vgdr("hopper-matrix --material-file " + bad.string() + base);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(bad.string() + ":2: key 'material.bond_number'"), std::string::npos) << r.output;
  write_text(bad, "[material\nbond_number = 4\n");
  r = run_vgdr("hopper-matrix --material-file " + bad.string() + base);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(bad.string()), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "m"));
}

}  // namespace
}  // namespace vgdr::testing
