// `--set section.key=value`: command-line overrides applied to the scenario's TOML tree before binding,
// so good values land in the parameter structs and bad ones get the file's key/range errors naming the
// flag. Also the --set plumbing of ScenarioOverrides (override_args, --material conflict) and `vgdr run`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/scenarios/cli_test_util.h"
#include "rig/statics.h"
#include "scenarios/schema/scenario.h"
#include "scenarios/studies/sweep.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using scenarios::read_scenario;
using scenarios::ScenarioError;

const fs::path kTiny = fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml";

// The ScenarioError message of reading kTiny with `sets` ("" when it reads fine).
std::string error_of(const std::vector<std::string>& sets) {
  try {
    read_scenario(kTiny, sets);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioSet, GoodValuesAreAppliedBeforeValidation) {
  const scenarios::Scenario s = read_scenario(
      kTiny, {"rig.load_cell.stiffness_N_m=2.5e3", "rig.base_vibration.vertical_amplitude_m_s2=2",
              "run.speed_rpm=20", "analysis.filter=\"butterworth\"", "rig.lumped_bed.enabled=true"});
  ASSERT_TRUE(s.rig.load_cell.stiffness_N_m.has_value());
  EXPECT_DOUBLE_EQ(*s.rig.load_cell.stiffness_N_m, 2.5e3);
  // The bench preset's target_mode_frequency_hz is dropped: exactly one of the two may be set.
  EXPECT_FALSE(s.rig.load_cell.target_mode_frequency_hz.has_value());
  EXPECT_DOUBLE_EQ(s.rig.base_vibration.vertical_amplitude_m_s2, 2.0);  // integer TOML value for a number key
  EXPECT_DOUBLE_EQ(s.run.speed_rpm, 20.0);
  EXPECT_DOUBLE_EQ(s.rig.drive.speed_rpm, 20.0);  // the run speed still drives the rig
  EXPECT_EQ(s.analysis.filter, "butterworth");
  EXPECT_TRUE(s.rig.lumped_bed.enabled);  // a table the file does not have is created
  // Untouched keys keep the file's (and preset's) values.
  const scenarios::Scenario plain = read_scenario(kTiny);
  EXPECT_DOUBLE_EQ(s.material.dem.K1_N_m, plain.material.dem.K1_N_m);
  EXPECT_DOUBLE_EQ(s.rig.load_cell.range_N, plain.rig.load_cell.range_N);
  EXPECT_DOUBLE_EQ(plain.rig.base_vibration.vertical_amplitude_m_s2, 0.2);
  // The frame mode follows the set stiffness.
  rig::RigParams expect = plain.rig;
  expect.load_cell.target_mode_frequency_hz.reset();
  expect.load_cell.stiffness_N_m = 2.5e3;
  expect.drive.speed_rpm = 20.0;
  expect.lumped_bed.enabled = true;
  EXPECT_NEAR(rig::mode_frequency_hz(s.rig), rig::mode_frequency_hz(expect), 1e-12);
}

TEST(ScenarioSet, TheLastOfRepeatedItemsWinsAndNoItemsChangeNothing) {
  EXPECT_EQ(read_scenario(kTiny, {"run.seed=3", "run.seed=9"}).run.seed, 9);
  EXPECT_DOUBLE_EQ(read_scenario(kTiny, std::vector<std::string>{}).run.record_duration_s,
                   read_scenario(kTiny).run.record_duration_s);
}

TEST(ScenarioSet, UnknownKeyIsRejectedNamingTheFlag) {
  const std::string e = error_of({"rig.load_cell.stifness_N_m=1e4"});
  EXPECT_THAT(e, HasSubstr("--set rig.load_cell.stifness_N_m=1e4: key 'rig.load_cell.stifness_N_m'"));
  EXPECT_THAT(e, HasSubstr("unknown key"));
  EXPECT_THAT(e, HasSubstr("stiffness_N_m"));  // the known keys are listed
  EXPECT_THAT(e, Not(HasSubstr(":1:")));
  EXPECT_THAT(error_of({"nosuchsection.x=1"}), HasSubstr("--set nosuchsection.x=1: key 'nosuchsection'"));
}

TEST(ScenarioSet, OutOfRangeAndWrongTypeGetTheFileErrorsNamingTheFlag) {
  const std::string range = error_of({"rig.load_cell.stiffness_N_m=-5"});
  EXPECT_THAT(range, HasSubstr("--set rig.load_cell.stiffness_N_m=-5: key 'rig.load_cell.stiffness_N_m': value -5 "
                               "is outside the allowed range (0, inf) N/m"));
  EXPECT_THAT(error_of({"run.speed_rpm=\"fast\""}), HasSubstr("--set run.speed_rpm=\"fast\": key 'run.speed_rpm': "
                                                              "expected a number"));
  EXPECT_THAT(error_of({"analysis.filter=\"median\""}), HasSubstr("--set analysis.filter=\"median\""));
  // A cross-field check of rig::validate, located at the flag: both of an exclusive pair set.
  const std::string both = error_of({"rig.load_cell.stiffness_N_m=1e4", "rig.load_cell.target_mode_frequency_hz=20"});
  EXPECT_THAT(both, HasSubstr("--set rig.load_cell."));
  EXPECT_THAT(both, HasSubstr("both set"));
}

TEST(ScenarioSet, MalformedItemsAreRejectedNamingTheFlag) {
  EXPECT_THAT(error_of({"a=b"}), HasSubstr("--set a=b: 'b' is not a TOML value"));
  EXPECT_THAT(error_of({"analysis.filter=butterworth"}), HasSubstr("strings in quotes"));
  EXPECT_THAT(error_of({"run.speed_rpm"}), HasSubstr("--set run.speed_rpm: expected section.key=value"));
  EXPECT_THAT(error_of({"=3"}), HasSubstr("--set =3: '' is not a dotted scenario key"));
  EXPECT_THAT(error_of({"run..seed=3"}), HasSubstr("not a dotted scenario key"));
  EXPECT_THAT(error_of({"run.speed rpm=3"}), HasSubstr("not a dotted scenario key"));
  EXPECT_THAT(error_of({"run.speed_rpm=1\nrun.seed=2"}), HasSubstr("no line breaks"));
  EXPECT_THAT(error_of({"material.preset=\"glass_beads\""}), HasSubstr("use --material"));
  EXPECT_THAT(error_of({"run.speed_rpm="}), HasSubstr("is not a TOML value"));
}

TEST(ScenarioSet, OverridesCarryTheItemsToChildRunsAndRefuseAConflictWithMaterial) {
  scenarios::ScenarioOverrides o;
  o.speed_rpm = 5.0;
  o.material = "glass_beads";
  o.set = {"rig.load_cell.noise_sigma_N=0", "run.record_duration_s=2"};
  EXPECT_EQ(scenarios::override_args(o),
            (std::vector<std::string>{"--rpm", "5", "--material", "glass_beads", "--set",
                                      "rig.load_cell.noise_sigma_N=0", "--set", "run.record_duration_s=2"}));
  const scenarios::Scenario s = scenarios::read_scenario_with_overrides(kTiny, o);
  EXPECT_DOUBLE_EQ(s.rig.load_cell.noise_sigma_N, 0.0);
  EXPECT_DOUBLE_EQ(s.run.record_duration_s, 2.0);
  EXPECT_DOUBLE_EQ(s.run.speed_rpm, 5.0);
  EXPECT_EQ(s.material.name, scenarios::load_material_preset("glass_beads").name);
  o.set.push_back("material.restitution=0.5");
  try {
    scenarios::read_scenario_with_overrides(kTiny, o);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("--set material.restitution=0.5 cannot be combined with --material"));
  }
}

TEST(ScenarioSet, RunCommandAppliesSetAndReportsBadItems) {
  TempDir tmp;
  write_text(tmp / "empty.toml",
             "[run]\nkind = \"empty_cylinder\"\nspeed_rpm = 15\nconditioning_revolutions = 0\nrecord_duration_s = 2\n"
             "[analysis]\nband_lo_hz = 1\n");
  // Default rig: the stiffness for a 10 Hz frame mode, set on the command line.
  scenarios::Scenario s = read_scenario(tmp / "empty.toml");
  const double k = rig::load_cell_stiffness_for_mode_hz(s.rig, 10.0);
  const auto r = run_vgdr("run " + (tmp / "empty.toml").string() + " --quiet --out " + (tmp / "res").string() +
                          " --set rig.load_cell.stiffness_N_m=" + vgdr::format_number(k) +
                          " --set run.record_duration_s=1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto summary = read_json(tmp / "res" / "summary.json");
  EXPECT_NEAR(summary["rig"]["mode_frequency_hz"].get<double>(), 10.0, 1e-6);
  EXPECT_NEAR(summary["scenario"]["record_duration_s"].get<double>(), 1.0, 1e-12);
  // One value per --set: the scenario file after it stays the positional argument.
  const auto bad = run_vgdr("run --set rig.load_cell.stiffness_N_m=-1 " + (tmp / "empty.toml").string() +
                            " --quiet --out " + (tmp / "bad").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.output, HasSubstr("--set rig.load_cell.stiffness_N_m=-1: key 'rig.load_cell.stiffness_N_m'"));
  EXPECT_FALSE(fs::exists(tmp / "bad"));
}

}  // namespace
}  // namespace vgdr::testing
