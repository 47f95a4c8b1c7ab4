// farm_model: what the run farm's scheduler (scenarios/studies/farm/farm_schedule.h, the code `vgdr
// sweep` uses) makes of a study on R ranks, from measured per-run costs. Prints a Markdown table of
// makespan and efficiency per rank count. Costs come from --costs-s (one value per speed, CPU-s of one
// run on one slot) repeated over materials and seeds, or from a finished sweep's sweep.json
// (runs[].simulation_cpu_time_s). Example (docs/cluster.md):
//   build/bench/farm_model --costs-s 12176,11436,15979,15120 --materials 5 --seeds 3 --ranks 8,64,512
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "scenarios/studies/farm/farm_schedule.h"

namespace {
std::vector<double> study_costs(const std::vector<double>& per_speed_s, int materials, int seeds) {
  std::vector<double> costs;
  for (int m = 0; m < materials; ++m)
    for (double c : per_speed_s)
      for (int k = 0; k < seeds; ++k) costs.push_back(c);
  return costs;
}

std::vector<double> sweep_json_costs(const std::string& file) {
  std::ifstream in(file);
  const nlohmann::json j = nlohmann::json::parse(in);
  std::vector<double> costs;
  for (const auto& r : j.at("runs")) costs.push_back(r.at("simulation_cpu_time_s").get<double>());
  return costs;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"model the vgdr run farm's makespan on many ranks from measured run costs"};
  std::vector<double> per_speed;
  std::string sweep_json;
  int materials = 1, seeds = 1, slots = 1;
  std::vector<int> ranks{8, 64, 512};
  app.add_option("--costs-s", per_speed, "CPU-s of one run per speed")->delimiter(',');
  app.add_option("--sweep-json", sweep_json, "a finished sweep's sweep.json: its runs' CPU-s")->check(CLI::ExistingFile);
  app.add_option("--materials", materials, "materials (the per-speed costs repeat for each)")->check(CLI::Range(1, 1000));
  app.add_option("--seeds", seeds, "seeds per speed and material")->check(CLI::Range(1, 1000));
  app.add_option("--slots-per-rank", slots, "runs at once per rank")->check(CLI::Range(1, 1024));
  app.add_option("--ranks", ranks, "rank counts to model")->delimiter(',')->check(CLI::Range(1, 1 << 20));
  CLI11_PARSE(app, argc, argv);
  try {
    const std::vector<double> costs = sweep_json.empty() ? study_costs(per_speed, materials, seeds)
                                                         : sweep_json_costs(sweep_json);
    if (costs.empty()) throw std::invalid_argument("give --costs-s or --sweep-json");
    double total = 0.0, longest = 0.0;
    for (double c : costs) total += c, longest = std::max(longest, c);
    std::printf("%zu runs, %.0f CPU-s in all, the longest %.0f s\n\n", costs.size(), total, longest);
    std::printf("| ranks | slots | makespan [h] | efficiency | idle slots | bound: max(longest, work/slots) [h] |\n");
    std::printf("|---|---|---|---|---|---|\n");
    for (int r : ranks) {
      const vgdr::scenarios::FarmModel m = vgdr::scenarios::model_farm(costs, r, slots);
      const double bound = std::max(longest, total / static_cast<double>(m.slots));
      std::printf("| %d | %zu | %.2f | %.0f %% | %zu | %.2f |\n", r, m.slots, m.makespan_s / 3600.0,
                  100.0 * m.efficiency, m.idle_slots, bound / 3600.0);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "farm_model: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
