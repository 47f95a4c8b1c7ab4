// `vgdr sweep --stop-at-s / --resume`: an interrupted sweep continues to the same results as an
// uninterrupted one, keeps its finished runs, and refuses a changed request or a folder in use.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;

std::string tiny_sweep(const fs::path& out, const std::string& rpm = "15,30") {
  const std::string scen = (fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml").string();
  return "sweep " + scen + " --rpm " + rpm + " --jobs 2 --quiet --set output.vtk_interval_s=0 --out " + out.string();
}

// Tiny scenario: 15 rpm runs 0.2 s of conditioning + 1.2 s, 30 rpm 0.1 s + 1.2 s.
TEST(SweepCli, StoppedTwiceAndResumedEqualsTheUninterruptedSweepAndKeepsFinishedRuns) {
  TempDir tmp;
  ASSERT_EQ(run_vgdr(tiny_sweep(tmp / "whole")).exit_code, 0);

  const fs::path split = tmp / "split", partial = tmp / ".split.partial";
  const auto stop1 = run_vgdr(tiny_sweep(split) + " --stop-at-s 0.5");
  ASSERT_EQ(stop1.exit_code, 3) << stop1.output;
  EXPECT_NE(stop1.output.find("--resume"), std::string::npos) << stop1.output;
  EXPECT_FALSE(fs::exists(split)) << "a stopped sweep commits no results";
  const std::string run15 = "avicel_ph101_rpm15.0_seed5", run30 = "avicel_ph101_rpm30.0_seed5";
  EXPECT_TRUE(fs::exists(partial / (run15 + ".checkpoint") / "run.json"));
  EXPECT_TRUE(fs::exists(partial / (run30 + ".checkpoint") / "run.json"));

  const auto fresh = run_vgdr(tiny_sweep(split));
  EXPECT_EQ(fresh.exit_code, 2) << "an interrupted sweep is never overwritten without --resume";
  EXPECT_NE(fresh.output.find("--resume"), std::string::npos) << fresh.output;
  const auto other = run_vgdr(tiny_sweep(split, "15,20") + " --resume");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.output.find("speeds_rpm"), std::string::npos) << other.output;

  // Second stop after the 30 rpm run's end (1.3 s): it finishes, the 15 rpm run stops again.
  const auto stop2 = run_vgdr(tiny_sweep(split) + " --resume --stop-at-s 1.35");
  ASSERT_EQ(stop2.exit_code, 3) << stop2.output;
  ASSERT_TRUE(fs::exists(partial / run30 / "summary.json"));
  EXPECT_FALSE(fs::exists(partial / (run30 + ".checkpoint")));
  const std::string finished_summary = read_text(partial / run30 / "summary.json");
  const auto finished_time = fs::last_write_time(partial / run30 / "summary.json");

  const auto done = run_vgdr(tiny_sweep(split) + " --resume");
  ASSERT_EQ(done.exit_code, 0) << done.output;
  EXPECT_FALSE(fs::exists(partial));
  EXPECT_EQ(read_text(split / run30 / "summary.json"), finished_summary) << "a finished run is not run again";
  EXPECT_EQ(fs::last_write_time(split / run30 / "summary.json"), finished_time);
  for (const std::string& run : {run15, run30}) {
    EXPECT_EQ(read_text(split / run / "record.csv"), read_text(tmp / "whole" / run / "record.csv")) << run;
  }
  const auto a = read_json(tmp / "whole" / "sweep.json"), b = read_json(split / "sweep.json");
  EXPECT_EQ(a["materials"], b["materials"]);
  ASSERT_EQ(b["runs"].size(), 2u);
  for (const auto& r : b["runs"]) {
    EXPECT_EQ(r["segments"].get<int>(), r["run"].get<std::string>() == run15 ? 3 : 2) << r.dump();
    EXPECT_GT(r["simulation_wall_time_s"].get<double>(), 0.0);
  }
  EXPECT_TRUE(fs::exists(split / "sweep_request.json"));
  EXPECT_FALSE(fs::exists(split / "sweep.lock"));
}

// A finished run whose summary.json is damaged (cut off) stops the sweep with the file's name and how to
// recover, keeps the staging folder, and the sweep completes once that run's folder is deleted.
TEST(SweepCli, ADamagedSummaryOfAFinishedRunIsNamedAndTheRunRunsAgainOnceItsFolderIsDeleted) {
  TempDir tmp;
  const fs::path out = tmp / "s", partial = tmp / ".s.partial";
  ASSERT_EQ(run_vgdr(tiny_sweep(out) + " --stop-at-s 1.35").exit_code, 3);
  const fs::path run30 = partial / "avicel_ph101_rpm30.0_seed5";
  ASSERT_TRUE(fs::exists(run30 / "summary.json"));
  const std::string summary = read_text(run30 / "summary.json"), record = read_text(run30 / "record.csv");
  ASSERT_FALSE(record.empty());
  write_text(run30 / "summary.json", summary.substr(0, summary.size() / 2));

  const auto damaged = run_vgdr(tiny_sweep(out) + " --resume");
  EXPECT_NE(damaged.exit_code, 0);
  EXPECT_NE(damaged.output.find((run30 / "summary.json").string() + ": not valid JSON"), std::string::npos)
      << damaged.output;
  EXPECT_NE(damaged.output.find("delete the run's folder"), std::string::npos) << damaged.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::exists(partial / "avicel_ph101_rpm15.0_seed5" / "summary.json")) << "the other run is kept";

  fs::remove_all(run30);
  const auto done = run_vgdr(tiny_sweep(out) + " --resume");
  ASSERT_EQ(done.exit_code, 0) << done.output;
  EXPECT_EQ(read_text(out / "avicel_ph101_rpm30.0_seed5" / "record.csv"), record) << "the same run again";
}

TEST(SweepCli, ResumeRefusesAFolderInUseAndAChangedScenarioFile) {
  TempDir tmp;
  const fs::path scen = tmp / "tiny.toml", out = tmp / "s", partial = tmp / ".s.partial";
  write_text(scen, read_text(fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml"));
  const std::string cmd = "sweep " + scen.string() + " --rpm 15 --quiet --out " + out.string();
  EXPECT_EQ(run_vgdr(cmd + " --resume").exit_code, 2) << "nothing to resume yet";
  ASSERT_EQ(run_vgdr(cmd + " --stop-at-s 0.05").exit_code, 3);

  {  // a sweep (or an orphaned run of a killed one) still holds the lock
    const int fd = ::open((partial / "sweep.lock").c_str(), O_RDWR);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    const auto busy = run_vgdr(cmd + " --resume --stop-at-s 0.1");
    EXPECT_EQ(busy.exit_code, 2);
    EXPECT_NE(busy.output.find("still working"), std::string::npos) << busy.output;
    ::close(fd);
  }
  const std::string original = read_text(scen);
  write_text(scen, original + "\n# edited\n");
  const auto changed = run_vgdr(cmd + " --resume --stop-at-s 0.1");
  EXPECT_EQ(changed.exit_code, 2);
  EXPECT_NE(changed.output.find("changed since"), std::string::npos) << changed.output;

  write_text(scen, original);
  const auto resumed = run_vgdr(cmd + " --resume --stop-at-s 0.1");
  EXPECT_EQ(resumed.exit_code, 3) << resumed.output;
  EXPECT_TRUE(fs::exists(partial / "avicel_ph101_rpm15.0_seed5.checkpoint" / "run.json"));
}

// A sweep whose runs fail (an unsafe time step let through on purpose: a grain escapes in the fill)
// exits with 1, a failed run's status, naming the runs and their logs; its staging folder is kept.
TEST(SweepCli, ASweepWhoseRunsFailExitsWithOneNamingThem) {
  TempDir tmp;
  const auto r = run_vgdr(tiny_sweep(tmp / "res") + " --set dem.allow_unsafe_timestep=true --set dem.timestep_s=5e-4");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("vgdr: error: sweep: 2 of 2 runs failed (avicel_ph101_rpm15.0_seed5"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("logs in " + (tmp / ".res.partial").string()), std::string::npos) << r.output;
  EXPECT_NE(read_text(tmp / ".res.partial" / "avicel_ph101_rpm15.0_seed5.log").find("escaped the domain box"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(tmp / "res"));
}

}  // namespace
}  // namespace vgdr::testing
