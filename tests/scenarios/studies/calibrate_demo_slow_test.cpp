// The demo of `vgdr calibrate` on a tiny bed (tests/data/tiny_calibration.toml): recordings made by
// `vgdr run` at a known K (5 and 10 rpm, seed 50, which no calibration run uses); the calibration,
// killed after its first finished runs and continued with --resume, recovers that K within its
// stated 68 % interval; the preset it writes loads as a material preset; calibration.json lists every
// run. Label slow (~1-2 min on 2 cores).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "dsp/format.h"
#include "tests/scenarios/cli_test_util.h"

namespace {
using vgdr::testing::read_json;
using vgdr::testing::read_text;
using vgdr::testing::run_command;
using vgdr::testing::run_vgdr;
using vgdr::testing::TempDir;
using vgdr::testing::write_text;
namespace fs = std::filesystem;

constexpr double kTrueK = 6.0;

TEST(CalibrateDemo, RecoversTheKOfItsRecordingsWithinTheIntervalAfterAKillAndResume) {
  TempDir tmp;
  const std::string scenario = std::string(VGDR_TEST_DATA_DIR) + "/tiny_calibration.toml";
  // 5 and 10 rpm: since the bed starts in the rig's pose (no start-up jolt, issue 29) the tiny bed's
  // RSD at 15 and 20 rpm barely moves with K over 1-12 (seeds 1, 2: 2.3-4.1 % at 15 rpm at every K),
  // while at 10 rpm it rises from 1.1-1.7 % (K = 1) to 3.6-4.3 % (K = 12).
  for (const char* rpm : {"5", "10"}) {
    const auto r = run_vgdr("run " + scenario + " --rpm " + rpm + " --seed 50 --set material.bond_number=6 --quiet --out " +
                            (tmp / ("rec" + std::string(rpm))).string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const std::string out = (tmp / "cal").string();
  const std::string calibrate = std::string(VGDR_BINARY) + " calibrate " + scenario + " --recordings " +
                                (tmp / "rec5" / "record.csv").string() + "," + (tmp / "rec10" / "record.csv").string() +
                                " --k-range 1:12 --design-points 4 --refine-points 2 --seeds 2 --jobs 2 --out " + out;
  // Killed (its whole process group, child runs included) once two runs have finished.
  const fs::path partial = tmp / ".cal.partial";
  const auto killed = run_command("bash -c 'setsid " + calibrate + " --quiet > " + (tmp / "first.log").string() +
                                  " 2>&1 & p=$!; for i in $(seq 1200); do [ $(ls " + partial.string() +
                                  "/*/summary.json 2>/dev/null | wc -l) -ge 2 ] && break; sleep 0.1; done; kill -KILL -- -$p; "
                                  "wait $p; exit 0'");
  ASSERT_EQ(killed.exit_code, 0) << killed.output;
  ASSERT_TRUE(fs::exists(partial / "calibration_request.json")) << read_text(tmp / "first.log");
  ASSERT_FALSE(fs::exists(out)) << "the killed calibration wrote no results";

  const auto r = run_command(calibrate + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("vgdr: kept finished run "), std::string::npos) << r.output;
  const auto j = read_json(fs::path(out) / "calibration.json");
  const auto& K = j["fitted"]["bond_number"];
  const double lo = K["lo_68"].get<double>(), hi = K["hi_68"].get<double>(), best = K["best"].get<double>();
  EXPECT_LE(lo, kTrueK) << j["fitted"].dump();
  EXPECT_GE(hi, kTrueK) << j["fitted"].dump();
  EXPECT_LT(hi - lo, 12.0 - 1.0) << "the interval is narrower than the design range: " << j["fitted"].dump();
  EXPECT_GE(best, lo);
  EXPECT_LE(best, hi);
  // 4 design points + 2 refined, 2 speeds, 2 seeds; every target has its residual.
  EXPECT_EQ(j["runs"].size(), 24u);
  ASSERT_EQ(j["residuals"].size(), 2u);
  EXPECT_NE(j["residuals"][0]["source"].get<std::string>().find("rec5"), std::string::npos);
  EXPECT_TRUE(fs::exists(fs::path(out) / "rsd_vs_K.dat"));

  // The preset loads: a scenario beside a materials/ folder holding it, checked by `vgdr check`.
  const fs::path dir = tmp / "use";
  fs::create_directories(dir / "materials");
  fs::copy_file(fs::path(out) / "calibrated_material.toml", dir / "materials" / "calibrated_material.toml");
  std::string text = read_text(scenario);
  text.replace(text.find("preset = \"avicel_ph101\""), std::string("preset = \"avicel_ph101\"").size(),
               "preset = \"calibrated_material\"");
  write_text(dir / "with_calibrated.toml", text);
  const auto check = run_vgdr("check " + (dir / "with_calibrated.toml").string());
  EXPECT_EQ(check.exit_code, 0) << check.output;
  const std::string preset = read_text(dir / "materials" / "calibrated_material.toml");
  EXPECT_NE(preset.find("# Fitted: bond_number K = "), std::string::npos) << preset;
  EXPECT_NE(preset.find("vgdr calibrate"), std::string::npos) << preset;
  EXPECT_NE(preset.find("bond_number = " + vgdr::format_number(best)), std::string::npos) << preset;
}

TEST(CalibrateDemo, KAndFrictionReusingTheKOnlyRunsStayInTheDesignBoxWithTheirIntervals) {
  TempDir tmp;
  const std::string scenario = std::string(VGDR_TEST_DATA_DIR) + "/tiny_calibration.toml";
  // First K alone at the scenario's friction (mu_s_pp 0.3, mu_d_pp 0.2): 3 K x 2 speeds, 6 runs.
  const fs::path k_only = tmp / "k";
  const auto k = run_vgdr("calibrate " + scenario + " --target-rsd 10:2,20:3.5 --k-range 1:12 --design-points 3 "
                          "--refine-points 0 --seeds 1 --jobs 2 --quiet --out " + k_only.string());
  ASSERT_EQ(k.exit_code, 0) << k.output;
  const fs::path out = tmp / "cal";
  // Then 3 K x 3 mu_s_pp x 2 speeds, one seed, no second batch: 18 runs, of which the 6 at mu_s_pp 0.3
  // (mu_d_pp 0.3 - 0.1 = 0.2, the scenario's) are the K-only calibration's and are copied, not run.
  const auto r = run_vgdr("calibrate " + scenario + " --fit mu_pp --target-rsd 10:2,20:3.5 --target-dilation-percent 1.5 "
                          "--k-range 1:12 --design-points 3 --mu-points 3 --seeds 1 --refine-points 0 --jobs 2 --quiet "
                          "--reuse-runs " + k_only.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("reused 6 finished runs of earlier calibrations"), std::string::npos) << r.output;
  const auto reused = read_json(out / "calibration.json")["reused_runs"];
  ASSERT_EQ(reused.size(), 6u) << reused.dump();
  for (const auto& e : reused) {
    EXPECT_NE(e["run"].get<std::string>().find("_mu0.3_"), std::string::npos) << e.dump();
    EXPECT_EQ(e["copied_from"].get<std::string>().find("_mu"), std::string::npos) << e.dump();
    EXPECT_TRUE(fs::exists(out / e["run"].get<std::string>() / "reused_from.txt")) << e.dump();
  }
  // A reused run is the same run: the design point run afresh with its overrides spelled out gives the
  // same record, byte for byte.
  const std::string name = reused[0]["run"].get<std::string>();  // "K<k>_mu0.3_rpm<r>_seed<s>"
  const std::string K = name.substr(1, name.find("_mu") - 1);
  const std::string rpm = name.substr(name.find("_rpm") + 4, name.find("_seed") - name.find("_rpm") - 4);
  const std::string seed = name.substr(name.find("_seed") + 5);
  const auto fresh = run_vgdr("run " + scenario + " --rpm " + rpm + " --seed " + seed + " --set material.bond_number=" +
                              K + " --set material.mu_s_pp=0.3 --set material.mu_d_pp=0.2 --quiet --out " +
                              (tmp / "fresh").string());
  ASSERT_EQ(fresh.exit_code, 0) << fresh.output;
  EXPECT_EQ(read_text(tmp / "fresh" / "record.csv"), read_text(out / name / "record.csv")) << name;

  const auto j = read_json(out / "calibration.json");
  EXPECT_EQ(j["runs"].size(), 18u);
  const auto& mu = j["fitted"]["mu_s_pp"];
  const double best = mu["best"].get<double>();
  EXPECT_GE(best, 0.3);
  EXPECT_LE(best, 0.9);
  EXPECT_LE(mu["lo_68"].get<double>(), best);
  EXPECT_GE(mu["hi_68"].get<double>(), best);
  ASSERT_EQ(j["residuals"].size(), 3u);  // two speeds and the dilation
  EXPECT_EQ(j["residuals"][2]["what"], "dilation");
  EXPECT_EQ(j["fit"]["chi2_profile_mu_s_pp"].size(), j["fit"]["chi2_profile_K"].size());
  const std::string preset = read_text(out / "calibrated_material.toml");
  EXPECT_NE(preset.find("mu_s_pp = " + vgdr::format_number(best) + "\n"), std::string::npos) << preset;
  const std::string key = "\nmu_d_pp = ";  // the key's line, not the comment that states the rule
  const auto mu_d_at = preset.find(key);
  ASSERT_NE(mu_d_at, std::string::npos) << preset;
  EXPECT_NEAR(std::stod(preset.substr(mu_d_at + key.size())), best - 0.1, 1e-8) << preset;  // mu_d = mu_s - 0.1
}

}  // namespace
