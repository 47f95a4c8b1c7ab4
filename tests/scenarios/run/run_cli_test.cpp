// End-to-end: `vgdr run` on the empty cylinder (rig only) and on a tiny coupled bed + rig scenario.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "tests/scenarios/cli_test_util.h"
#include "coupling/bed_metrics.h"
#include "dsp/recording.h"
#include "scenarios/run/drum_bed.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;

dsp::LoadOptions short_record_options(double min_duration_s) {
  dsp::LoadOptions o;
  o.min_duration_s = min_duration_s;
  return o;
}

TEST(RunCli, EmptyCylinderShowsOnlyStructuralPeaks) {
  TempDir tmp;
  write_text(tmp / "empty.toml",
             "[run]\nkind = \"empty_cylinder\"\nspeed_rpm = 15\nconditioning_revolutions = 0.1\n"
             "record_duration_s = 20\n");
  const auto r = run_vgdr("run " + (tmp / "empty.toml").string() + " --quiet --out " + (tmp / "res").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = read_json(tmp / "res" / "summary.json");
  bool wobble = false, mode = false, vibration = false;
  for (const auto& p : s["peaks"]) {
    const double f = p["frequency_hz"].get<double>();
    wobble = wobble || std::abs(f - 0.5) < 0.06;  // 2 cycles per revolution at 15 rpm
    mode = mode || (f > 17 && f < 23);
    vibration = vibration || std::abs(f - 180) < 0.2;
  }
  EXPECT_TRUE(wobble && mode && vibration) << s["peaks"].dump();
  // The same three lines and the motor's torque ripple, searched for by name around the rig's own frequencies (labelled in spectrum.png).
  const auto& lines = s["expected_lines"];
  ASSERT_EQ(lines.size(), 4u) << s.dump();
  EXPECT_EQ(lines[0]["name"], "frame mode");
  EXPECT_NEAR(lines[0]["expected_hz"].get<double>(), s["rig"]["mode_frequency_hz"].get<double>(), 1e-9);
  EXPECT_NEAR(lines[0]["frequency_hz"].get<double>(), 20.0, 3.0);
  EXPECT_EQ(lines[1]["name"], "vibration");
  EXPECT_NEAR(lines[1]["frequency_hz"].get<double>(), 180.0, 0.2);
  EXPECT_EQ(lines[2]["name"], "wobble");
  EXPECT_NEAR(lines[2]["expected_hz"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(lines[2]["frequency_hz"].get<double>(), 0.5, 0.06);
  EXPECT_EQ(lines[3]["name"], "commutator ripple");  // 24 segments x gear ratio 80 x 15 rpm / 60
  EXPECT_NEAR(lines[3]["frequency_hz"].get<double>(), 480.0, 0.1);
  EXPECT_TRUE(fs::exists(tmp / "res" / "record.csv"));
}

TEST(RunCli, EmptyDrumControlOfABedScenarioIsRebalancedNotSaturated) {
  // The default scenario chooses its counterweight for the bed; its empty-drum control
  // (--kind empty_cylinder, as filter-study runs it) must re-balance for the empty drum.
  TempDir tmp;
  const std::string src = VGDR_SOURCE_DIR;
  const auto r = run_vgdr("run " + src + "/scenarios/default.toml --kind empty_cylinder --quiet --out " +
                          (tmp / "res").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = read_json(tmp / "res" / "summary.json");
  EXPECT_EQ(s["rig"]["saturated_samples"].get<double>(), 0.0);
  EXPECT_GT(s["filtered"]["sd"].get<double>(), 0.0);
  EXPECT_GT(s["rig"]["counterweight_mass_kg"].get<double>(), 0.0);
}

TEST(RunCli, TinyCoupledRunWritesRecordTruthSummaryPlotsAndVtk) {
  TempDir tmp;
  const fs::path scen = fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml";
  const auto r = run_vgdr("run " + scen.string() + " --quiet --out " + (tmp / "res").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path res = tmp / "res";
  for (const char* f : {"record.csv", "summary.json", "spectrum.png", "signal.png", "truth_vs_filtered.png",
                        "filtered.csv", "spectrum.csv"}) {
    EXPECT_TRUE(fs::exists(res / f)) << f;
  }
  EXPECT_TRUE(fs::exists(res / "vtk" / "particles_000000.vtk"));
  EXPECT_TRUE(fs::exists(res / "vtk" / "walls_000000.vtk"));
  const auto s = read_json(res / "summary.json");
  EXPECT_GT(s["bed"]["particles"].get<int>(), 100);
  EXPECT_LT(s["bed"]["max_overlap_over_diameter"].get<double>(), 0.05);
  EXPECT_EQ(s["rsd_reference"]["kind"], "bed_weight");
  EXPECT_GT(s["rsd_percent"].get<double>(), 0.0);
  EXPECT_NEAR(s["coupling"]["axial_scale"].get<double>(), 1.0, 1e-9);
  // The bed at the end of the run (for the hopper's drum-bed fill): every particle, in the drum.
  const scenarios::DrumBed bed = scenarios::read_drum_bed_csv(res / "bed_final.csv");
  EXPECT_EQ(bed.grains.size(), s["bed"]["particles"].get<std::size_t>());
  EXPECT_EQ(bed.material(), "avicel_ph101");
  EXPECT_EQ(bed.meta.at("drum_axis"), "+y");
  EXPECT_EQ(bed.meta.at("time_s"), "1.4");  // 0.05 rev at 15 rpm + 1.2 s record
  // The dilation's reference: the settled bed's solid fraction = solid volume / (the pixel-count area of
  // the t = 0 snapshot, cell = one diameter, x the drum length 1 cm).
  {
    std::ifstream vtk(res / "vtk" / "particles_000000.vtk");
    std::string word;
    while (vtk >> word && word != "POINTS") {}
    std::size_t n = 0;
    vtk >> n >> word;
    std::vector<double> x(n), z(n);
    double y = 0.0;
    for (std::size_t i = 0; i < n; ++i) vtk >> x[i] >> y >> z[i];
    ASSERT_TRUE(vtk) << "could not read the t = 0 snapshot";
    ASSERT_EQ(n, bed.grains.size());
    const double solid_m3 = double(n) * 4.0 / 3.0 * std::numbers::pi * 0.002 * 0.002 * 0.002;
    const double phi = solid_m3 / (coupling::occupied_area_m2(x, z, 0.004) * 0.01);
    EXPECT_NEAR(s["bed"]["settled_solid_fraction"].get<double>(), phi, 1e-9);
    EXPECT_GT(phi, 0.3);
    EXPECT_LT(phi, 0.7);
  }
  for (const auto& g : bed.grains) {
    EXPECT_DOUBLE_EQ(g.radius_m, 0.002);
    EXPECT_LT(std::hypot(g.x_m, g.z_m), 0.045 - 0.002 + 1e-4);  // inside the 9 cm drum
    EXPECT_LT(std::abs(g.y_m), 0.005);
  }
  // The record is a recording like a real one, with the truth channels beside it.
  const dsp::Recording rec = dsp::load_recording(res / "record.csv", short_record_options(1.0));
  EXPECT_NEAR(rec.duration_s(), 1.2, 1e-9);
  bool has_com = false, has_moi = false;
  for (const auto& [name, v] : rec.extra_channels) {
    has_com = has_com || name == "truth_com_x_m";
    has_moi = has_moi || name == "truth_moment_of_inertia_kg_m2";
  }
  EXPECT_TRUE(has_com && has_moi);
  // Re-analysing the written record gives the same SD as the run's own summary.
  const auto a = run_vgdr("analyze " + (res / "record.csv").string() + " --band 1:5 --bed-mass-kg " +
                          std::to_string(s["bed"]["mass_kg"].get<double>()) + " --out " + (tmp / "re").string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const auto s2 = read_json(tmp / "re" / "summary.json");
  EXPECT_NEAR(s2["filtered"]["sd"].get<double>(), s["filtered"]["sd"].get<double>(),
              1e-9 * s["filtered"]["sd"].get<double>());
  // The run knows its rig's lines; a recording alone does not.
  ASSERT_TRUE(s.contains("expected_lines"));
  EXPECT_EQ(s["expected_lines"][0]["name"], "frame mode");
  EXPECT_EQ(s["expected_lines"][0]["search_hz"].size(), 2u);
  EXPECT_FALSE(s2.contains("expected_lines"));
}

// At 7 rpm the conditioning (0.05 rev = 0.428571 s) is not a whole number of 0.5 ms coupling
// intervals; the run snaps it up to the grid (0.4290 s) instead of waiting for a time it can never
// reach (it used to spin forever there).
TEST(RunCli, ConditioningOffTheCouplingGridIsSnappedUpAndTheRunEnds) {
  TempDir tmp;
  const fs::path scen = fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml";
  const auto r = run_vgdr("run " + scen.string() + " --rpm 7 --quiet --set output.vtk_interval_s=0 --out " +
                          (tmp / "res").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = read_json(tmp / "res" / "summary.json");
  EXPECT_NEAR(s["scenario"]["conditioning_s"].get<double>(), 0.429, 1e-12);
  EXPECT_NEAR(s["scenario"]["record_duration_s"].get<double>(), 1.2, 1e-9);
}

// No conditioning: the record starts at t = 0 with the settled bed, whose dilation snapshot is due at
// once (this once stopped the run: "the coupled simulation did not advance at t = 0").
TEST(RunCli, NoConditioningRecordsFromTheStart) {
  TempDir tmp;
  const fs::path scen = fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml";
  const auto r = run_vgdr("run " + scen.string() + " --quiet --set run.conditioning_revolutions=0 --set "
                          "run.record_duration_s=0.5 --set analysis.band_lo_hz=2 --set output.vtk_interval_s=0 --out " +
                          (tmp / "res").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = read_json(tmp / "res" / "summary.json");
  EXPECT_EQ(s["scenario"]["conditioning_s"].get<double>(), 0.0);
  EXPECT_NEAR(s["record_length_s"].get<double>(), 0.5, 1e-9);
  EXPECT_TRUE(std::isfinite(s["bed"]["dilation_percent"].get<double>()));
}

TEST(RunCli, SameSeedSameResult) {
  TempDir tmp;
  const fs::path scen = fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml";
  ASSERT_EQ(run_vgdr("run " + scen.string() + " --quiet --out " + (tmp / "a").string()).exit_code, 0);
  ASSERT_EQ(run_vgdr("run " + scen.string() + " --quiet --out " + (tmp / "b").string()).exit_code, 0);
  EXPECT_EQ(read_text(tmp / "a" / "record.csv"), read_text(tmp / "b" / "record.csv"));
}

TEST(RunCli, MismatchedBedAndRigIsRefused) {
  TempDir tmp;
  write_text(tmp / "bad.toml", "[run]\nkind = \"gdr\"\n[rig]\npreset = \"paper_gdr\"\n[drum]\ndiameter_m = 0.09\n");
  const auto r = run_vgdr("check " + (tmp / "bad.toml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("does not fit"), std::string::npos) << r.output;
}

TEST(RunCli, PeriodicSliceLongerThanTheRigsDrumIsRefused) {
  // A 2 cm slice of the bench-scale rig's 1 cm drum would scale the bed's wrench by 0.5.
  TempDir tmp;
  write_text(tmp / "bad.toml", "[run]\nkind = \"gdr\"\n[rig]\npreset = \"bench_scale\"\n[drum]\ndiameter_m = 0.09\n"
                               "length_m = 0.02\nperiodic = true\n");
  const auto r = run_vgdr("check " + (tmp / "bad.toml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("longer than the rig's drum"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace vgdr::testing

namespace vgdr::testing {
namespace {

// summary.json without what may differ between a split and a whole run: the timings.
nlohmann::json summary_without_timing(const fs::path& run) {
  nlohmann::json s = read_json(run / "summary.json");
  s.erase("timing");
  return s;
}

// The VTK snapshots of a results folder: file name -> contents.
std::map<std::string, std::string> vtk_files(const fs::path& run) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(run / "vtk")) files[e.path().filename().string()] = read_text(e.path());
  return files;
}

TEST(RunCli, CheckpointResumeIsBitIdenticalToAnUninterruptedRun) {
  TempDir tmp;
  const std::string scen = (std::filesystem::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml").string();
  ASSERT_EQ(run_vgdr("run " + scen + " --quiet --out " + (tmp / "whole").string()).exit_code, 0);
  // Stops off the progress and dilation grid (0.61 s, 1.03 s) and one on a VTK snapshot time (0.5 s).
  for (const std::string stop_s : {"0.61", "1.03"}) {
    const std::string first = "run " + scen + " --quiet --out " + (tmp / ("split" + stop_s)).string();
    const auto stop = run_vgdr(first + " --stop-at-s " + stop_s);
    ASSERT_EQ(stop.exit_code, 3) << stop.output;
  }
  ASSERT_EQ(run_vgdr("run --quiet --resume " + (tmp / "split0.61").string() + " --stop-at-s 1.03").exit_code, 3);
  const auto stop = run_vgdr("run " + scen + " --quiet --out " + (tmp / "split").string() + " --stop-at-s 0.5");
  ASSERT_EQ(stop.exit_code, 3) << stop.output;
  EXPECT_TRUE(std::filesystem::exists(tmp / "split.checkpoint" / "engine.bin"));
  EXPECT_FALSE(std::filesystem::exists(tmp / "split")) << "an interrupted run leaves no results folder";
  for (const std::string run : {"split", "split0.61", "split1.03"}) {
    const auto resumed = run_vgdr("run --quiet --resume " + (tmp / run).string());
    ASSERT_EQ(resumed.exit_code, 0) << run << ": " << resumed.output;
    EXPECT_EQ(read_text(tmp / "whole" / "record.csv"), read_text(tmp / run / "record.csv")) << run;
    EXPECT_EQ(summary_without_timing(tmp / "whole"), summary_without_timing(tmp / run)) << run;
    const auto vtk = vtk_files(tmp / run);
    EXPECT_EQ(vtk.size(), 8u) << run << ": particles and walls at t = 0, 0.5, 1.0 s and the end";
    EXPECT_TRUE(vtk == vtk_files(tmp / "whole")) << run << ": the VTK snapshots differ from the whole run's";
    EXPECT_FALSE(std::filesystem::exists(tmp / (run + ".checkpoint"))) << "a completed run removes its checkpoint";
    EXPECT_FALSE(std::filesystem::exists(tmp / (run + ".checkpoint-vtk"))) << "its snapshots moved into the results";
  }
  EXPECT_EQ(read_json(tmp / "split0.61" / "summary.json")["timing"]["segments"].get<int>(), 3);
}

// A killed segment may have written snapshots after its last checkpoint; the resumed run removes and
// rewrites them, so the results hold exactly the snapshots of an uninterrupted run.
TEST(RunCli, ResumeReplacesTheSnapshotsWrittenAfterTheCheckpoint) {
  TempDir tmp;
  const std::string scen = (std::filesystem::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml").string();
  ASSERT_EQ(run_vgdr("run " + scen + " --quiet --out " + (tmp / "whole").string()).exit_code, 0);
  ASSERT_EQ(run_vgdr("run " + scen + " --quiet --out " + (tmp / "split").string() + " --stop-at-s 0.7").exit_code, 3);
  ASSERT_TRUE(fs::exists(tmp / "split.checkpoint-vtk" / "particles_000001.vtk"));
  write_text(tmp / "split.checkpoint-vtk" / "particles_000002.vtk", "written by a killed segment");
  write_text(tmp / "split.checkpoint-vtk" / "walls_000002.vtk", "written by a killed segment");
  ASSERT_EQ(run_vgdr("run --quiet --resume " + (tmp / "split").string()).exit_code, 0);
  EXPECT_TRUE(vtk_files(tmp / "split") == vtk_files(tmp / "whole"));
}

// --resume continues the run under the settings it was started with, or not at all.
TEST(RunCli, ResumeRefusesAChangedScenarioAndOverrides) {
  TempDir tmp;
  const std::string tiny = read_text(fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml");
  write_text(tmp / "s.toml", tiny);
  const std::string no_vtk = " --set output.vtk_interval_s=0";
  ASSERT_EQ(run_vgdr("run " + (tmp / "s.toml").string() + no_vtk + " --quiet --out " + (tmp / "r").string() +
                     " --stop-at-s 0.3").exit_code, 3);
  const std::vector<std::string> extras = {" --rpm 10", " --seed 7", " --set run.seed=7",
                                          " --out " + (tmp / "q").string(), " --material glass_beads",
                                          " " + (tmp / "s.toml").string()};
  for (const std::string& extra : extras) {
    const auto r = run_vgdr("run --quiet --resume " + (tmp / "r").string() + extra);
    EXPECT_NE(r.exit_code, 0) << extra;
    EXPECT_NE(r.output.find("--resume"), std::string::npos) << extra << ": " << r.output;
  }
  std::string changed = tiny;
  const auto at = changed.find("speed_rpm = 15.0");
  ASSERT_NE(at, std::string::npos);
  changed.replace(at, std::string("speed_rpm = 15.0").size(), "speed_rpm = 10.0");
  write_text(tmp / "s.toml", changed);
  const auto r = run_vgdr("run --quiet --resume " + (tmp / "r").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("has changed since it was started"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("run.speed_rpm = 15"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("run.speed_rpm = 10"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(tmp / "r.checkpoint" / "run.json")) << "the refusal keeps the checkpoint";
  EXPECT_FALSE(fs::exists(tmp / "r"));
  write_text(tmp / "s.toml", tiny);  // restored: the run continues
  const auto ok = run_vgdr("run --quiet --resume " + (tmp / "r").string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

TEST(RunCli, StopAndResumeAreRefusedForAnEmptyCylinderAndABadStopTime) {
  TempDir tmp;
  const std::string ec = (fs::path(VGDR_SOURCE_DIR) / "scenarios" / "empty_cylinder.toml").string();
  const auto r = run_vgdr("run " + ec + " --quiet --stop-at-s 1 --out " + (tmp / "e").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("has no checkpoints"), std::string::npos) << r.output;
  const auto neg = run_vgdr("run " + ec + " --quiet --stop-at-s -1 --out " + (tmp / "e").string());
  EXPECT_NE(neg.exit_code, 0);
  EXPECT_NE(neg.output.find("value -1 is not a number > 0"), std::string::npos) << neg.output;
  EXPECT_FALSE(fs::exists(tmp / "e"));
}

// Without --quiet the run reports simulated time, rates and an ETA on stderr (into a file: a line a
// minute and the last one at the end).
TEST(RunCli, ProgressLineGivesSimulatedTimeRatesAndEta) {
  TempDir tmp;
  const std::string scen = (fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml").string();
  const auto r = run_vgdr("run " + scen + " --set output.vtk_interval_s=0 --out " + (tmp / "p").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto line = r.output.find("vgdr: t = 1.40 / 1.40 s (recording)");
  ASSERT_NE(line, std::string::npos) << r.output;
  const std::string last = r.output.substr(line, r.output.find('\n', line) - line);
  EXPECT_NE(last.find(" steps/s "), std::string::npos) << last;
  EXPECT_NE(last.find(" particle-steps/s "), std::string::npos) << last;
  EXPECT_NE(last.find("ETA 0s"), std::string::npos) << last;
  const auto quiet = run_vgdr("run " + scen + " --quiet --set output.vtk_interval_s=0 --out " + (tmp / "q").string());
  EXPECT_EQ(quiet.output.find("vgdr: t = "), std::string::npos) << quiet.output;
}

// "--out DIR/" names the folder DIR, not a path inside it.
TEST(RunCli, OutWithATrailingSlashWritesThatFolder) {
  TempDir tmp;
  const std::string ec = (fs::path(VGDR_SOURCE_DIR) / "scenarios" / "empty_cylinder.toml").string();
  const auto r = run_vgdr("run " + ec + " --quiet --set run.record_duration_s=12 --out " + (tmp / "e").string() + "/");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(tmp / "e" / "summary.json"));
  for (const auto& e : fs::directory_iterator(tmp / "e")) {
    EXPECT_NE(e.path().filename().string().rfind(".", 0), 0u) << "staging folder left inside: " << e.path();
  }
  const auto again = run_vgdr("run " + ec + " --quiet --set run.record_duration_s=12 --out " + (tmp / "e").string() + "/");
  ASSERT_EQ(again.exit_code, 0) << again.output;  // replaces the earlier results
  EXPECT_TRUE(fs::exists(tmp / "e" / "summary.json"));
}

// A kill between the two renames that replace a checkpoint leaves the previous one as
// "<run>.checkpoint.old" (and maybe a half-written "<run>.checkpoint.tmp"): --resume uses it.
TEST(RunCli, ResumeRecoversTheCheckpointOfAKillDuringACheckpointWrite) {
  TempDir tmp;
  const std::string scen = (std::filesystem::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml").string();
  const std::string no_vtk = " --set output.vtk_interval_s=0";
  ASSERT_EQ(run_vgdr("run " + scen + no_vtk + " --quiet --out " + (tmp / "whole").string()).exit_code, 0);
  ASSERT_EQ(run_vgdr("run " + scen + no_vtk + " --quiet --out " + (tmp / "split").string() + " --stop-at-s 0.3").exit_code, 3);
  std::filesystem::rename(tmp / "split.checkpoint", tmp / "split.checkpoint.old");
  std::filesystem::create_directories(tmp / "split.checkpoint.tmp");
  write_text(tmp / "split.checkpoint.tmp" / "engine.bin", "half written");
  const auto resumed = run_vgdr("run --quiet --resume " + (tmp / "split").string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(read_text(tmp / "whole" / "record.csv"), read_text(tmp / "split" / "record.csv"));
  const auto s = read_json(tmp / "split" / "summary.json");
  EXPECT_EQ(s["timing"]["segments"].get<int>(), 2);
  EXPECT_GT(s["timing"]["simulation_cpu_time_s"].get<double>(), 0.0);
}

// The exit status tells a failed run from bad input: a bed that blows up (an unsafe time step let
// through on purpose: a grain escapes during the fill) is a failed run, 1, with the DEM's reason and
// an existing results folder untouched; a time step the coupling cannot use is bad input, 2, before
// any work.
TEST(RunCli, AFailedRunExitsWithOneAndBadInputWithTwo) {
  TempDir tmp;
  const fs::path scen = fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml", res = tmp / "res";
  fs::create_directories(res);
  write_text(res / "kept.txt", "an earlier result");
  const std::string common = "run " + scen.string() + " --quiet --set analysis.band_lo_hz=2 --set run.record_duration_s=0.5"
                             " --set output.vtk_interval_s=0 --set dem.allow_unsafe_timestep=true --out " + res.string();
  const auto failed = run_vgdr(common + " --set dem.timestep_s=5e-4");
  EXPECT_EQ(failed.exit_code, 1) << failed.output;
  EXPECT_NE(failed.output.find("vgdr: error: DEM run stopped at step"), std::string::npos) << failed.output;
  EXPECT_NE(failed.output.find("escaped the domain box"), std::string::npos) << failed.output;
  const auto bad = run_vgdr(common + " --set dem.timestep_s=1e-3");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("must be a whole number of DEM steps"), std::string::npos) << bad.output;
  EXPECT_EQ(read_text(res / "kept.txt"), "an earlier result");
  std::vector<std::string> entries;
  for (const auto& e : fs::directory_iterator(tmp.path())) entries.push_back(e.path().filename().string());
  EXPECT_EQ(entries, std::vector<std::string>{"res"}) << "no staging folder or checkpoint is left";
}

}  // namespace
}  // namespace vgdr::testing
