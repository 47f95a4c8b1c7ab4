#include "scenarios/studies/farm/run_farm.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>

#include "dsp/format.h"
#include "scenarios/studies/farm/child_slots.h"
#include "scenarios/studies/farm/farm_progress.h"
#include "scenarios/studies/farm/farm_schedule.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;

int FarmOutcome::failed() const {
  return static_cast<int>(std::count_if(ends.begin(), ends.end(), [](const FarmRunEnd& e) {
    return !e.finished() && !e.stopped();
  }));
}

int FarmOutcome::stopped() const {
  return static_cast<int>(std::count_if(ends.begin(), ends.end(), [](const FarmRunEnd& e) { return e.stopped(); }));
}

std::string FarmOutcome::failed_names(const std::vector<FarmRun>& runs) const {
  constexpr int kNamesListed = 3;
  std::string names;
  int listed = 0, more = 0;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (ends[i].finished() || ends[i].stopped()) continue;
    if (listed == kNamesListed) {
      ++more;
      continue;
    }
    if (listed++ > 0) names += ", ";
    names += runs[i].name;
  }
  if (more > 0) names += " and " + std::to_string(more) + " more";
  return names;
}

int farm_slots(const FarmSettings& s, int cores) {
  if (s.jobs < 0) throw_invalid_value("--jobs", s.jobs, ">= 0 (0: cores / threads per run)");
  if (s.threads_per_run < 1) throw_invalid_value("--threads-per-run", s.threads_per_run, ">= 1");
  return s.jobs > 0 ? s.jobs : std::max(1, cores / s.threads_per_run);
}

int threads_per_run(int requested, int scenario_dem_threads, int cores) {
  if (requested > 0) return requested;
  if (scenario_dem_threads > 0) return scenario_dem_threads;
  if (const char* omp = std::getenv("OMP_NUM_THREADS")) {
    int n = 0;
    const char* end = omp + std::strlen(omp);
    if (auto [p, ec] = std::from_chars(omp, end, n); ec == std::errc() && p == end && n > 0) return n;
  }
  return std::max(1, cores);
}

std::string farm_start_line(const FarmRun& run, int rank, const std::string& host) {
  return "vgdr farm: run " + run.name + " started on rank " + std::to_string(rank) + " (host " + host + ", pid " +
         std::to_string(::getpid()) + ")\n";
}

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(v)) return true;
  }
  return false;
}

LongestFirstQueue farm_queue(const std::vector<FarmRun>& runs) {
  std::vector<double> costs;
  for (const FarmRun& r : runs) costs.push_back(r.cost);
  return LongestFirstQueue(costs);
}

std::string farm_host_name() {
  char b[256] = {};
  ::gethostname(b, sizeof b - 1);
  return b;
}

std::string lost_runs_message(const std::vector<FarmRun>& runs, const std::vector<std::pair<std::size_t, int>>& lost,
                              int signal) {
  std::string msg = "the run farm was stopped by signal " + std::to_string(signal) +
                    (signal == 15 ? " (SIGTERM: a rank died, the job was cancelled or hit its time limit)" : "") +
                    "; runs lost (unfinished): ";
  for (std::size_t k = 0; k < lost.size(); ++k) {
    msg += (k ? ", " : "") + runs[lost[k].first].name + " (rank " + std::to_string(lost[k].second) + ")";
  }
  if (lost.empty()) msg += "none";
  msg += "; continue with the same command and --resume (finished runs are kept, checkpointed runs continue from "
         "their last checkpoint)";
  return msg;
}

void end_stopped_farm(const std::string& message, ChildSlots* runs) {
  std::cerr << "vgdr: error: " << message << std::endl;
  if (runs) runs->stop_all();
  throw FarmInterrupted(message);
}

namespace {

class LocalFarm final : public RunFarm {
 public:
  explicit LocalFarm(fs::path exe) : exe_(std::move(exe)) {}

  FarmOutcome run(const std::vector<FarmRun>& runs, const FarmSettings& s) override {
    slots_ = farm_slots(s, cores_owned());
    LongestFirstQueue queue = farm_queue(runs);
    FarmOutcome out{std::vector<FarmRunEnd>(runs.size()), std::vector<int>(runs.size(), 0)};
    FarmProgress progress(runs, s.quiet);
    ChildSlots children(exe_, s.threads_per_run);
    const TerminationWatch watch;
    std::size_t ended = 0;
    while (ended < runs.size()) {
      while (static_cast<int>(children.running()) < slots_) {
        const auto i = queue.next();
        if (!i) break;
        children.start(*i, runs[*i], 0);
        progress.started(*i, 0);
      }
      for (const auto& [i, end] : children.poll()) {
        out.ends[i] = end;
        progress.ended(i, end, 0);
        ++ended;
      }
      if (const auto sig = watch.received()) {
        std::vector<std::pair<std::size_t, int>> lost;
        for (std::size_t i : children.running_ids()) lost.push_back({i, 0});
        end_stopped_farm(lost_runs_message(runs, lost, *sig), &children);
      }
      if (ended < runs.size()) farm_poll_pause();
    }
    return out;
  }

  std::string describe() const override {
    return "1 machine, " + std::to_string(slots_) + " run" + (slots_ == 1 ? "" : "s") + " at once";
  }

 private:
  fs::path exe_;
  int slots_ = 1;
};
}  // namespace

std::unique_ptr<RunFarm> make_local_farm(fs::path exe) { return std::make_unique<LocalFarm>(std::move(exe)); }

}  // namespace vgdr::scenarios
