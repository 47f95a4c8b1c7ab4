// `vgdr filter-study`: runs a scenario for several materials and speeds plus the controls (empty
// drum, glass beads), then evaluates a grid of pass bands against the ground truth (dsp/filter_study.h)
// and writes tables, heat maps and report.md (docs/filter-study.md).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace vgdr::scenarios {

struct FilterStudyCliOptions {
  std::vector<std::string> materials;  // cohesive presets; empty: the scenario's material
  std::vector<double> speeds_rpm;      // empty: the scenario's speed
  bool controls = true;                // add the empty drum and glass beads at every speed
  int jobs = 0;                        // parallel runs (0: cores / 2)
  bool quiet = false;
};

int run_filter_study_command(const std::filesystem::path& scenario_file, const FilterStudyCliOptions& options,
                             const std::filesystem::path& out_dir, const std::filesystem::path& vgdr_executable);

}  // namespace vgdr::scenarios
