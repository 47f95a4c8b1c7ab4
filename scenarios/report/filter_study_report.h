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

// One evaluated robustness variant (see scenarios/studies/filter_study_command.h).
struct FilterStudyVariantResult {
  std::string name;         // "baseline" (its files are the top folder's) or the folder under variants/
  std::string description;  // what changed against the baseline
  dsp::StudyResult study;
};

// Per variant and filter: the best band, whether it is adequate for the cohesive runs, and the paper
// band's rank, eligibility, adequacy verdict, correlations and RSD error (the rows of variants.csv).
struct VariantSummaryRow {
  std::string variant;
  std::string filter;
  dsp::Band best_band;
  bool best_eligible = false;
  double best_score = 0.0;               // mean r(F, e) over the cohesive runs
  double best_max_abs_rsd_error = 0.0;   // against the band-limited truth
  std::size_t best_adequate_runs = 0;    // cohesive runs for which assess_band passes the best band
  std::size_t paper_rank = 0;
  bool paper_eligible = false;
  std::size_t paper_adequate_runs = 0;
  std::size_t assessed_runs = 0;         // cohesive runs with truth
  double paper_score = 0.0;              // mean r(F, e)
  double paper_min_corr_filtered = 0.0;  // min r(F, T)
  double paper_max_abs_rsd_error = 0.0;  // against the band-limited truth
  double frame_mode_min_hz = 0.0;        // over the variant's runs
  double frame_mode_max_hz = 0.0;
};
std::vector<VariantSummaryRow> filter_study_variant_summary(const std::vector<FilterStudyVariantResult>& variants);

// The "Robustness variants" part of report.md: the summary table and one section per variant (what
// changed, the runs' frame modes, per filter the best band and the paper band with its adequacy
// verdict and reasons, and the brick-wall vs Butterworth table on the paper band).
std::string filter_study_variants_markdown(const std::vector<FilterStudyVariantResult>& variants);

// For a study with variants (variants[0] = baseline, already written to `folder` by
// write_filter_study): writes variants.csv (the summary rows) and report.md = the baseline's report
// followed by filter_study_variants_markdown.
void write_filter_study_variants(const std::filesystem::path& folder,
                                 const std::vector<FilterStudyVariantResult>& variants);

// Column names of bands.csv, in order.
const std::vector<std::string>& filter_study_band_columns();

}  // namespace vgdr::scenarios
