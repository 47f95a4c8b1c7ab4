// Scenario files: every bad input names file, line, key, value and range; the reference in
// docs/scenario-reference.md is what the code reads.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/scenarios/cli_test_util.h"
#include "scenarios/schema/scenario.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;
using scenarios::read_scenario;
using scenarios::ScenarioError;

std::string error_of(const std::string& toml) {
  TempDir tmp;
  const fs::path f = tmp / "s.toml";
  write_text(f, toml);
  try {
    read_scenario(f);
  } catch (const ScenarioError& e) {
    std::string m = e.what();
    // Make messages independent of the temporary path.
    const auto pos = m.find(f.string());
    if (pos != std::string::npos) m.replace(pos, f.string().size(), "s.toml");
    return m;
  }
  return "";
}

TEST(ScenarioFile, ShippedScenariosAreValid) {
  for (const auto& e : fs::directory_iterator(fs::path(VGDR_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() != ".toml") continue;
    if (e.path().stem().string().starts_with("hopper")) continue;  // hopper scenarios: tests/scenarios/hopper/hopper_test.cpp
    EXPECT_NO_THROW(read_scenario(e.path())) << e.path();
  }
}

TEST(ScenarioFile, OutOfRangeValueNamesFileLineKeyValueAndRange) {
  const auto m = error_of("[run]\nkind = \"empty_cylinder\"\nspeed_rpm = -5\n");
  EXPECT_NE(m.find("s.toml:3"), std::string::npos) << m;
  EXPECT_NE(m.find("run.speed_rpm"), std::string::npos) << m;
  EXPECT_NE(m.find("-5"), std::string::npos) << m;
  EXPECT_NE(m.find("(0, 60]"), std::string::npos) << m;
}

TEST(ScenarioFile, InfinityAndNanAreRefusedEvenWhereTheRangeIsOpenToInfinity) {
  // run.record_duration_s has the range (0, inf): inf would be a run that never ends.
  const auto m = error_of("[run]\nrecord_duration_s = inf\n");
  EXPECT_NE(m.find("s.toml:2"), std::string::npos) << m;
  EXPECT_NE(m.find("run.record_duration_s"), std::string::npos) << m;
  EXPECT_NE(m.find("value inf is not a finite number"), std::string::npos) << m;
  EXPECT_NE(error_of("[material]\nbulk_density_kg_m3 = +inf\n").find("not a finite number"), std::string::npos);
  EXPECT_NE(error_of("[run]\nconditioning_revolutions = nan\n").find("not a finite number"), std::string::npos);
  EXPECT_NE(error_of("[analysis]\nband_hi_hz = -inf\n").find("not a finite number"), std::string::npos);
}

TEST(ScenarioFile, UnknownKeyIsAnError) {
  const auto m = error_of("[rig.load_cell]\nstifness_N_m = 1e5\n");
  EXPECT_NE(m.find("s.toml:2"), std::string::npos) << m;
  EXPECT_NE(m.find("rig.load_cell.stifness_N_m"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown key"), std::string::npos) << m;
  EXPECT_NE(m.find("stiffness_N_m"), std::string::npos) << "lists the known keys: " << m;
}

TEST(ScenarioFile, UnknownSectionIsAnError) {
  const auto m = error_of("[rgi]\nx = 1\n");
  EXPECT_NE(m.find("unknown key"), std::string::npos) << m;
  EXPECT_NE(m.find("rgi"), std::string::npos) << m;
}

TEST(ScenarioFile, WrongTypeIsAnError) {
  const auto m = error_of("[run]\nspeed_rpm = \"fast\"\n");
  EXPECT_NE(m.find("s.toml:2"), std::string::npos) << m;
  EXPECT_NE(m.find("expected a number"), std::string::npos) << m;
}

TEST(ScenarioFile, WrongChoiceListsTheAllowedValues) {
  const auto m = error_of("[analysis]\nfilter = \"chebyshev\"\n");
  EXPECT_NE(m.find("\"brick-wall\", \"butterworth\""), std::string::npos) << m;
}

TEST(ScenarioFile, SyntaxErrorNamesTheFile) {
  const auto m = error_of("[run\nspeed_rpm = 5\n");
  EXPECT_NE(m.find("s.toml"), std::string::npos) << m;
  EXPECT_NE(m.find("syntax"), std::string::npos) << m;
}

TEST(ScenarioFile, CrossFieldCheckOfTheRigIsMappedToTheKeyLine) {
  // Both the stiffness and the target frequency: the rig accepts exactly one of them.
  const auto m = error_of("[run]\nkind = \"empty_cylinder\"\n[rig.load_cell]\nstiffness_N_m = 1e5\n"
                          "target_mode_frequency_hz = 20\n");
  EXPECT_NE(m.find("s.toml:"), std::string::npos) << m;
  EXPECT_NE(m.find("stiffness_N_m"), std::string::npos) << m;
}

TEST(ScenarioFile, BandEdgesMustBeOrdered) {
  const auto m = error_of("[analysis]\nband_lo_hz = 5\nband_hi_hz = 1\n");
  EXPECT_NE(m.find("s.toml:3"), std::string::npos) << m;
  EXPECT_NE(m.find("analysis.band_hi_hz"), std::string::npos) << m;
}

TEST(ScenarioFile, RecordShorterThanOnePeriodOfTheLowBandEdgeIsRefusedBeforeRunning) {
  const auto m = error_of("[run]\nrecord_duration_s = 4\n[analysis]\nband_lo_hz = 0.1\n");
  EXPECT_NE(m.find("s.toml:2"), std::string::npos) << m;
  EXPECT_NE(m.find("run.record_duration_s"), std::string::npos) << m;
  EXPECT_NE(m.find("10 s"), std::string::npos) << m;
  EXPECT_EQ(error_of("[run]\nrecord_duration_s = 4\n[analysis]\nband_lo_hz = 0.25\n"), "");
}

TEST(ScenarioFile, SpeedBeyondTheMotorIsRejected) {
  const auto m = error_of("[run]\nkind = \"empty_cylinder\"\nspeed_rpm = 50\n[rig.drive]\ngear_ratio = 80\n");
  EXPECT_NE(m.find("speed_rpm"), std::string::npos) << m;
}

TEST(ScenarioFile, OneGravityForTheBedAndTheRig) {
  TempDir tmp;
  write_text(tmp / "default.toml", "");
  const auto standard = read_scenario(tmp / "default.toml");
  EXPECT_EQ(standard.dem.gravity_m_s2, kStandardGravity_m_s2);
  EXPECT_EQ(standard.rig.gravity_m_s2, kStandardGravity_m_s2);
  EXPECT_EQ(scenarios::dem_params(standard.dem).gravity_m_s2, Eigen::Vector3d(0.0, 0.0, -kStandardGravity_m_s2));
  write_text(tmp / "moon.toml", "[dem]\ngravity_m_s2 = 1.62\n");
  const auto moon = read_scenario(tmp / "moon.toml");
  EXPECT_EQ(moon.rig.gravity_m_s2, 1.62);
  EXPECT_EQ(scenarios::dem_params(moon.dem).gravity_m_s2, Eigen::Vector3d(0.0, 0.0, -1.62));
  // The rig has no gravity key of its own any more: one value, one key.
  EXPECT_NE(error_of("[rig]\ngravity_m_s2 = 9.81\n").find("rig.gravity_m_s2"), std::string::npos);
  const auto m = error_of("[dem]\ngravity_m_s2 = 0\n");
  EXPECT_NE(m.find("dem.gravity_m_s2"), std::string::npos) << m;
  EXPECT_NE(m.find("(0, 100]"), std::string::npos) << m;
}

TEST(ScenarioFile, StiffnessAloneReplacesTheDefaultTargetFrequency) {
  TempDir tmp;
  write_text(tmp / "s.toml", "[rig.load_cell]\nstiffness_N_m = 2e5\n");
  const auto s = read_scenario(tmp / "s.toml");
  ASSERT_TRUE(s.rig.load_cell.stiffness_N_m.has_value());
  EXPECT_EQ(*s.rig.load_cell.stiffness_N_m, 2e5);
  EXPECT_FALSE(s.rig.load_cell.target_mode_frequency_hz.has_value());
}

TEST(ScenarioFile, FrictionEndWallsOfAPeriodicSliceAreRefused) {
  // A periodic slice has no end walls: "rotating" or "fixed" would be ignored, so they are refused,
  // naming both keys and the value.
  for (const std::string v : {"rotating", "fixed"}) {
    std::string toml = "[drum]\nperiodic = true\nend_walls = \"";
    toml += v;
    toml += "\"\n";
    const auto m = error_of(toml);
    EXPECT_NE(m.find("s.toml:3"), std::string::npos) << m;
    EXPECT_NE(m.find("drum.end_walls"), std::string::npos) << m;
    EXPECT_NE(m.find("drum.periodic = true"), std::string::npos) << m;
    EXPECT_NE(m.find("\"" + v + "\""), std::string::npos) << m;
  }
  // The default periodic slice with the default (or an explicit) "frictionless", and a closed drum
  // with friction end walls, stay valid.
  EXPECT_EQ(error_of("[drum]\nperiodic = true\n"), "");
  EXPECT_EQ(error_of("[drum]\nperiodic = true\nend_walls = \"frictionless\"\n"), "");
  EXPECT_EQ(error_of("[rig]\npreset = \"bench_scale\"\n[drum]\ndiameter_m = 0.09\nlength_m = 0.01\n"
                     "periodic = false\nend_walls = \"fixed\"\n"),
            "");
}

TEST(ScenarioFile, PeriodicSliceLongerThanTheRigsDrumIsRefused) {
  // The bench-scale rig's drum is 1 cm long inside: a 2 cm slice would give an axial scale of 0.5.
  const auto m = error_of("[rig]\npreset = \"bench_scale\"\n[drum]\ndiameter_m = 0.09\nlength_m = 0.02\n");
  EXPECT_NE(m.find("s.toml:3"), std::string::npos) << m;
  EXPECT_NE(m.find("longer than the rig's drum"), std::string::npos) << m;
  EXPECT_NE(m.find("drum.length_m = 0.02 m"), std::string::npos) << m;
  EXPECT_NE(m.find("inner length 0.01 m"), std::string::npos) << m;
  EXPECT_NE(m.find("would be 0.5 < 1"), std::string::npos) << m;
  EXPECT_EQ(error_of("[rig]\npreset = \"bench_scale\"\n[drum]\ndiameter_m = 0.09\nlength_m = 0.01\n"), "");
}

TEST(ScenarioFile, MaxSettleTimeBelowTheMinimumSettleTimeIsRefused) {
  // The bed settles for at least 0.05 s; a give-up time at or below it is refused (it used to be
  // raised silently to 0.0505 s).
  for (const char* v : {"0.01", "0.05"}) {
    const auto m = error_of(std::string("[bed]\nmax_settle_time_s = ") + v + "\n");
    EXPECT_NE(m.find("s.toml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("bed.max_settle_time_s"), std::string::npos) << m;
    EXPECT_NE(m.find(std::string("value ") + v), std::string::npos) << m;
    EXPECT_NE(m.find("(0.05, 14400]"), std::string::npos) << m;
  }
  EXPECT_EQ(error_of("[bed]\nmax_settle_time_s = 0.06\n"), "");
}

TEST(ScenarioReference, DocsMatchTheCode) {
  const fs::path doc = fs::path(VGDR_SOURCE_DIR) / "docs" / "scenario-reference.md";
  std::ifstream in(doc);
  ASSERT_TRUE(in) << "missing " << doc << ": run  vgdr scenario-reference --out docs/scenario-reference.md";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), scenarios::scenario_reference_markdown())
      << "docs/scenario-reference.md is stale: run  vgdr scenario-reference --out docs/scenario-reference.md";
}

TEST(CheckCli, ValidAndInvalidFiles) {
  TempDir tmp;
  EXPECT_EQ(run_vgdr("check " + (fs::path(VGDR_SOURCE_DIR) / "scenarios" / "empty_cylinder.toml").string()).exit_code, 0);
  write_text(tmp / "bad.toml", "[run]\nrecord_duration_s = 0\n");
  const auto r = run_vgdr("check " + (tmp / "bad.toml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("bad.toml:2"), std::string::npos) << r.output;
}

TEST(CheckCli, HopperScenariosAreCheckedAsHoppers) {
  TempDir tmp;
  const auto ok = run_vgdr("check " + (fs::path(VGDR_SOURCE_DIR) / "scenarios" / "hopper_flow.toml").string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("ok (hopper"), std::string::npos) << ok.output;
  write_text(tmp / "bad_hopper.toml", "[hopper]\nwall_angle_deg = 95.0\n[material]\npreset = \"glass_beads\"\n");
  const auto bad = run_vgdr("check " + (tmp / "bad_hopper.toml").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("hopper.wall_angle_deg"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace vgdr::testing
