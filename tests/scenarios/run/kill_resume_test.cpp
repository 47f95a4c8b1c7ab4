// Power cuts: a checkpointed `vgdr run` and a `vgdr sweep` are SIGKILLed (the whole process group,
// child runs included) at pseudo-random moments drawn from a fixed seed, several times, and resumed
// until done; the final records are byte for byte those of an uninterrupted run
// (docs/reliability-faults.md, "Kill and resume").
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The tiny scenario with a 0.5 s record (band 2-5 Hz), a checkpoint every 0.02 s of simulated time
// (35 in a run) and no VTK output (the records are what is compared): a few seconds per run.
const std::vector<std::string> kCheckpointed = {
    "--quiet", "--set", "run.record_duration_s=0.5", "--set", "analysis.band_lo_hz=2", "--set",
    "output.vtk_interval_s=0", "--set", "output.checkpoint_interval_s=0.02"};
// How many times each command is killed before it is let run to its end.
constexpr int kKills = 4;
// The kill moments after each (re)start, as fractions of the uninterrupted command's wall time (the
// run's kills after its first come after its next checkpoint instead, KillPlan::progress_stamp): early
// ones land in the fill and settle (no checkpoint yet: the command starts again), later ones between
// and during checkpoints. Their sum stays below one run, so (at a steady machine speed) every start is
// killed until the last.
constexpr double kEarliestKillFraction = 0.05, kLatestKillFraction = 0.2;
constexpr std::uint32_t kKillSeed = 29;

std::string tiny_scenario() { return (fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml").string(); }

// Starts VGDR_BINARY with `args` in a process group of its own (output into `log`); returns its pid.
pid_t start_vgdr(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all{VGDR_BINARY};  // built before the fork: the child only calls exec
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log_file = log.string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const int fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  if (pid > 0) ::setpgid(pid, pid);  // also here, so that the group exists before any kill
  return pid;
}

// Every process whose parent chain leads to `root` (read from /proc while they are stopped).
std::vector<pid_t> descendants(pid_t root) {
  std::vector<std::pair<pid_t, pid_t>> parent_of;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "stat");
    std::string stat;
    std::getline(in, stat);
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    parent_of.emplace_back(static_cast<pid_t>(std::stol(name)), ppid);
  }
  std::set<pid_t> found{root};
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& [pid, ppid] : parent_of) {
      if (found.count(ppid) && found.insert(pid).second) grew = true;
    }
  }
  found.erase(root);
  return {found.begin(), found.end()};
}

// A power cut: the group is frozen, then it and every descendant (also one that left the group) is
// SIGKILLed; reaps `pid`.
void power_cut(pid_t pid) {
  ::kill(-pid, SIGSTOP);
  const std::vector<pid_t> children = descendants(pid);
  ::kill(-pid, SIGKILL);
  for (const pid_t c : children) ::kill(c, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
}

struct Outcome {
  bool finished = false;  // exited by itself
  int exit_code = -1;
};

// Waits for `pid` until `deadline`; SIGKILLs it (power_cut) if it is still running then.
Outcome wait_or_kill(pid_t pid, Clock::time_point deadline) {
  while (Clock::now() < deadline) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return {true, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  power_cut(pid);
  return {};
}

Outcome wait_until_done(pid_t pid) { return wait_or_kill(pid, Clock::time_point::max()); }

// How a command is killed: the seeded draws, the uninterrupted command's wall time, and what happened.
struct KillPlan {
  double reference_s = 0.0;
  std::mt19937 rng{kKillSeed};
  int kills = 0, fresh_starts = 0, resumes = 0;
  // Optional: a stamp of the command's saved progress (e.g. its checkpoint's time). When given, every
  // kill after the first waits until the stamp changed since the (re)start and then comes at a random
  // moment within `after_progress_s`: between and during the following checkpoint writes.
  std::function<std::string()> progress_stamp;
  double after_progress_s = 0.0;
};

// Polls `pid` until `done()` or its exit; the exit if it came first.
std::optional<Outcome> wait_for(pid_t pid, const std::function<bool()>& done) {
  while (!done()) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return Outcome{true, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return std::nullopt;
}

// Runs a command to its end with kKills power cuts first, resuming after each (`next_args()` says
// how); returns the exit code of the last start. The first kill comes kEarliest..kLatestKillFraction
// of the reference time after the start; the later ones likewise, or (with progress_stamp) after
// the next saved progress.
template <class NextArgs, class Check>
int run_with_power_cuts(KillPlan& plan, const fs::path& log, NextArgs next_args, Check after_kill) {
  std::uniform_real_distribution<double> fraction(kEarliestKillFraction, kLatestKillFraction), unit(0.0, 1.0);
  for (;;) {
    const std::vector<std::string> args = next_args(plan);
    const std::string stamp = plan.progress_stamp ? plan.progress_stamp() : std::string();
    const pid_t pid = start_vgdr(args, log);
    if (pid <= 0) return -1;
    if (plan.kills >= kKills) return wait_until_done(pid).exit_code;
    double delay_s = fraction(plan.rng) * plan.reference_s;
    if (plan.kills > 0 && plan.progress_stamp) {
      if (const auto exited = wait_for(pid, [&] { return plan.progress_stamp() != stamp; })) return exited->exit_code;
      delay_s = unit(plan.rng) * plan.after_progress_s;
    }
    const auto delay = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(delay_s));
    const Outcome o = wait_or_kill(pid, Clock::now() + delay);
    if (o.finished) return o.exit_code;
    ++plan.kills;
    after_kill();
  }
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(PowerCut, KilledCheckpointedRunResumesToTheUninterruptedRecord) {
  TempDir tmp;
  const fs::path whole = tmp / "whole", cut = tmp / "cut", log = tmp / "cut.log";
  const auto t0 = Clock::now();
  ASSERT_EQ(wait_until_done(start_vgdr(with({"run", tiny_scenario(), "--out", whole.string()}, kCheckpointed),
                                       tmp / "whole.log")).exit_code, 0)
      << read_text(tmp / "whole.log");
  KillPlan plan;
  plan.reference_s = std::chrono::duration<double>(Clock::now() - t0).count();

  const fs::path checkpoint = fs::path(cut.string() + ".checkpoint");
  // The checkpoint's simulated time; a checkpoint every 0.02 s of the 0.7 s the run simulates.
  plan.progress_stamp = [&] {
    std::ifstream in(checkpoint / "run.json");
    std::string text;
    std::getline(in, text, '\0');
    const auto at = text.find("\"time_s\"");
    return at == std::string::npos ? std::string() : text.substr(at, 40);
  };
  plan.after_progress_s = 1.5 * plan.reference_s * 0.02 / 0.7;
  const auto next_args = [&](KillPlan& p) {
    // A kill before the first checkpoint leaves nothing to resume: start again (the fresh run
    // replaces what the killed one left); a kill while a checkpoint is replaced leaves the previous
    // one as ".old", which --resume takes.
    if (fs::exists(checkpoint / "run.json") || fs::exists(fs::path(checkpoint.string() + ".old") / "run.json")) {
      ++p.resumes;
      return std::vector<std::string>{"run", "--quiet", "--resume", cut.string()};
    }
    ++p.fresh_starts;
    return with({"run", tiny_scenario(), "--out", cut.string()}, kCheckpointed);
  };
  const auto after_kill = [&] {
    EXPECT_FALSE(fs::exists(cut)) << "a killed run left a results folder that looks complete, after kill "
                                  << plan.kills;
  };
  const int code = run_with_power_cuts(plan, log, next_args, after_kill);
  ASSERT_EQ(code, 0) << read_text(log);
  std::printf("vgdr run: %d power cuts; %d fresh starts, %d resumes; reference %.1f s\n", plan.kills,
              plan.fresh_starts, plan.resumes, plan.reference_s);
  EXPECT_GE(plan.kills, 2) << "the run ended before it was killed several times";
  EXPECT_GE(plan.resumes, 1) << "no kill came after a checkpoint";
  const std::string a = read_text(whole / "record.csv"), b = read_text(cut / "record.csv");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "record.csv differs after " << plan.kills << " power cuts";
  EXPECT_EQ(read_text(whole / "bed_final.csv"), read_text(cut / "bed_final.csv"));
  EXPECT_FALSE(fs::exists(checkpoint)) << "a finished run removes its checkpoint";
  for (const auto& e : fs::directory_iterator(tmp.path())) {
    const std::string name = e.path().filename().string();
    EXPECT_NE(name.rfind(".cut.", 0), 0u) << "left over from a killed segment: " << name;
  }
}

// Flags relied on: `vgdr sweep SCENARIO --rpm A,B --jobs 2 --set ... --out DIR [--resume]`, the sweep's
// staging folder ".DIR.partial" (whether there is anything to resume) and its run folders
// <material>_rpm<A>_seed<seed>/record.csv.
TEST(PowerCut, KilledSweepResumesToTheUninterruptedRecords) {
  TempDir tmp;
  const fs::path whole = tmp / "whole", cut = tmp / "cut", log = tmp / "cut.log";
  const std::vector<std::string> sweep = with({"sweep", tiny_scenario(), "--rpm", "15,30", "--jobs", "2"}, kCheckpointed);
  const auto t0 = Clock::now();
  ASSERT_EQ(wait_until_done(start_vgdr(with(sweep, {"--out", whole.string()}), tmp / "whole.log")).exit_code, 0)
      << read_text(tmp / "whole.log");
  KillPlan plan;
  plan.reference_s = std::chrono::duration<double>(Clock::now() - t0).count();

  const fs::path partial = tmp / ".cut.partial";
  const auto next_args = [&](KillPlan& p) {
    if (fs::exists(partial)) {
      ++p.resumes;
      return with(sweep, {"--out", cut.string(), "--resume"});
    }
    ++p.fresh_starts;
    return with(sweep, {"--out", cut.string()});
  };
  const auto after_kill = [&] {
    EXPECT_FALSE(fs::exists(cut)) << "a killed sweep left a results folder that looks complete, after kill "
                                  << plan.kills;
  };
  const int code = run_with_power_cuts(plan, log, next_args, after_kill);
  ASSERT_EQ(code, 0) << read_text(log);
  std::printf("vgdr sweep: %d power cuts; %d fresh starts, %d resumes; reference %.1f s\n", plan.kills,
              plan.fresh_starts, plan.resumes, plan.reference_s);
  EXPECT_GE(plan.kills, 2) << "the sweep ended before it was killed several times";
  EXPECT_GE(plan.resumes, 1) << "no kill came after the sweep's folder was made";
  for (const std::string run : {"avicel_ph101_rpm15.0_seed5", "avicel_ph101_rpm30.0_seed5"}) {
    const std::string a = read_text(whole / run / "record.csv"), b = read_text(cut / run / "record.csv");
    ASSERT_FALSE(a.empty()) << run;
    EXPECT_TRUE(a == b) << run << ": record.csv differs after " << plan.kills << " power cuts";
  }
  EXPECT_FALSE(fs::exists(partial));
  for (const auto& e : fs::directory_iterator(tmp.path())) {
    const std::string name = e.path().filename().string();
    EXPECT_NE(name.rfind(".cut.", 0), 0u) << "left over from a killed sweep: " << name;
  }
}

}  // namespace
}  // namespace vgdr::testing
