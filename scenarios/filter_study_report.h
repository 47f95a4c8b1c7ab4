// Writes the results of a filter-choice study (dsp/filter_study.h) into a results folder:
//   bands.csv       one row per run x filter x band, every BandMetrics field
//   aggregates.csv  one row per filter x band: the cohesive-run aggregates, eligibility and rank
//   runs.csv        one row per run: truth scaling, regression check, truth peak / centroid
//   bands.md        markdown tables of the best ranking.best_count bands and the paper band
//   report.md       the findings in words, with the numbers
//   heatmap_<filter>_<metric>.png (+ .dat, .gp) each metric over (low edge, high edge), paper band
//                   and best band outlined
// See docs/filter-study.md.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "dsp/filter_study.h"

namespace vgdr::scenarios {

// Writes everything above into `folder` (created when absent). Returns warnings (a heat map gnuplot
// could not render; its data and script are kept). Throws std::runtime_error when a file cannot be
// written.
std::vector<std::string> write_filter_study(const std::filesystem::path& folder, const dsp::StudyResult& study);

// The contents of bands.md and report.md (exposed for tests and for printing).
std::string filter_study_bands_markdown(const dsp::StudyResult& study);
std::string filter_study_report_markdown(const dsp::StudyResult& study);

// Column names of bands.csv, in order.
const std::vector<std::string>& filter_study_band_columns();

}  // namespace vgdr::scenarios
