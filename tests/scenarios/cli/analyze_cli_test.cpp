// End-to-end tests of `vgdr analyze`, `vgdr flow-index` and `vgdr demo-recording`.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "tests/scenarios/cli_test_util.h"
#include "scenarios/cli/commands.h"
#include "rig/rsd_references.h"
#include "rig/statics.h"
#include "scenarios/schema/bed_schema.h"
#include "scenarios/schema/scenario.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;

// Golden file: tests/data/golden/analyze_demo_seed7.json. Regenerate after an intended change with
//   VGDR_UPDATE_GOLDEN=1 ctest --test-dir build-test -R Golden
// and review the diff of the numbers in the commit.
TEST(AnalyzeGolden, DemoRecordingSeed7MatchesGoldenNumbers) {
  TempDir tmp;
  const fs::path rec = tmp / "demo.csv";
  ASSERT_EQ(run_vgdr("demo-recording " + rec.string() + " --rpm 10 --duration-s 30 --seed 7").exit_code, 0);
  const auto r = run_vgdr("analyze " + rec.string() + " --bed-mass-kg 2 --out " + (tmp / "res").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto summary = read_json(tmp / "res" / "summary.json");
  nlohmann::json actual = {
      {"sd", summary["filtered"]["sd"]},
      {"variance", summary["filtered"]["variance"]},
      {"rsd_percent", summary["rsd_percent"]},
      {"raw_mean", summary["raw"]["mean"]},
      {"raw_sd", summary["raw"]["sd"]},
      {"n_samples", summary["n_samples"]},
      {"avalanche_count", summary["avalanches"]["count"]},
      {"avalanche_mean_interval_s", summary["avalanches"]["mean_interval_s"]},
      {"top_peak_hz", summary["peaks"][0]["frequency_hz"]},
      {"top_peak_in_band_hz", summary["peaks_in_band"][0]["frequency_hz"]},
  };
  const fs::path golden = fs::path(VGDR_TEST_DATA_DIR) / "golden" / "analyze_demo_seed7.json";
  if (std::getenv("VGDR_UPDATE_GOLDEN")) {
    write_text(golden, actual.dump(2) + "\n");
    GTEST_SKIP() << "golden file rewritten: " << golden;
  }
  ASSERT_TRUE(fs::exists(golden)) << "missing " << golden << " (run with VGDR_UPDATE_GOLDEN=1)";
  const auto expected = read_json(golden);
  constexpr double kRelTol = 1e-9;  // FFTW plans may differ in the last bits across machines
  for (auto it = expected.begin(); it != expected.end(); ++it) {
    ASSERT_TRUE(actual.contains(it.key())) << it.key();
    const double e = it.value().get<double>(), a = actual[it.key()].get<double>();
    EXPECT_NEAR(a, e, kRelTol * std::max(1.0, std::abs(e))) << it.key();
  }
  // The plots and tables exist.
  for (const char* f : {"spectrum.csv", "filtered.csv", "spectrum.png", "signal.png"}) {
    EXPECT_TRUE(fs::exists(tmp / "res" / f)) << f;
  }
}

TEST(AnalyzeCli, FindsStructuralPeaksOfTheDemoRecording) {
  TempDir tmp;
  const fs::path rec = tmp / "demo.csv";
  ASSERT_EQ(run_vgdr("demo-recording " + rec.string() + " --duration-s 20").exit_code, 0);
  ASSERT_EQ(run_vgdr("analyze " + rec.string() + " --out " + (tmp / "res").string()).exit_code, 0);
  const auto summary = read_json(tmp / "res" / "summary.json");
  bool has180 = false;
  for (const auto& p : summary["peaks"]) has180 = has180 || std::abs(p["frequency_hz"].get<double>() - 180.0) < 0.1;
  EXPECT_TRUE(has180);
  // Without --bed-mass-kg the RSD falls back to the raw mean, and says so.
  EXPECT_EQ(summary["rsd_reference"]["kind"], "raw_mean");
  EXPECT_FALSE(summary["warnings"].empty());
}

TEST(AnalyzeCli, LineFlagFindsAndReportsTheRigsOwnLines) {
  TempDir tmp;
  const fs::path rec = tmp / "demo.csv";
  ASSERT_EQ(run_vgdr("demo-recording " + rec.string() + " --duration-s 20 --rpm 10").exit_code, 0);
  const auto r = run_vgdr("analyze " + rec.string() + " --line 'frame mode=20:0.25' --line vibration=180:0.02" +
                          " --line wobble=2/rev --line beyond=1500 --out " + (tmp / "res").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto lines = read_json(tmp / "res" / "summary.json")["expected_lines"];
  ASSERT_EQ(lines.size(), 4u) << lines.dump();
  EXPECT_EQ(lines[0]["name"], "frame mode");
  EXPECT_NEAR(lines[0]["frequency_hz"].get<double>(), 20.0, 2.0);
  EXPECT_NEAR(lines[1]["frequency_hz"].get<double>(), 180.0, 0.1);
  EXPECT_NEAR(lines[2]["expected_hz"].get<double>(), 2.0 * 10.0 / 60.0, 1e-12);  // 2 per revolution at 10 rpm
  EXPECT_NEAR(lines[2]["frequency_hz"].get<double>(), 1.0 / 3.0, 0.06);
  EXPECT_TRUE(lines[3]["frequency_hz"].is_null());  // above Nyquist (1000 Hz): reported as not found
}

TEST(AnalyzeCli, BadLineIsRejectedNamingTheFlagBeforeWork) {
  TempDir tmp;
  const fs::path rec = tmp / "demo.csv";
  ASSERT_EQ(run_vgdr("demo-recording " + rec.string() + " --duration-s 20").exit_code, 0);
  for (const char* bad : {"vibration", "=180", "x=0", "x=-3", "x=abc", "x=180:1.5", "x=180:0", "x=2/rev:nan"}) {
    const auto r = run_vgdr("analyze " + rec.string() + " --line '" + bad + "' --out " + (tmp / "res").string());
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.output.find("--line"), std::string::npos) << bad << ": " << r.output;
    EXPECT_FALSE(fs::exists(tmp / "res")) << bad;
  }
  // A per-revolution line needs the drum speed.
  EXPECT_THROW(scenarios::expected_lines({scenarios::parse_line_spec("wobble=2/rev")}, std::nullopt, "rec.csv"),
               std::invalid_argument);
  const auto fixed = scenarios::expected_lines({scenarios::parse_line_spec("vib=180")}, std::nullopt, "rec.csv");
  ASSERT_EQ(fixed.size(), 1u);
  EXPECT_DOUBLE_EQ(fixed[0].frequency_hz, 180.0);
  EXPECT_DOUBLE_EQ(fixed[0].relative_window, 0.1);
}

TEST(FlowIndexCli, MeanOfTheFourSpeedRsds) {
  TempDir tmp;
  std::string files;
  for (int rpm : {5, 10, 15, 20}) {
    const fs::path rec = tmp / ("demo" + std::to_string(rpm) + ".csv");
    ASSERT_EQ(run_vgdr("demo-recording " + rec.string() + " --duration-s 20 --rpm " + std::to_string(rpm) +
                       " --seed " + std::to_string(rpm))
                  .exit_code,
              0);
    files.append(" ").append(rec.string());
  }
  const auto r = run_vgdr("flow-index" + files + " --bed-mass-kg 2 --out " + (tmp / "fi").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(tmp / "fi" / "flow_index.json");
  double sum = 0.0;
  ASSERT_EQ(j["per_speed"].size(), 4u);
  double se_sq = 0.0;  // 20 s records: two 10 s blocks of the 0.1 Hz band edge, so each has an SE
  for (const auto& s : j["per_speed"]) {
    sum += s["rsd_percent"].get<double>();
    ASSERT_TRUE(s["rsd_se_percent"].is_number()) << s.dump();
    EXPECT_GT(s["rsd_se_percent"].get<double>(), 0.0);
    EXPECT_LT(s["rsd_se_percent"].get<double>(), 0.5 * s["rsd_percent"].get<double>());
    se_sq += std::pow(s["rsd_se_percent"].get<double>(), 2);
    // The two 10 s blocks' RSDs: their mean square is the (exactly two-block) record's RSD squared. The
    // sample rate comes from the time column, a hair below 2000 Hz; it must not cost a sample per block.
    const auto& blocks = s["rsd_block_percent"];
    ASSERT_EQ(blocks.size(), 2u) << s.dump();
    const double ms = (std::pow(blocks[0].get<double>(), 2) + std::pow(blocks[1].get<double>(), 2)) / 2;
    EXPECT_NEAR(std::sqrt(ms), s["rsd_percent"].get<double>(), 1e-9 * s["rsd_percent"].get<double>());
  }
  EXPECT_NEAR(j["flow_index"].get<double>(), sum / 4.0, 1e-12);
  ASSERT_TRUE(j["flow_index_record_se"].is_number());
  EXPECT_NEAR(j["flow_index_record_se"].get<double>(), std::sqrt(se_sq) / 4.0, 1e-12);
  EXPECT_NE(r.output.find("(record-length SE)"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(tmp / "fi" / "sd_vs_rpm.png"));
}

TEST(FlowIndexCli, MissingSpeedIsAnError) {
  TempDir tmp;
  const fs::path rec = tmp / "demo.csv";
  ASSERT_EQ(run_vgdr("demo-recording " + rec.string() + " --duration-s 20 --rpm 7").exit_code, 0);
  const auto r = run_vgdr("flow-index " + rec.string() + " --out " + (tmp / "fi").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("rpm"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "fi"));
}

TEST(AnalyzeCli, BadBandIsRejectedNamingTheFlag) {
  TempDir tmp;
  const fs::path rec = tmp / "demo.csv";
  ASSERT_EQ(run_vgdr("demo-recording " + rec.string() + " --duration-s 20").exit_code, 0);
  const auto r = run_vgdr("analyze " + rec.string() + " --band 5:0.1 --out " + (tmp / "res").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--band"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "res"));
}

TEST(AnalyzeCli, UnwritableOutIsAnErrorBeforeWork) {
  TempDir tmp;
  const fs::path rec = tmp / "demo.csv";
  ASSERT_EQ(run_vgdr("demo-recording " + rec.string() + " --duration-s 20").exit_code, 0);
  write_text(tmp / "a_file", "x");
  const auto r = run_vgdr("analyze " + rec.string() + " --out " + (tmp / "a_file" / "res").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("results folder"), std::string::npos) << r.output;
}

TEST(AnalyzeCli, BadRecordingNamesLineAndLeavesExistingResultsUntouched) {
  TempDir tmp;
  const fs::path good = tmp / "demo.csv";
  ASSERT_EQ(run_vgdr("demo-recording " + good.string() + " --duration-s 20").exit_code, 0);
  const fs::path out = tmp / "res";
  ASSERT_EQ(run_vgdr("analyze " + good.string() + " --out " + out.string()).exit_code, 0);
  write_text(out / "marker.txt", "previous results");

  std::string bad = "time_s,load_N\n";
  for (int i = 0; i < 30000; ++i) bad += std::to_string(i * 0.0005) + "," + (i == 123 ? "nan" : "1.0") + "\n";
  write_text(tmp / "bad.csv", bad);
  const auto r = run_vgdr("analyze " + (tmp / "bad.csv").string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("bad.csv:125"), std::string::npos) << r.output;  // header is line 1
  EXPECT_TRUE(fs::exists(out / "marker.txt")) << "a failed run must not touch the existing results";
  EXPECT_TRUE(fs::exists(out / "summary.json"));

  // A successful run replaces the folder as a whole.
  ASSERT_EQ(run_vgdr("analyze " + good.string() + " --out " + out.string()).exit_code, 0);
  EXPECT_FALSE(fs::exists(out / "marker.txt"));
  int leftovers = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) leftovers += e.path().filename().string().starts_with(".");
  EXPECT_EQ(leftovers, 0) << "no staging folders left behind";
}

TEST(Cli, HelpIsReadable) {
  const auto r = run_vgdr("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("analyze"), std::string::npos);
  EXPECT_NE(r.output.find("flow-index"), std::string::npos);
  const auto a = run_vgdr("analyze --help");
  EXPECT_NE(a.output.find("--band"), std::string::npos);
  EXPECT_NE(a.output.find("--bed-mass-kg"), std::string::npos);
}

// --rsd-reference picks what the RSD is relative to and every summary states it; the RSDs of one record
// are in the inverse ratio of their references (the same band-passed SD).
TEST(AnalyzeCli, RsdReferenceFlagChoosesAndStatesTheReference) {
  TempDir tmp;
  const fs::path rec = tmp / "demo.csv";
  ASSERT_EQ(run_vgdr("demo-recording " + rec.string() + " --duration-s 20").exit_code, 0);
  const std::string slice = std::string(VGDR_SOURCE_DIR) + "/scenarios/full_scale_slice.toml";
  auto summary_with = [&](const std::string& flags, const std::string& name) {
    const auto r = run_vgdr("analyze " + rec.string() + " --bed-mass-kg 2 " + flags + " --out " + (tmp / name).string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return read_json(tmp / name / "summary.json");
  };
  const auto bed = summary_with("", "bed");
  EXPECT_EQ(bed["rsd_reference"]["kind"], "bed_weight");  // the default with a bed mass
  EXPECT_NEAR(bed["rsd_reference"]["value"].get<double>(), 2.0 * 9.80665, 1e-12);
  const double sd = bed["filtered"]["sd"].get<double>();
  const auto mean = summary_with("--rsd-reference load-cell-mean", "mean");
  EXPECT_EQ(mean["rsd_reference"]["kind"], "raw_mean");
  EXPECT_NEAR(mean["rsd_reference"]["value"].get<double>(), mean["raw"]["mean"].get<double>(), 0.0);
  EXPECT_NEAR(mean["rsd_percent"].get<double>(), 100.0 * sd / mean["raw"]["mean"].get<double>(), 1e-9);
  const auto full = summary_with("--rsd-reference load-cell-full-scale --rig-scenario " + slice, "full");
  EXPECT_EQ(full["rsd_reference"]["kind"], "load_cell_full_scale");
  EXPECT_DOUBLE_EQ(full["rsd_reference"]["value"].get<double>(),
                   scenarios::read_scenario(slice).rig.load_cell.range_N);  // the rig preset's 5 lb
  const auto grams = summary_with("--rsd-reference sd-grams", "grams");
  EXPECT_EQ(grams["rsd_reference"]["kind"], "sd_grams");
  EXPECT_NEAR(grams["rsd_percent"].get<double>(), sd / 9.80665 * 1000.0, 1e-9);
  const auto cm3 = summary_with("--rsd-reference sd-cm3 --density-kg-m3 500", "cm3");
  EXPECT_EQ(cm3["rsd_reference"]["kind"], "sd_cm3");
  EXPECT_NEAR(cm3["rsd_percent"].get<double>(), 2.0 * grams["rsd_percent"].get<double>(),
              1e-9 * grams["rsd_percent"].get<double>());  // 500 kg/m3: 2 cm3 per gram
}

TEST(AnalyzeCli, BadRsdReferenceIsRejectedNamingFlagValueAndAllowedSet) {
  TempDir tmp;
  const fs::path rec = tmp / "demo.csv";
  ASSERT_EQ(run_vgdr("demo-recording " + rec.string() + " --duration-s 20").exit_code, 0);
  const std::string out = " --out " + (tmp / "res").string();
  const auto bad = run_vgdr("analyze " + rec.string() + " --rsd-reference volume" + out);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--rsd-reference 'volume': allowed values are bed-weight, load-cell-mean, "
                            "load-cell-full-scale, sd-grams, sd-cm3"),
            std::string::npos)
      << bad.output;
  const auto no_rig = run_vgdr("analyze " + rec.string() + " --rsd-reference load-cell-full-scale" + out);
  EXPECT_EQ(no_rig.exit_code, 2);
  EXPECT_NE(no_rig.output.find("needs --rig-scenario"), std::string::npos) << no_rig.output;
  const auto no_mass = run_vgdr("analyze " + rec.string() + " --rsd-reference bed-weight" + out);
  EXPECT_EQ(no_mass.exit_code, 2);
  EXPECT_NE(no_mass.output.find("needs --bed-mass-kg"), std::string::npos) << no_mass.output;
  const auto no_density = run_vgdr("analyze " + rec.string() + " --rsd-reference sd-cm3" + out);
  EXPECT_EQ(no_density.exit_code, 2);
  EXPECT_NE(no_density.output.find("needs --density-kg-m3"), std::string::npos) << no_density.output;
  EXPECT_FALSE(fs::exists(tmp / "res"));
  EXPECT_THROW(scenarios::parse_rsd_reference("Bed-Weight"), std::invalid_argument);
  EXPECT_EQ(scenarios::parse_rsd_reference("load-cell-mean"), dsp::RsdReference::raw_mean);
}

TEST(FlowIndexCli, StatesItsRsdReference) {
  TempDir tmp;
  std::string files;
  for (int rpm : {5, 10, 15, 20}) {
    const fs::path rec = tmp / ("demo" + std::to_string(rpm) + ".csv");
    ASSERT_EQ(run_vgdr("demo-recording " + rec.string() + " --duration-s 12 --rpm " + std::to_string(rpm)).exit_code,
              0);
    files.append(" ").append(rec.string());
  }
  const auto r = run_vgdr("flow-index" + files + " --rsd-reference sd-grams --out " + (tmp / "fi").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(tmp / "fi" / "flow_index.json");
  EXPECT_EQ(j["rsd_reference"], "sd_grams");
  for (const auto& s : j["per_speed"]) EXPECT_EQ(s["rsd_reference"], "sd_grams");
  EXPECT_NE(r.output.find("RSD relative to sd_grams"), std::string::npos) << r.output;
  const auto bad = run_vgdr("flow-index" + files + " --rsd-reference x --out " + (tmp / "bad").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--rsd-reference 'x'"), std::string::npos) << bad.output;
}

// `vgdr rsd-references` prints what rig::rsd_reference_loads gives for the scenario's rig and each
// preset's bed at the scenario's fill.
TEST(RsdReferencesCli, PrintsTheRigsCandidateReferencesPerMaterial) {
  const std::string slice = std::string(VGDR_SOURCE_DIR) + "/scenarios/full_scale_slice.toml";
  const auto r = run_vgdr("rsd-references " + slice + " --materials fast_flo_lactose,avicel_ph101");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  const scenarios::Scenario sc = scenarios::read_scenario(slice);
  ASSERT_EQ(j["materials"].size(), 2u);
  const auto& m = j["materials"][1];
  EXPECT_EQ(m["material"], "avicel_ph101");
  const double mass = rig::fill_bed_mass_kg(sc.rig.drum, sc.bed.fill_fraction,
                                            scenarios::load_material_preset("avicel_ph101").bulk_density_kg_m3);
  EXPECT_DOUBLE_EQ(m["bed_mass_kg"].get<double>(), mass);
  const Eigen::Vector3d com =
      rig::settled_bed_com_m(rig::drum_mass_properties(sc.rig.drum).inner_radius_m, sc.bed.fill_fraction);
  const rig::RsdReferenceLoads l =
      rig::rsd_reference_loads(sc.rig, mass, com, *sc.run.counterweight_preload_fraction);
  const auto& refs = m["references"];
  ASSERT_EQ(refs.size(), 8u);
  EXPECT_DOUBLE_EQ(refs[0]["reference_N"].get<double>(), l.bed_weight_N);
  EXPECT_DOUBLE_EQ(refs[1]["reference_N"].get<double>(), l.load_cell_mean_N);
  EXPECT_DOUBLE_EQ(refs[2]["reference_N"].get<double>(), l.load_cell_no_counterweight_N);
  EXPECT_DOUBLE_EQ(refs[3]["reference_N"].get<double>(), l.load_cell_full_scale_N);
  EXPECT_DOUBLE_EQ(refs[5]["reference_N"].get<double>(), l.bed_share_N);
  EXPECT_DOUBLE_EQ(refs[1]["factor_from_bed_weight"].get<double>(), l.bed_weight_N / l.load_cell_mean_N);
  const auto bad = run_vgdr("rsd-references " + slice + " --preload 1.5");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--preload"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace vgdr::testing
