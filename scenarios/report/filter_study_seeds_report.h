// Writes the filter study's summary over seeds (dsp/filter_study_seeds.h) into its results folder:
//   seeds.md               per material and speed the paper band and the best band with their seed
//                          spread, the verdicts with reasons, the drum-locked lines and the notch, the
//                          records' block RSDs, the low edge, the speed rule on the flow index, the cost
//   seed_groups.csv        one row per material x speed x filter
//   seed_flow_index.csv    one row per filter x material x band choice
//   seed_low_edge.csv      one row per filter x speed x low edge (high edge: the paper's)
//   paper_vs_best_<filter>.png (+ .dat, .gp): per material, the paper band's and the best band's RSD
//                          error against the band-limited bed signal over the drum speed (seed mean and
//                          SD), with the eligibility bounds
//   heatmap_rpm<rpm>_<filter>_score.png (+ .dat, .gp) per speed: the mean score of every band over the
//                          cohesive runs at that speed, the paper band outlined in red and each
//                          material's best band in orange
// docs/filter-study.md, "The study over presets, speeds and seeds".
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "dsp/filter_study.h"
#include "dsp/filter_study_seeds.h"

namespace vgdr::scenarios {

// `run_cpu_s`: each study run's simulation CPU time [s] (summary.json timing), for the cost section;
// empty when unknown. Returns warnings (a heat map gnuplot could not render). Throws
// std::runtime_error when a file cannot be written.
std::vector<std::string> write_filter_study_seeds(const std::filesystem::path& folder, const dsp::StudyResult& study,
                                                  const dsp::SeedStudySummary& summary,
                                                  const std::vector<double>& run_cpu_s);

// seeds.md's text (exposed for tests).
std::string filter_study_seeds_markdown(const dsp::StudyResult& study, const dsp::SeedStudySummary& summary,
                                        const std::vector<double>& run_cpu_s);

}  // namespace vgdr::scenarios
