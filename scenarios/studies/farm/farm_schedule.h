// The run farm's scheduling: which run goes next (longest first), and a model of a farm of many
// ranks fed with the same queue, for sizing a cluster job without running it.
#pragma once
#include <cstddef>
#include <optional>
#include <vector>

namespace vgdr::scenarios {

// Hands out run indices longest estimated cost first (ties: the lower index first), each exactly
// once. Costs are in any unit that is proportional to a run's CPU time (particles x simulated
// seconds, or measured CPU-s); every cost must be finite and >= 0 (std::invalid_argument otherwise).
class LongestFirstQueue {
 public:
  explicit LongestFirstQueue(const std::vector<double>& costs);
  // The next run to start, or nothing when every run has been handed out.
  std::optional<std::size_t> next();
  std::size_t remaining() const { return order_.size() - handed_out_; }

 private:
  std::vector<std::size_t> order_;
  std::size_t handed_out_ = 0;
};

// What a farm of `ranks` x `slots_per_rank` run slots would do with runs of the given costs [s of
// wall time per run on one slot] when every free slot takes the next run of a LongestFirstQueue.
struct FarmModel {
  double makespan_s = 0.0;       // wall time from the first start to the last finish
  double total_work_s = 0.0;     // the sum of the costs
  double efficiency = 0.0;       // total_work_s / (slots x makespan_s), in (0, 1]; 0 without runs
  std::size_t slots = 0;         // ranks x slots_per_rank
  std::size_t idle_slots = 0;    // slots that never got a run
};

// Preconditions: ranks >= 1, slots_per_rank >= 1 (std::invalid_argument otherwise).
FarmModel model_farm(const std::vector<double>& run_costs_s, int ranks, int slots_per_rank);

}  // namespace vgdr::scenarios
