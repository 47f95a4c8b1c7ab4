// The run farm on one machine, with /bin/sh standing in for vgdr (a run's arguments are a shell
// command), and the rules it sizes itself by.
#include "scenarios/studies/farm/run_farm.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <thread>

#include "scenarios/studies/farm/child_slots.h"
#include "scenarios/studies/farm/farm_progress.h"
#include "scenarios/studies/study_runs.h"
#include "tests/scenarios/cli_test_util.h"

namespace vgdr::scenarios {
namespace {
namespace fs = std::filesystem;
using vgdr::testing::read_text;
using vgdr::testing::TempDir;

FarmRun shell_run(const std::string& name, const std::string& command, const TempDir& tmp, double cost) {
  return {name, {"-c", command}, tmp / (name + ".log"), cost};
}

TEST(LocalFarm, RunsEveryRunOnceLongestFirstAndReportsHowEachEnded) {
  TempDir tmp;
  const std::string order = (tmp / "order").string();
  auto appends = [&](const std::string& name, const std::string& then) {
    return "echo " + name + " >> " + order + "; " + then;
  };
  const std::vector<FarmRun> runs{
      shell_run("ok", appends("ok", "exit 0"), tmp, 1.0),
      shell_run("stopped", appends("stopped", "exit 3"), tmp, 4.0),
      shell_run("failed", appends("failed", "exit 1"), tmp, 3.0),
      shell_run("killed", appends("killed", "kill -9 $$"), tmp, 2.0),
      shell_run("threads", appends("threads", "echo OMP=$OMP_NUM_THREADS; exit 0"), tmp, 0.5)};
  FarmSettings s;
  s.jobs = 1;  // one at a time: the start order is the queue's
  s.threads_per_run = 3;
  s.quiet = true;
  const auto farm = make_local_farm("/bin/sh");
  const FarmOutcome out = farm->run(runs, s);
  EXPECT_EQ(read_text(order), "stopped\nfailed\nkilled\nok\nthreads\n");
  ASSERT_EQ(out.ends.size(), 5u);
  EXPECT_TRUE(out.ends[0].finished());
  EXPECT_TRUE(out.ends[1].stopped());
  EXPECT_EQ(out.ends[2].exit_code, 1);
  EXPECT_EQ(out.ends[3].signal, SIGKILL);
  EXPECT_EQ(out.failed(), 2);
  EXPECT_EQ(out.stopped(), 1);
  EXPECT_EQ(out.failed_names(runs), "failed, killed");
  const std::string log = read_text(tmp / "threads.log");
  EXPECT_NE(log.find("vgdr farm: run threads started on rank 0"), std::string::npos) << log;
  EXPECT_NE(log.find("OMP=3"), std::string::npos) << log;
  EXPECT_EQ(farm->describe(), "1 machine, 1 run at once");
}

TEST(LocalFarm, RunsUpToJobsAtOnce) {
  TempDir tmp;
  // Each run waits until both have started: with one slot this would never end, so the test would hang
  // rather than pass (ctest's timeout catches it).
  const std::string a = (tmp / "a").string(), b = (tmp / "b").string();
  const std::vector<FarmRun> runs{
      shell_run("a", "touch " + a + "; while [ ! -e " + b + " ]; do sleep 0.01; done", tmp, 1.0),
      shell_run("b", "touch " + b + "; while [ ! -e " + a + " ]; do sleep 0.01; done", tmp, 1.0)};
  FarmSettings s;
  s.jobs = 2;
  s.quiet = true;
  const FarmOutcome out = make_local_farm("/bin/sh")->run(runs, s);
  EXPECT_EQ(out.failed(), 0);
}

TEST(FarmSizing, SlotsAreJobsOrCoresPerRunThreadsAndBadValuesAreRefused) {
  FarmSettings s;
  s.threads_per_run = 2;
  EXPECT_EQ(farm_slots(s, 16), 8);
  EXPECT_EQ(farm_slots(s, 1), 1);
  s.jobs = 3;
  EXPECT_EQ(farm_slots(s, 16), 3);
  s.jobs = -1;
  EXPECT_THROW(farm_slots(s, 16), std::invalid_argument);
  s.jobs = 0;
  s.threads_per_run = 0;
  EXPECT_THROW(farm_slots(s, 16), std::invalid_argument);
}

TEST(FarmSizing, ThreadsPerRunComeFromTheFlagThenTheScenarioThenOmpNumThreadsThenTheCores) {
  ::unsetenv("OMP_NUM_THREADS");
  EXPECT_EQ(threads_per_run(4, 1, 16), 4);
  EXPECT_EQ(threads_per_run(0, 2, 16), 2);
  EXPECT_EQ(threads_per_run(0, 0, 16), 16);
  ::setenv("OMP_NUM_THREADS", "6", 1);
  EXPECT_EQ(threads_per_run(0, 0, 16), 6);
  ::setenv("OMP_NUM_THREADS", "six", 1);
  EXPECT_EQ(threads_per_run(0, 0, 16), 16);
  ::unsetenv("OMP_NUM_THREADS");
}

TEST(FarmMessages, TheLostRunsAreNamedWithTheirRanksAndHowToContinue) {
  TempDir tmp;
  const std::vector<FarmRun> runs{shell_run("r5", "", tmp, 1), shell_run("r10", "", tmp, 1)};
  const std::string m = lost_runs_message(runs, {{1, 3}}, SIGTERM);
  EXPECT_NE(m.find("signal 15"), std::string::npos) << m;
  EXPECT_NE(m.find("r10 (rank 3)"), std::string::npos) << m;
  EXPECT_EQ(m.find("r5"), std::string::npos) << m;
  EXPECT_NE(m.find("--resume"), std::string::npos) << m;
}

// An MPI launcher kills a rank about a second after its SIGTERM, and a run that writes its checkpoint
// can take longer to stop: the lost runs are written to stderr before the farm waits for its runs.
TEST(FarmStop, NamesTheLostRunsBeforeWaitingForTheRunsToStop) {
  using Clock = std::chrono::steady_clock;
  TempDir tmp;
  const std::string started = (tmp / "started").string();
  ChildSlots runs("/bin/sh", 1);
  runs.start(0, shell_run("slow", "trap 'sleep 2; exit 1' TERM; touch " + started + "; while :; do sleep 0.05; done",
                          tmp, 1), 0);
  for (int i = 0; i < 1000 && !fs::exists(started); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(started)) << read_text(tmp / "slow.log");
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const int saved_stderr = ::dup(2);
  ::dup2(pipe_fds[1], 2);
  ::close(pipe_fds[1]);
  std::string what;
  const Clock::time_point t0 = Clock::now();
  std::thread stopper([&] {
    try {
      end_stopped_farm("runs lost (unfinished): slow (rank 0)", &runs);
    } catch (const FarmInterrupted& e) {
      what = e.what();
    }
  });
  std::string line;
  for (char c = 0; c != '\n' && ::read(pipe_fds[0], &c, 1) == 1;) line += c;
  const double message_after_s = std::chrono::duration<double>(Clock::now() - t0).count();
  stopper.join();
  const double stopped_after_s = std::chrono::duration<double>(Clock::now() - t0).count();
  ::dup2(saved_stderr, 2);
  ::close(saved_stderr);
  ::close(pipe_fds[0]);
  EXPECT_EQ(line, "vgdr: error: runs lost (unfinished): slow (rank 0)\n");
  EXPECT_EQ(what, "runs lost (unfinished): slow (rank 0)");
  EXPECT_LT(message_after_s, 1.0) << "the message waited for the runs to stop";
  EXPECT_GE(stopped_after_s, 1.9) << "the run's 2 s stop was not waited for";
  EXPECT_EQ(runs.running(), 0u);
}

TEST(FarmProgress, TheEtaIsTheRemainingCostAtTheThroughputSoFar) {
  EXPECT_DOUBLE_EQ(farm_eta_s(2.0, 6.0, 10.0), 30.0);
  EXPECT_LT(farm_eta_s(0.0, 6.0, 10.0), 0.0);
  EXPECT_EQ(format_duration(42), "42 s");
  EXPECT_EQ(format_duration(210), "3.5 min");
  EXPECT_EQ(format_duration(7560), "2.1 h");
}

TEST(TerminationWatch, RecordsSigtermInsteadOfDying) {
  const TerminationWatch watch;
  EXPECT_FALSE(watch.received().has_value());
  std::raise(SIGTERM);
  ASSERT_TRUE(watch.received().has_value());
  EXPECT_EQ(*watch.received(), SIGTERM);
}

TEST(RunCostEstimate, IsParticlesTimesSimulatedSecondsSoSlowSpeedsCostMore) {
  Scenario s;
  s.run.kind = "gdr";
  s.run.record_duration_s = 10.0;
  s.run.conditioning_revolutions = 2.0;
  s.run.speed_rpm = 5.0;
  const double slow = run_cost_estimate(s);  // 24 s + 10 s simulated
  s.run.speed_rpm = 20.0;
  const double fast = run_cost_estimate(s);  // 6 s + 10 s
  EXPECT_NEAR(slow / fast, 34.0 / 16.0, 1e-12);
  s.bed.diameter_m /= 2.0;  // 8 x the particles
  EXPECT_NEAR(run_cost_estimate(s) / fast, 8.0, 1e-9);
}

}  // namespace
}  // namespace vgdr::scenarios
