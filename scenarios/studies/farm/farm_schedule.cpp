#include "scenarios/studies/farm/farm_schedule.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <queue>
#include <stdexcept>
#include <string>

#include "dsp/format.h"

namespace vgdr::scenarios {

LongestFirstQueue::LongestFirstQueue(const std::vector<double>& costs) : order_(costs.size()) {
  for (std::size_t i = 0; i < costs.size(); ++i) {
    if (!std::isfinite(costs[i]) || costs[i] < 0.0)
      throw_invalid_value("run farm: the cost estimate of run " + std::to_string(i), costs[i], "finite and >= 0");
  }
  std::iota(order_.begin(), order_.end(), std::size_t{0});
  std::stable_sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
}

std::optional<std::size_t> LongestFirstQueue::next() {
  if (handed_out_ == order_.size()) return std::nullopt;
  return order_[handed_out_++];
}

FarmModel model_farm(const std::vector<double>& run_costs_s, int ranks, int slots_per_rank) {
  if (ranks < 1) throw_invalid_value("run farm model: ranks", ranks, ">= 1");
  if (slots_per_rank < 1) throw_invalid_value("run farm model: slots per rank", slots_per_rank, ">= 1");
  FarmModel m;
  m.slots = static_cast<std::size_t>(ranks) * static_cast<std::size_t>(slots_per_rank);
  LongestFirstQueue queue(run_costs_s);
  // Every slot free at t = 0; the slot that frees first takes the next run.
  std::priority_queue<double, std::vector<double>, std::greater<>> free_at;
  for (std::size_t s = 0; s < m.slots; ++s) free_at.push(0.0);
  std::size_t used = 0;
  while (const auto run = queue.next()) {
    const double start = free_at.top();
    free_at.pop();
    if (start == 0.0) ++used;
    const double end = start + run_costs_s[*run];
    free_at.push(end);
    m.makespan_s = std::max(m.makespan_s, end);
    m.total_work_s += run_costs_s[*run];
  }
  m.idle_slots = m.slots - std::min(used, m.slots);
  if (m.makespan_s > 0.0) m.efficiency = m.total_work_s / (static_cast<double>(m.slots) * m.makespan_s);
  return m;
}

}  // namespace vgdr::scenarios
