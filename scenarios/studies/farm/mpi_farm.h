// The run farm over MPI: `mpirun -np P vgdr sweep ...` (or `srun -n P`, or `mpirun` inside an
// sbatch allocation). Rank 0 runs the command: it plans the runs, hands them out longest first to
// every rank (itself included) as the ranks ask for work, and writes the combined result; the other
// ranks only serve (MpiFarm::serve). Before the first run every rank must have the same vgdr binary,
// the same scenario file and see the results folder (farm_identity.h); a rank or node that dies ends
// the job (MPI aborts it) and rank 0 names the runs lost. All waits poll with a pause, so an idle rank
// takes no core from the runs. Only built where CMake found MPI (VGDR_HAVE_MPI).
#pragma once
#include <filesystem>
#include <memory>

#include "scenarios/studies/farm/run_farm.h"

namespace vgdr::scenarios {

class MpiFarm : public RunFarm {
 public:
  // Initialises MPI (MPI_Init). `vgdr_executable`: the binary the runs are started from.
  explicit MpiFarm(std::filesystem::path vgdr_executable);
  // Rank 0 tells every other rank to finish; then MPI_Finalize.
  ~MpiFarm() override;
  MpiFarm(const MpiFarm&) = delete;
  MpiFarm& operator=(const MpiFarm&) = delete;

  bool is_master() const;
  int rank() const;
  int size() const;
  // The loop of a rank other than 0: runs what rank 0 hands out until it says the command is done.
  // Returns the rank's exit code (0; 1 when stopped by a signal).
  int serve();
  // Rank 0 only: executes the runs over every rank; see RunFarm::run.
  FarmOutcome run(const std::vector<FarmRun>& runs, const FarmSettings& settings) override;
  std::string describe() const override;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace vgdr::scenarios
