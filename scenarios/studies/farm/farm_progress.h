// The progress lines of a farm (rank 0 only): one per finished run, with an overall ETA from the
// cost estimates and the throughput so far.
#pragma once
#include <chrono>
#include <string>
#include <vector>

#include "scenarios/studies/farm/farm_run.h"

namespace vgdr::scenarios {

// The ETA [s] of the runs not finished yet, when finished runs of total cost `done_cost` took
// `elapsed_s` of wall time and `remaining_cost` is left: remaining / (done / elapsed). Nothing
// (a negative value) before the first run finished or when no time passed.
double farm_eta_s(double done_cost, double remaining_cost, double elapsed_s);

// "42 s", "3.5 min", "2.1 h".
std::string format_duration(double seconds);

class FarmProgress {
 public:
  FarmProgress(const std::vector<FarmRun>& runs, bool quiet);
  // Reports run `i` ended as `end` on `rank` (a line on stderr unless quiet).
  void ended(std::size_t i, const FarmRunEnd& end, int rank);
  void started(std::size_t i, int rank);

 private:
  const std::vector<FarmRun>& runs_;
  bool quiet_;
  std::size_t n_ended_ = 0;
  double done_cost_ = 0.0, remaining_cost_ = 0.0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace vgdr::scenarios
