// The run farm: every multi-run command (sweep, bond-sweep, filter-study) hands its runs to one
// RunFarm, which executes each as a child `vgdr` process exactly once, longest estimated cost first.
// On one machine (LocalFarm) up to `jobs` children run at once; under MPI (`mpirun -np P vgdr sweep
// ...`, `srun`, see scenarios/studies/farm/mpi_farm.h and docs/cluster.md) rank 0 plans and hands the
// runs out to every rank, itself included. The result of a run never depends on the farm: the same
// arguments give the same bytes on any rank and any P.
#pragma once
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "scenarios/studies/farm/farm_run.h"
#include "scenarios/studies/farm/farm_schedule.h"

namespace vgdr::scenarios {

// How a study wants its runs executed.
struct FarmSettings {
  // Runs at once per machine (LocalFarm) or per rank (MPI); 0: the cores owned / threads_per_run, at
  // least 1.
  int jobs = 0;
  int threads_per_run = 1;            // OMP_NUM_THREADS of every run (>= 1)
  bool quiet = false;                 // no progress lines
  std::filesystem::path results_dir;  // the staging folder every rank must see
  std::filesystem::path scenario_file;  // the study's scenario, compared between ranks
};

// Thrown when the farm was stopped (SIGTERM, SIGINT, a rank that died): what() names every run that
// was lost (unfinished) and how to continue. end_stopped_farm has already written it to stderr.
class FarmInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ChildSlots;

// Ends a farm that a signal stopped: writes "vgdr: error: <message>" to stderr at once, then stops
// `runs` (SIGTERM, and waits while they checkpoint; none when null) and throws FarmInterrupted(message).
// The message comes first because a launcher kills a rank soon after its SIGTERM (Open MPI:
// odls_base_sigkill_timeout, 1 s), sooner than runs that write checkpoints may take to stop.
[[noreturn]] void end_stopped_farm(const std::string& message, ChildSlots* runs);

class RunFarm {
 public:
  virtual ~RunFarm() = default;
  // Executes every run (each exactly once) and returns how each ended, in the order of `runs`.
  // Throws FarmInterrupted when stopped, std::invalid_argument for bad settings, std::runtime_error
  // when the ranks disagree (binary, scenario, a results folder some rank cannot see).
  virtual FarmOutcome run(const std::vector<FarmRun>& runs, const FarmSettings& settings) = 0;
  // "1 machine, 2 runs at once", "4 MPI ranks on 2 hosts": for summaries.
  virtual std::string describe() const = 0;
};

// The farm of one machine: child processes of this one.
std::unique_ptr<RunFarm> make_local_farm(std::filesystem::path vgdr_executable);

// Runs per machine or rank for `settings`: jobs when > 0, else cores / threads_per_run (>= 1).
int farm_slots(const FarmSettings& settings, int cores);

// The threads of each run of a study: `requested` (--threads-per-run) when > 0, else the scenario's
// dem.threads when > 0, else OMP_NUM_THREADS when set to a positive integer, else `cores` / 1 run.
int threads_per_run(int requested, int scenario_dem_threads, int cores);

// The line a farm writes into a run's log before starting it: the run, its rank, host and the rank's
// process id.
std::string farm_start_line(const FarmRun& run, int rank, const std::string& host);

// Whether this process was started by an MPI launcher (mpirun, or srun with PMI/PMIx): then the farm
// commands use MpiFarm (scenarios/studies/farm/mpi_farm.h).
bool launched_by_mpi();

// The farm's queue of `runs`, longest estimated cost (FarmRun::cost) first.
LongestFirstQueue farm_queue(const std::vector<FarmRun>& runs);

// This machine's host name.
std::string farm_host_name();

// FarmInterrupted's message: the signal, every run lost (index into `runs`, the rank it ran on) and how
// to continue.
std::string lost_runs_message(const std::vector<FarmRun>& runs, const std::vector<std::pair<std::size_t, int>>& lost,
                              int signal);

}  // namespace vgdr::scenarios
