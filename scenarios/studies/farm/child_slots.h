// Child `vgdr` processes of the run farm on this machine (or this rank): started with their log and
// thread count, polled without blocking, and never outliving the process that started them.
#pragma once
#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/studies/farm/farm_run.h"

namespace vgdr::scenarios {

class ChildSlots {
 public:
  // `threads_per_run` >= 1: OMP_NUM_THREADS of every child.
  ChildSlots(std::filesystem::path vgdr_executable, int threads_per_run);
  ChildSlots(const ChildSlots&) = delete;
  ChildSlots& operator=(const ChildSlots&) = delete;
  // Kills (SIGTERM) every child still running and reaps it.
  ~ChildSlots();

  // Starts `run` (its `vgdr` arguments, output appended to its log after farm_start_line naming
  // `rank`) under the caller's `id`. A child gets SIGKILL when the process that started it dies (a
  // killed rank leaves no run behind that could write into a folder a resumed farm uses).
  void start(std::size_t id, const FarmRun& run, int rank);
  // The children that ended since the last call, without waiting.
  std::vector<std::pair<std::size_t, FarmRunEnd>> poll();
  std::size_t running() const { return pids_.size(); }
  // The ids of the children still running.
  std::vector<std::size_t> running_ids() const;
  // Sends SIGTERM to every child still running and waits for them.
  void stop_all();

 private:
  std::filesystem::path exe_;
  int threads_;
  std::string host_;
  std::map<pid_t, std::size_t> pids_;
};

// Installs SIGTERM/SIGINT handlers that only record the signal, so a farm loop can stop its runs and
// say which were lost; restores the previous handlers on destruction.
class TerminationWatch {
 public:
  TerminationWatch();
  TerminationWatch(const TerminationWatch&) = delete;
  TerminationWatch& operator=(const TerminationWatch&) = delete;
  ~TerminationWatch();
  // The signal received since construction, if any.
  std::optional<int> received() const;
};

// Sleeps the farm loops' poll interval (20 ms): short against a run, long enough not to take a core.
void farm_poll_pause();

// The cores this process may run on (its CPU affinity), at least 1.
int cores_owned();

}  // namespace vgdr::scenarios
