#include "scenarios/studies/farm/farm_progress.h"

#include <cstdio>
#include <iostream>

#include "dsp/format.h"

namespace vgdr::scenarios {

double farm_eta_s(double done_cost, double remaining_cost, double elapsed_s) {
  if (done_cost <= 0.0 || elapsed_s <= 0.0) return -1.0;
  return remaining_cost * elapsed_s / done_cost;
}

std::string format_duration(double s) {
  char b[32];
  if (s < 90.0) {
    std::snprintf(b, sizeof b, "%.0f s", s);
  } else if (s < 5400.0) {
    std::snprintf(b, sizeof b, "%.1f min", s / 60.0);
  } else {
    std::snprintf(b, sizeof b, "%.1f h", s / 3600.0);
  }
  return b;
}

FarmProgress::FarmProgress(const std::vector<FarmRun>& runs, bool quiet) : runs_(runs), quiet_(quiet) {
  for (const FarmRun& r : runs) remaining_cost_ += r.cost;
}

void FarmProgress::started(std::size_t i, int rank) {
  if (quiet_) return;
  std::cerr << "vgdr: started " << runs_[i].name << " on rank " << rank << " (log: " << runs_[i].log.string() << ")\n";
}

void FarmProgress::ended(std::size_t i, const FarmRunEnd& end, int rank) {
  ++n_ended_;
  done_cost_ += runs_[i].cost;
  remaining_cost_ -= runs_[i].cost;
  if (!end.finished() && !end.stopped()) {
    std::cerr << "vgdr: run " << runs_[i].name << " on rank " << rank << " failed ("
              << (end.signal ? "signal " + std::to_string(end.signal) : "exit code " + std::to_string(end.exit_code))
              << "); see " << runs_[i].log.string() << '\n';
  }
  if (quiet_) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::cerr << "vgdr: " << (end.stopped() ? "stopped " : end.finished() ? "finished " : "ended ") << runs_[i].name
            << " on rank " << rank << " (" << n_ended_ << "/" << runs_.size() << ", " << format_duration(elapsed)
            << " so far";
  const double eta = farm_eta_s(done_cost_, remaining_cost_, elapsed);
  if (n_ended_ < runs_.size() && eta >= 0.0) std::cerr << ", ETA " << format_duration(eta);
  std::cerr << ")\n";
}

}  // namespace vgdr::scenarios
