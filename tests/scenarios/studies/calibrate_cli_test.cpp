// `vgdr calibrate`: bad input is refused with a message naming the flag or file before any simulation
// starts, and nothing is written. (The end-to-end demo, which runs simulations, is in
// calibrate_demo_slow_test.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "tests/scenarios/cli_test_util.h"

namespace {
using vgdr::testing::read_text;
using vgdr::testing::run_vgdr;
using vgdr::testing::TempDir;
using vgdr::testing::write_text;
namespace fs = std::filesystem;

const std::string kScenario = std::string(VGDR_TEST_DATA_DIR) + "/tiny_calibration.toml";

// A recording in the `vgdr analyze` format: `seconds` of a 1 N load with a 3 Hz wobble at 200 Hz, with
// the given header lines (e.g. "speed_rpm = 10").
std::string recording_text(double seconds, const std::vector<std::string>& header) {
  std::ostringstream out;
  for (const std::string& h : header) out << "# " << h << "\n";
  out << "time_s,load_N\n";
  const double rate_hz = 200.0;
  for (int i = 0; i < static_cast<int>(seconds * rate_hz); ++i) {
    const double t = i / rate_hz;
    out << t << "," << 1.0 + 0.01 * std::sin(2 * 3.14159265358979 * 3.0 * t) + 0.002 * std::sin(17.0 * t * t) << "\n";
  }
  return out.str();
}

// Runs `vgdr calibrate <scenario> <flags> --out DIR` and expects a refusal, `expected` in the
// output and nothing in the temporary folder but the test's `input_files` recordings.
void expect_refused(const std::string& flags, const std::string& expected, const TempDir& tmp,
                    std::size_t input_files = 0) {
  const auto r = run_vgdr("calibrate " + kScenario + " " + flags + " --quiet --out " + (tmp / "cal").string());
  EXPECT_NE(r.exit_code, 0) << flags << "\n" << r.output;  // 2 (vgdr's bad input) or CLI11's code
  EXPECT_NE(r.output.find(expected), std::string::npos) << flags << "\n" << r.output;
  EXPECT_EQ(r.output.find("calibrated:"), std::string::npos) << r.output;
  const auto entries = std::distance(fs::directory_iterator(tmp.path()), fs::directory_iterator());
  EXPECT_EQ(static_cast<std::size_t>(entries), input_files) << flags << ": nothing is written";
}

TEST(CalibrateCli, ConflictingOrMissingTargetsAreRefused) {
  TempDir tmp;
  expect_refused("--target-rsd 10:2,20:3 --target-flow-index 2.5", "conflicting targets", tmp);
  expect_refused("", "no target: give --recordings, --target-rsd or --target-flow-index", tmp);
  expect_refused("--target-rsd 10:2,20:3 --rpm 10,20", "--rpm belongs to --recordings", tmp);
  expect_refused("--target-rsd 10:2,20:3 --target-dilation-percent 10", "--target-dilation-percent needs --fit mu_pp",
                 tmp);
  expect_refused("--target-rsd 10:2,20:3 --fit mu_pp", "--fit mu_pp needs --target-dilation-percent", tmp);
}

TEST(CalibrateCli, FewerThanTwoSpeedsAndBadNumbersAreRefused) {
  TempDir tmp;
  expect_refused("--target-rsd 10:2", "--target-rsd \"10:2\": give targets at two speeds or more", tmp);
  expect_refused("--target-rsd 10:2,10:3", "--target-rsd: speed 10 rpm is given twice", tmp);
  expect_refused("--target-rsd 10:2,20:-3", "--target-rsd item \"20:-3\"", tmp);
  expect_refused("--target-flow-index abc", "--target-flow-index \"abc\"", tmp);
  expect_refused("--target-rsd 10:2,20:3 --k-range 0:30", "--k-range \"0:30\"", tmp);
  expect_refused("--target-rsd 10:2,20:3 --k-range 5:2000", "--k-range \"5:2000\"", tmp);
  expect_refused("--target-rsd 10:2,20:3 --seeds 0", "--seeds", tmp);
  expect_refused("--target-rsd 10:2,20:3 --set material.bond_number=3", "the calibration sets this key", tmp);
  // one friction column is refused by the flag check and by the calibration alike, two are allowed
  const std::string friction = "--target-rsd 10:2,20:3 --fit mu_pp --target-dilation-percent 5 ";
  expect_refused(friction + "--mu-points 1", "--mu-points: value 1 must be in [2, 50]", tmp);
  expect_refused(friction + "--mu-points 2 --design-points 1", "--design-points: value 1 must be in [2, 50]", tmp);
}

TEST(CalibrateCli, MixedRigsOrBedMassesAreRefusedNamingTheFiles) {
  TempDir tmp;
  const fs::path a = tmp / "a.csv", b = tmp / "b.csv", c = tmp / "c.csv";
  write_text(a, recording_text(2.5, {"speed_rpm = 10", "rig = rig-A", "bed_mass_kg = 0.015"}));
  write_text(b, recording_text(2.5, {"speed_rpm = 20", "rig = rig-B", "bed_mass_kg = 0.015"}));
  write_text(c, recording_text(2.5, {"speed_rpm = 20", "rig = rig-A", "bed_mass_kg = 0.020"}));
  expect_refused("--recordings " + a.string() + "," + b.string(),
                 "recordings of different rigs: " + a.string() + " has '# rig = rig-A', " + b.string(), tmp, 3);
  expect_refused("--recordings " + a.string() + "," + c.string(),
                 "recordings of different beds: " + a.string() + " has bed_mass_kg = 0.015, " + c.string(), tmp, 3);
  // --bed-mass-kg replaces the files' masses: then only the rigs can differ.
  expect_refused("--recordings " + a.string() + "," + c.string() + " --bed-mass-kg 0", "--bed-mass-kg", tmp, 3);
}

TEST(CalibrateCli, RecordingsWithoutSpeedMassOrLengthAreRefused) {
  TempDir tmp;
  const fs::path ok = tmp / "ok.csv", nospeed = tmp / "nospeed.csv", nomass = tmp / "nomass.csv",
                 shortrec = tmp / "short.csv";
  write_text(ok, recording_text(2.5, {"speed_rpm = 10", "bed_mass_kg = 0.015"}));
  write_text(nospeed, recording_text(2.5, {"bed_mass_kg = 0.015"}));
  write_text(nomass, recording_text(2.5, {"speed_rpm = 20"}));
  // The scenario's band starts at 2 Hz: the record-length SE needs two 0.5 s blocks; 0.8 s has one.
  write_text(shortrec, recording_text(0.8, {"speed_rpm = 20", "bed_mass_kg = 0.015"}));
  expect_refused("--recordings " + ok.string(), "--recordings: give recordings at two speeds or more", tmp, 4);
  expect_refused("--recordings " + ok.string() + "," + nospeed.string(), nospeed.string() + ": no drum speed", tmp, 4);
  expect_refused("--recordings " + ok.string() + "," + nomass.string(), nomass.string() + ": no bed mass", tmp, 4);
  write_text(nomass, recording_text(2.5, {"speed_rpm = 20", "bed_mass_kg = 0.015kg"}));
  expect_refused("--recordings " + ok.string() + "," + nomass.string(),
                 nomass.string() + ": '# bed_mass_kg = 0.015kg' must be a finite number > 0 (kg)", tmp, 4);
  expect_refused("--recordings " + ok.string() + "," + shortrec.string(),
                 shortrec.string() + ": 0.8 s is too short for the band", tmp, 4);
  expect_refused("--recordings " + ok.string() + "," + ok.string() + " --rpm 10", "--rpm: 1 speeds for 2 recordings",
                 tmp, 4);
  expect_refused("--recordings " + ok.string() + "," + ok.string(), "are both at 10 rpm", tmp, 4);
}

TEST(CalibrateCli, ReusingTheRunsOfAnotherScenarioIsRefusedBeforeAnythingIsWritten) {
  TempDir tmp;
  fs::create_directories(tmp / "old");
  write_text(tmp / "old" / "calibration_request.json", R"({"scenario_text": "[run]\nseed = 3\n", "set": []})");
  expect_refused("--target-rsd 10:2,20:3 --reuse-runs " + (tmp / "old").string(),
                 "--reuse-runs " + (tmp / "old").string() + ": that calibration's scenario text or --set items differ",
                 tmp, 1);
  expect_refused("--target-rsd 10:2,20:3 --reuse-runs " + (tmp / "none").string(), "no calibration_request.json there",
                 tmp, 1);
}

TEST(CalibrateCli, ATargetNoKReachesIsAWarningWithTheNearestAchievable) {
  TempDir tmp;
  // 2 K values x 2 speeds, one seed, no second batch: 4 tiny runs. RSD 50 / 60 % is far above any bed's.
  const auto r = run_vgdr("calibrate " + kScenario + " --target-rsd 10:50,20:60 --k-range 1:12 --design-points 2 "
                          "--refine-points 0 --seeds 1 --jobs 2 --quiet --out " + (tmp / "cal").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* rpm : {"10", "20"}) {
    const std::string w = std::string("vgdr: warning: target RSD at ") + rpm + " rpm (--target-rsd) ";
    EXPECT_NE(r.output.find(w), std::string::npos) << r.output;
  }
  EXPECT_NE(r.output.find("is above what any K in [1, 12] gives: the nearest achievable is "), std::string::npos)
      << r.output;
  const auto j = vgdr::testing::read_json(tmp / "cal" / "calibration.json");
  EXPECT_EQ(j["runs"].size(), 4u);
  EXPECT_EQ(j["warnings"].size(), 2u);
  EXPECT_TRUE(j["fitted"]["bond_number"]["hi_open"].get<bool>()) << j["fitted"].dump();  // pushed to the top end
  EXPECT_EQ(j["fitted"]["bond_number"]["best"].get<double>(), 12.0);
}

// kScenario with its material preset replaced: `preset` is "avicel_ph102" (the same settings as PH101's
// but for K, names and paper values) or "regular_lactose" (another density and wall friction).
fs::path with_preset(const TempDir& tmp, const std::string& preset) {
  std::string text = read_text(kScenario);
  const std::string from = "preset = \"avicel_ph101\"";
  text.replace(text.find(from), from.size(), "preset = \"" + preset + "\"");
  const fs::path file = tmp / (preset + ".toml");
  write_text(file, text);
  return file;
}

TEST(CalibrateCli, TheRunsOfAnotherPowderWithTheSameSettingsAreReusedAndAreTheSameRuns) {
  TempDir tmp;
  const std::string design = " --target-rsd 10:2,20:3.5 --k-range 1:12 --design-points 2 --refine-points 0 --seeds 1 "
                             "--jobs 2 --quiet --out ";
  const auto ph101 = run_vgdr("calibrate " + kScenario + design + (tmp / "ph101").string());
  ASSERT_EQ(ph101.exit_code, 0) << ph101.output;
  const fs::path ph102_file = with_preset(tmp, "avicel_ph102");
  const auto ph102 = run_vgdr("calibrate " + ph102_file.string() + design + (tmp / "ph102").string() +
                              " --reuse-runs " + (tmp / "ph101").string());
  ASSERT_EQ(ph102.exit_code, 0) << ph102.output;
  EXPECT_NE(ph102.output.find("differs from this one's only in names, descriptions and paper values"),
            std::string::npos) << ph102.output;
  EXPECT_NE(ph102.output.find("reused 4 finished runs of earlier calibrations"), std::string::npos) << ph102.output;
  // The reused run is the run PH102's scenario makes: the same record but for the header's names.
  const auto fresh = run_vgdr("run " + ph102_file.string() + " --rpm 20 --seed 5 --set material.bond_number=12 "
                              "--quiet --out " + (tmp / "fresh").string());
  ASSERT_EQ(fresh.exit_code, 0) << fresh.output;
  auto data_lines = [](const fs::path& record) {
    std::string text = read_text(record), out;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
      if (line.rfind('#', 0) != 0) out += line + "\n";
    return out;
  };
  EXPECT_EQ(data_lines(tmp / "fresh" / "record.csv"), data_lines(tmp / "ph102" / "K12_rpm20.0_seed5" / "record.csv"));
  EXPECT_NE(read_text(tmp / "fresh" / "record.csv"), read_text(tmp / "ph102" / "K12_rpm20.0_seed5" / "record.csv"))
      << "the header names the powder";

  const auto lactose = run_vgdr("calibrate " + with_preset(tmp, "regular_lactose").string() + design +
                                (tmp / "lactose").string() + " --reuse-runs " + (tmp / "ph101").string());
  EXPECT_NE(lactose.exit_code, 0);
  EXPECT_NE(lactose.output.find("that calibration's runs read other settings than this one's (material."),
            std::string::npos) << lactose.output;
  EXPECT_FALSE(fs::exists(tmp / "lactose")) << "refused before anything is written";
}

}  // namespace
