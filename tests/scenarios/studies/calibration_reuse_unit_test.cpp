// The reuse of an earlier calibration's runs (scenarios/studies/calibration_reuse.h): which earlier
// calibration qualifies, which of its runs is the same run as a new one, and the copy.
#include "scenarios/studies/calibration_reuse.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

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

std::string message_of(const fs::path& dir, const json& ours) {
  try {
    (void)reuse_source(dir, ours);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(CalibrationReuse, AnEarlierCalibrationOfAnotherScenarioOrOtherSetItemsIsRefusedNamingWhatDiffers) {
  TempDir tmp;
  const json ours = request("[run]\nseed = 1\n", true);
  EXPECT_NE(message_of(tmp / "none", ours).find("--reuse-runs " + (tmp / "none").string() +
                                                 ": no calibration_request.json there"),
            std::string::npos);

  write_text(tmp / "other" / "calibration_request.json", request("[run]\nseed = 2\n", false).dump());
  EXPECT_NE(message_of(tmp / "other", ours).find("another scenario text"), std::string::npos);

  json other_set = request("[run]\nseed = 1\n", false);
  other_set["set"] = json::array({"output.vtk_interval_s=0", "dem.threads=2"});
  write_text(tmp / "threads" / "calibration_request.json", other_set.dump());
  EXPECT_NE(message_of(tmp / "threads", ours).find("other --set items"), std::string::npos);

  write_text(tmp / "broken" / "calibration_request.json", "{ not json");
  EXPECT_NE(message_of(tmp / "broken", ours).find("not valid JSON"), std::string::npos);
}

TEST(CalibrationReuse, TheSameScenarioAndSetItemsQualifyWhateverTheOtherDesignFlags) {
  TempDir tmp;
  json theirs = request("[run]\nseed = 1\n", false);
  theirs["k_range"] = "4:24";  // another design: its runs may still be the same runs
  write_text(tmp / "k" / "calibration_request.json", theirs.dump());
  const ReuseSource s = reuse_source(tmp / "k", request("[run]\nseed = 1\n", true));
  EXPECT_EQ(s.dir, fs::absolute(tmp / "k").lexically_normal());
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
