// `mpirun -np P vgdr sweep ...`: the run farm over real Open MPI ranks (oversubscribed on CI's two
// cores). The records do not depend on P or on MPI; a killed rank ends the job naming the runs lost and
// the same command plus --resume, with or without MPI, finishes them to the same bytes; ranks running
// different binaries are refused before any run starts.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <thread>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;

#ifdef VGDR_MPIEXEC
const std::vector<std::string> kRuns{"avicel_ph101_rpm15.0_seed5", "avicel_ph101_rpm20.0_seed5",
                                     "avicel_ph101_rpm30.0_seed5"};

// Three tiny runs (about 150 grains of 4 mm, 1 s records) with checkpoints every 0.2 s simulated.
std::string sweep_args(const fs::path& out) {
  const std::string scen = (fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml").string();
  return "sweep " + scen + " --rpm 15,20,30 --threads-per-run 1 --quiet --set output.vtk_interval_s=0 "
         "--set run.record_duration_s=1 --set bed.fill_fraction=0.15 --set output.checkpoint_interval_s=0.2 --out " +
         out.string();
}

// `mpirun --oversubscribe -np P <vgdr> ARGS` (the launcher refuses root without the two variables).
CommandResult run_mpi(int ranks, const std::string& args) {
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  return run_command(std::string(VGDR_MPIEXEC) + " --oversubscribe -np " + std::to_string(ranks) + " " +
                     std::string(VGDR_BINARY) + " " + args);
}

void expect_same_records(const fs::path& a, const fs::path& b) {
  for (const std::string& run : kRuns) {
    const std::string ra = read_text(a / run / "record.csv");
    ASSERT_FALSE(ra.empty()) << a / run;
    EXPECT_EQ(ra, read_text(b / run / "record.csv")) << run << " differs between " << a << " and " << b;
  }
}

// How many times the farm started a run: the start lines in its log.
int starts(const fs::path& log) {
  const std::string text = read_text(log);
  int n = 0;
  for (std::size_t at = text.find("vgdr farm: run "); at != std::string::npos; at = text.find("vgdr farm: run ", at + 1)) ++n;
  return n;
}

TEST(MpiFarm, OneTwoAndFourRanksGiveTheRecordsOfOneMachineAndStartEveryRunOnce) {
  TempDir tmp;
  const auto local = run_vgdr(sweep_args(tmp / "local") + " --jobs 2");
  ASSERT_EQ(local.exit_code, 0) << local.output;
  for (int p : {1, 2, 4}) {
    const fs::path out = tmp / ("np" + std::to_string(p));
    const auto r = run_mpi(p, sweep_args(out));
    ASSERT_EQ(r.exit_code, 0) << "np " << p << ": " << r.output;
    expect_same_records(tmp / "local", out);
    for (const std::string& run : kRuns) EXPECT_EQ(starts(out / (run + ".log")), 1) << p << " " << run;
    EXPECT_EQ(read_json(out / "sweep.json")["farm"], std::to_string(p) + " MPI ranks on 1 host") << p;
    // Four one-slot ranks for three runs: one rank is spare, exits cleanly and says so.
    if (p == 4) {
      EXPECT_NE(r.output.find("no run left for this rank (3 runs, 4 ranks)"), std::string::npos) << r.output;
    }
  }
}

// The pid of the rank that started a run, from the farm's start line in the run's log
// ("started on rank R (host H, pid P)"; "" until then).
std::string rank_pid(const fs::path& log, int rank) {
  const std::string text = read_text(log);
  const std::size_t line = text.find("started on rank " + std::to_string(rank) + " (host ");
  if (line == std::string::npos) return "";
  const std::size_t pid = text.find(", pid ", line);
  const std::size_t end = pid == std::string::npos ? pid : text.find(')', pid);
  if (end == std::string::npos) return "";
  return text.substr(pid + 6, end - (pid + 6));
}

TEST(MpiFarm, AKilledRankEndsTheJobNamingTheLostRunsAndResumeWithOrWithoutMpiFinishesThemIdentically) {
  TempDir tmp;
  ASSERT_EQ(run_vgdr(sweep_args(tmp / "whole") + " --jobs 2").exit_code, 0);
  const fs::path out = tmp / "killed", partial = tmp / ".killed.partial";
  CommandResult killed;
  std::thread job([&] { killed = run_mpi(3, sweep_args(out)); });
  std::string pid, victim;
  for (int i = 0; i < 6000 && pid.empty(); ++i) {  // up to 60 s for rank 1 to start its run
    for (const std::string& run : kRuns) {
      if (const std::string p = rank_pid(partial / (run + ".log"), 1); !p.empty()) {
        pid = p;
        victim = run;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_FALSE(pid.empty()) << "rank 1 never started a run";
  ::kill(std::stoi(pid), SIGKILL);
  job.join();
  EXPECT_NE(killed.exit_code, 0) << killed.output;
  EXPECT_NE(killed.output.find("runs lost"), std::string::npos) << killed.output;
  EXPECT_NE(killed.output.find(victim + " (rank 1)"), std::string::npos) << killed.output;
  EXPECT_FALSE(fs::exists(out)) << "an interrupted sweep commits no results";

  // Continued without MPI up to t = 0.5 s (exit 3: stopped with checkpoints), then under 2 MPI ranks.
  const auto stop = run_vgdr(sweep_args(out) + " --resume --stop-at-s 0.5");
  ASSERT_EQ(stop.exit_code, 3) << stop.output;
  const auto done = run_mpi(2, sweep_args(out) + " --resume");
  ASSERT_EQ(done.exit_code, 0) << done.output;
  expect_same_records(tmp / "whole", out);
}

TEST(MpiFarm, TheHopperMatrixOnTwoRanksWritesTheTablesOfOneMachine) {
  TempDir tmp;
  const std::string args = "hopper-matrix --quiet --materials glass_beads,avicel_ph101 --angles 60 --orifices-in 0.75,1 "
                           "--scenario " + (fs::path(VGDR_SOURCE_DIR) / "bench" / "identity" / "hopper_lattice.toml").string();
  const auto local = run_vgdr(args + " --out " + (tmp / "local").string());
  ASSERT_EQ(local.exit_code, 0) << local.output;
  const auto mpi = run_mpi(2, args + " --out " + (tmp / "mpi").string());
  ASSERT_EQ(mpi.exit_code, 0) << mpi.output;
  for (const char* f : {"regimes.csv", "cells.csv", "regimes.md", "run_0/discharge.csv", "run_3/discharge.csv"}) {
    EXPECT_FALSE(read_text(tmp / "local" / f).empty()) << f;
    EXPECT_EQ(read_text(tmp / "local" / f), read_text(tmp / "mpi" / f)) << f;
  }
  int on_rank_1 = 0;
  for (int j = 0; j < 4; ++j) on_rank_1 += !rank_pid(tmp / "mpi" / ("run_" + std::to_string(j) + ".log"), 1).empty();
  EXPECT_GT(on_rank_1, 0) << "rank 1 ran none of the cells";
}

TEST(MpiFarm, RanksWithDifferentBinariesAreRefusedBeforeAnyRunStarts) {
  TempDir tmp;
  const fs::path other = tmp / "vgdr-other";
  fs::copy_file(VGDR_BINARY, other);
  { std::ofstream(other, std::ios::app) << '\n'; }  // same program, other bytes
  fs::permissions(other, fs::perms::owner_all);
  const std::string args = sweep_args(tmp / "mixed");
  const auto r = run_mpi(1, args + " : -np 1 " + other.string() + " " + args);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("rank 1 on "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("runs a different vgdr binary than rank 0"), std::string::npos) << r.output;
  for (const std::string& run : kRuns) EXPECT_EQ(starts(tmp / ".mixed.partial" / (run + ".log")), 0) << run;
}
#else
TEST(MpiFarm, NeedsMpi) { GTEST_SKIP() << "vgdr was built without MPI (libopenmpi-dev): the MPI farm tests do not run"; }
#endif

}  // namespace
}  // namespace vgdr::testing
