// One run of a study as the run farm executes it: a child `vgdr` process with its own arguments and
// log, and what became of it.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace vgdr::scenarios {

struct FarmRun {
  std::string name;                 // the run's folder name, in messages
  std::vector<std::string> args;    // `vgdr` arguments, without the executable
  std::filesystem::path log;        // stdout and stderr of the run, appended (a resumed run adds to it)
  double cost = 1.0;                // estimated cost (particles x simulated seconds), longest first
};

// How a run ended: its exit code (0 finished, 3 stopped with a checkpoint at --stop-at-s, other:
// failed) or the signal that ended it (then exit_code = -1).
struct FarmRunEnd {
  int exit_code = 0;
  int signal = 0;
  bool finished() const { return exit_code == 0 && signal == 0; }
  bool stopped() const { return exit_code == 3 && signal == 0; }
};

// The end of every run handed to RunFarm::run, in the order of the runs; `rank` is where each ran.
struct FarmOutcome {
  std::vector<FarmRunEnd> ends;
  std::vector<int> ranks;
  int failed() const;
  int stopped() const;
  // "a, b and 2 more": the names of the runs that failed, for an error message.
  std::string failed_names(const std::vector<FarmRun>& runs) const;
};

}  // namespace vgdr::scenarios
