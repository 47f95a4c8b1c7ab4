// The reuse of an earlier calibration's runs (scenarios/studies/calibration_reuse.h): which earlier
// calibration qualifies, which of its runs is the same run as a new one, and the copy.
#include "scenarios/studies/calibration_reuse.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenarios/schema/scenario.h"
#include "tests/scenarios/cli_test_util.h"

namespace {
using vgdr::scenarios::CalibrationRunIdentity;
using vgdr::scenarios::copy_run_folder;
using vgdr::scenarios::reusable_run;
using vgdr::scenarios::reuse_source;
using vgdr::scenarios::ReuseSource;
using vgdr::scenarios::run_identity;
using vgdr::testing::read_text;
using vgdr::testing::TempDir;
namespace fs = std::filesystem;
using nlohmann::json;

// Writes `text` to `file`, creating its folder.
void write_text(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  vgdr::testing::write_text(file, text);
}

json request(const std::string& scenario_text, bool fit_mu_pp) {
  return {{"scenario_text", scenario_text},
          {"set", json::array({"output.vtk_interval_s=0"})},
          {"fit_mu_pp", fit_mu_pp},
          {"k_range", "1:12"}};
}

// The summary.json fields a run's identity is read from.
json summary_of(const CalibrationRunIdentity& id) {
  return {{"speed_rpm", id.speed_rpm},
          {"scenario", {{"seed", id.seed}, {"speed_rpm", id.speed_rpm}}},
          {"material", {{"bond_number", id.bond_number}, {"mu_s_pp", id.mu_s_pp}, {"mu_d_pp", id.mu_d_pp}}},
          {"rsd_percent", 1.5}};
}

// A finished run folder that read `id`: its summary, a record, and its log beside it.
void finished_run(const fs::path& dir, const CalibrationRunIdentity& id) {
  write_text(dir / "summary.json", summary_of(id).dump() + "\n");
  write_text(dir / "record.csv", "time_s,load_N\n0,1\n");
  write_text(fs::path(dir.string() + ".log"), "run log\n");
}

const CalibrationRunIdentity kAtScenario{10.0, 1, 6.0, 0.3, 0.2};


std::string message_of_with(const fs::path& dir, const json& ours, const std::string& shared_settings) {
  try {
    (void)reuse_source(dir, ours, shared_settings);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
std::string message_of(const fs::path& dir, const json& ours) { return message_of_with(dir, ours, ""); }

TEST(CalibrationReuse, AnEarlierCalibrationOfAnotherScenarioOrOtherSetItemsIsRefusedNamingWhatDiffers) {
  TempDir tmp;
  const json ours = request("[run]\nseed = 1\n", true);
  EXPECT_NE(message_of(tmp / "none", ours).find("--reuse-runs " + (tmp / "none").string() +
                                                 ": no calibration_request.json there"),
            std::string::npos);

  // Another text or other set items, and no scenario file to compare the settings by.
  const std::string no_file = "scenario text or --set items differ from this one's, and its scenario file (none in "
                              "its request) is gone or has changed since";
  write_text(tmp / "other" / "calibration_request.json", request("[run]\nseed = 2\n", false).dump());
  EXPECT_NE(message_of(tmp / "other", ours).find(no_file), std::string::npos) << message_of(tmp / "other", ours);

  json other_set = request("[run]\nseed = 1\n", false);
  other_set["set"] = json::array({"output.vtk_interval_s=0", "dem.threads=2"});
  write_text(tmp / "threads" / "calibration_request.json", other_set.dump());
  EXPECT_NE(message_of(tmp / "threads", ours).find(no_file), std::string::npos);

  write_text(tmp / "broken" / "calibration_request.json", "{ not json");
  EXPECT_NE(message_of(tmp / "broken", ours).find("not valid JSON"), std::string::npos);
}

TEST(CalibrationReuse, TheSameScenarioAndSetItemsQualifyWhateverTheOtherDesignFlags) {
  TempDir tmp;
  json theirs = request("[run]\nseed = 1\n", false);
  theirs["k_range"] = "4:24";  // another design: its runs may still be the same runs
  write_text(tmp / "k" / "calibration_request.json", theirs.dump());
  const ReuseSource s = reuse_source(tmp / "k", request("[run]\nseed = 1\n", true), "");
  EXPECT_EQ(s.dir, fs::absolute(tmp / "k").lexically_normal());
  EXPECT_TRUE(s.same_scenario_text);
}

const fs::path kTiny = fs::path(VGDR_TEST_DATA_DIR) / "tiny_calibration.toml";

// The tiny calibration scenario with its preset line "preset = \"avicel_ph101\"" replaced, in `file`.
fs::path scenario_with(const fs::path& file, const std::string& from, const std::string& to) {
  std::string text = read_text(kTiny);
  text.replace(text.find(from), from.size(), to);
  write_text(file, text);
  return file;
}

// The request an earlier calibration of `scenario_file` with `set` items stored.
json request_of(const fs::path& scenario_file, const std::vector<std::string>& set) {
  return {{"scenario_file", fs::absolute(scenario_file).string()}, {"scenario_text", read_text(scenario_file)},
          {"set", set}, {"fit_mu_pp", false}};
}

std::string shared_settings_of(const fs::path& scenario_file, const std::vector<std::string>& set) {
  return vgdr::scenarios::shared_run_settings(vgdr::scenarios::read_scenario(scenario_file, set));
}

TEST(CalibrationReuse, TheSharedSettingsLeaveOutTheNamesThePapersValuesAndWhatEachRunSets) {
  const std::string s = shared_settings_of(kTiny, {});
  for (const char* left_out : {"material.name =", "material.description =", "material.preset =", "rig.preset =",
                               "run.name =", "material.paper_flow_index =", "material.paper_hopper_regimes =",
                               "material.bond_number =", "material.mu_s_pp =", "material.mu_d_pp =", "run.seed =",
                               "run.speed_rpm ="})
    EXPECT_EQ(s.find(std::string("\n") + left_out), std::string::npos) << left_out;
  for (const char* kept : {"material.density_kg_m3 =", "material.mu_s_pw =", "dem.threads =", "bed.diameter_m =",
                           "rig.load_cell.noise_sigma_N ="})
    EXPECT_NE(s.find(std::string("\n") + kept), std::string::npos) << kept;
  EXPECT_TRUE(vgdr::scenarios::is_documentary_key("material.paper_bond_number"));
  EXPECT_FALSE(vgdr::scenarios::is_documentary_key("material.density_kg_m3"));
}

TEST(CalibrationReuse, AnotherScenarioQualifiesOnlyWithTheSameSharedSettingsReadFromItsUnchangedFile) {
  TempDir tmp;
  const std::string ph101 = "preset = \"avicel_ph101\"";
  const fs::path theirs_file = scenario_with(tmp / "ph101.toml", ph101, ph101 + "\nname = \"our PH101\"");
  write_text(tmp / "cal" / "calibration_request.json", request_of(theirs_file, {"output.vtk_interval_s=0"}).dump());
  // PH102's preset: the same settings but for K, its names and its paper values.
  const fs::path ph102 = scenario_with(tmp / "ph102.toml", ph101, "preset = \"avicel_ph102\"");
  const json ours = request_of(ph102, {"output.vtk_interval_s=0"});
  const ReuseSource s = reuse_source(tmp / "cal", ours, shared_settings_of(ph102, {"output.vtk_interval_s=0"}));
  EXPECT_FALSE(s.same_scenario_text);

  // Regular lactose: another density (the first setting that differs is named, with both values).
  const fs::path lactose = scenario_with(tmp / "lactose.toml", ph101, "preset = \"regular_lactose\"");
  const std::string m = message_of_with(tmp / "cal", request_of(lactose, {"output.vtk_interval_s=0"}),
                                        shared_settings_of(lactose, {"output.vtk_interval_s=0"}));
  EXPECT_NE(m.find("that calibration's runs read other settings than this one's (material.density_kg_m3: "
                   "theirs 1560, this one 1540)"), std::string::npos) << m;
  // Other set items are other settings too.
  const std::string t = message_of_with(tmp / "cal", request_of(ph102, {"output.vtk_interval_s=0", "dem.threads=2"}),
                                        shared_settings_of(ph102, {"output.vtk_interval_s=0", "dem.threads=2"}));
  EXPECT_NE(t.find("(dem.threads: theirs 1, this one 2)"), std::string::npos) << t;
  // Its scenario file changed since: nothing to compare with.
  write_text(theirs_file, read_text(theirs_file) + "# edited\n");
  const std::string c = message_of_with(tmp / "cal", ours, shared_settings_of(ph102, {"output.vtk_interval_s=0"}));
  EXPECT_NE(c.find("is gone or has changed since"), std::string::npos) << c;
}

TEST(CalibrationReuse, ARunsIdentityIsWhatItsSummarySaysItRead) {
  EXPECT_EQ(run_identity(summary_of(kAtScenario)), kAtScenario);
  json no_friction = summary_of(kAtScenario);
  no_friction["material"].erase("mu_d_pp");
  EXPECT_FALSE(run_identity(no_friction).has_value());
  EXPECT_FALSE(run_identity(json::object()).has_value());
}

TEST(CalibrationReuse, AKOnlyRunIsTheSameRunOnlyWhereItReadTheSameSpeedSeedKAndFriction) {
  TempDir tmp;
  const ReuseSource k_only{tmp.path()};
  finished_run(tmp / "K6_rpm10.0_seed1", kAtScenario);
  EXPECT_EQ(reusable_run(k_only, "K6_mu0.3_rpm10.0_seed1", "K6_rpm10.0_seed1", kAtScenario), tmp / "K6_rpm10.0_seed1");
  EXPECT_EQ(reusable_run(k_only, "K6_rpm10.0_seed1", "K6_rpm10.0_seed1", kAtScenario), tmp / "K6_rpm10.0_seed1")
      << "K-only reusing K-only: the same name";

  CalibrationRunIdentity other = kAtScenario;
  other.mu_s_pp = 0.6;
  other.mu_d_pp = 0.5;
  EXPECT_FALSE(reusable_run(k_only, "K6_mu0.6_rpm10.0_seed1", "K6_rpm10.0_seed1", other).has_value());
  // One ulp of friction is another material (0.3 - 0.1 in floating point is not 0.2).
  other = kAtScenario;
  other.mu_d_pp = 0.3 - 0.1;
  EXPECT_FALSE(reusable_run(k_only, "K6_mu0.3_rpm10.0_seed1", "K6_rpm10.0_seed1", other).has_value());
  other = kAtScenario;
  other.seed = 2;
  EXPECT_FALSE(reusable_run(k_only, "K6_mu0.3_rpm10.0_seed1", "K6_rpm10.0_seed1", other).has_value());

  fs::create_directories(tmp / "K9_rpm10.0_seed1");  // started, not finished: no summary.json
  EXPECT_FALSE(reusable_run(k_only, "K9_mu0.3_rpm10.0_seed1", "K9_rpm10.0_seed1", kAtScenario).has_value());
}

TEST(CalibrationReuse, AFrictionFitsRunIsFoundByItsOwnName) {
  TempDir tmp;
  const CalibrationRunIdentity at_06{10.0, 1, 6.0, 0.6, 0.5};
  finished_run(tmp / "K6_mu0.6_rpm10.0_seed1", at_06);
  EXPECT_EQ(reusable_run(ReuseSource{tmp.path()}, "K6_mu0.6_rpm10.0_seed1", "K6_rpm10.0_seed1", at_06),
            tmp / "K6_mu0.6_rpm10.0_seed1");
}

TEST(CalibrationReuse, TheCopyHoldsEveryFileAndTheLogAndLeavesNoTemporary) {
  TempDir tmp;
  finished_run(tmp / "from" / "K6_rpm10.0_seed1", kAtScenario);
  fs::create_directories(tmp / "to");
  const fs::path to = tmp / "to" / "K6_mu0.3_rpm10.0_seed1";
  copy_run_folder(tmp / "from" / "K6_rpm10.0_seed1", to);
  EXPECT_EQ(read_text(to / "summary.json"), read_text(tmp / "from" / "K6_rpm10.0_seed1" / "summary.json"));
  EXPECT_EQ(read_text(to / "record.csv"), "time_s,load_N\n0,1\n");
  EXPECT_EQ(read_text(fs::path(to.string() + ".log")), "run log\n");
  EXPECT_EQ(vgdr::scenarios::reused_from(to), fs::absolute(tmp / "from" / "K6_rpm10.0_seed1").lexically_normal().string());
  EXPECT_FALSE(vgdr::scenarios::reused_from(tmp / "from" / "K6_rpm10.0_seed1").has_value()) << "made there, not copied";
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(tmp / "to")) {
    ++entries;
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
  EXPECT_EQ(entries, 2u);  // the folder and its log
  EXPECT_TRUE(fs::exists(tmp / "from" / "K6_rpm10.0_seed1" / "summary.json")) << "the source is kept";

  EXPECT_THROW(copy_run_folder(tmp / "from" / "missing", tmp / "to" / "x"), std::runtime_error);
  EXPECT_FALSE(fs::exists(tmp / "to" / "x"));
}

}  // namespace
