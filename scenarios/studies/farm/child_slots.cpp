#include "scenarios/studies/farm/child_slots.h"

#include "scenarios/studies/farm/run_farm.h"

#include <sched.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

namespace vgdr::scenarios {
namespace fs = std::filesystem;

namespace {
// The last SIGTERM/SIGINT seen while a TerminationWatch is alive. A signal handler can only reach
// static storage; this flag is the one piece of it, written by the handler, read by the farm loop.
volatile std::sig_atomic_t g_termination_signal = 0;
void record_termination(int sig) { g_termination_signal = sig; }

FarmRunEnd end_of(int status) {
  if (WIFSIGNALED(status)) return {-1, WTERMSIG(status)};
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, 0};
}
}  // namespace

ChildSlots::ChildSlots(fs::path exe, int threads_per_run)
    : exe_(std::move(exe)), threads_(threads_per_run), host_(farm_host_name()) {
  if (threads_ < 1) throw std::invalid_argument("run farm: threads per run must be >= 1");
}

ChildSlots::~ChildSlots() { stop_all(); }

void ChildSlots::start(std::size_t id, const FarmRun& run, int rank) {
  std::ofstream(run.log, std::ios::app) << farm_start_line(run, rank, host_);
  std::vector<std::string> full{exe_.string()};
  full.insert(full.end(), run.args.begin(), run.args.end());
  const std::string log = run.log.string(), threads = std::to_string(threads_);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("run farm: fork failed for run " + run.name);
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) std::_Exit(126);  // the parent died before prctl took effect
    std::FILE* f = std::freopen(log.c_str(), "a", stdout);
    if (f) ::dup2(::fileno(stdout), 2);
    ::setenv("OMP_NUM_THREADS", threads.c_str(), 1);
    std::vector<char*> argv;
    for (const auto& a : full) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  pids_[pid] = id;
}

std::vector<std::pair<std::size_t, FarmRunEnd>> ChildSlots::poll() {
  std::vector<std::pair<std::size_t, FarmRunEnd>> ended;
  for (auto it = pids_.begin(); it != pids_.end();) {
    int status = 0;
    const pid_t r = ::waitpid(it->first, &status, WNOHANG);
    if (r == it->first) {
      ended.push_back({it->second, end_of(status)});
      it = pids_.erase(it);
    } else {
      ++it;
    }
  }
  return ended;
}

std::vector<std::size_t> ChildSlots::running_ids() const {
  std::vector<std::size_t> ids;
  for (const auto& [pid, id] : pids_) ids.push_back(id);
  return ids;
}

void ChildSlots::stop_all() {
  for (const auto& [pid, id] : pids_) ::kill(pid, SIGTERM);
  for (const auto& [pid, id] : pids_) {
    int status = 0;
    ::waitpid(pid, &status, 0);
  }
  pids_.clear();
}

TerminationWatch::TerminationWatch() {
  g_termination_signal = 0;
  std::signal(SIGTERM, record_termination);
  std::signal(SIGINT, record_termination);
}

TerminationWatch::~TerminationWatch() {
  std::signal(SIGTERM, SIG_DFL);
  std::signal(SIGINT, SIG_DFL);
}

std::optional<int> TerminationWatch::received() const {
  if (g_termination_signal == 0) return std::nullopt;
  return static_cast<int>(g_termination_signal);
}

void farm_poll_pause() {
  const timespec pause{0, 20'000'000};
  ::nanosleep(&pause, nullptr);
}

int cores_owned() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace vgdr::scenarios
