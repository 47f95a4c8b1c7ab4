// `vgdr filter-study`: runs a scenario for several materials and speeds plus the controls (empty
// drum, glass beads), then evaluates a grid of pass bands against the ground truth (dsp/filter_study.h)
// and writes tables, heat maps and report.md (docs/filter-study.md). Robustness variants (frame mode
// moved, stronger vibration, other speeds) repeat the same runs on a changed rig; each variant is its
// own study, and report.md gets a section per variant and a summary table.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/schema/scenario.h"
#include "scenarios/studies/study_runs.h"

namespace vgdr::scenarios {

struct FilterStudyCliOptions {
  std::vector<std::string> materials;  // cohesive presets; empty: the scenario's material
  std::vector<double> speeds_rpm;      // empty: the scenario's speed
  int seeds = 1;                       // runs per material and speed: scenario seed, +1, ... (controls too)
  bool controls = true;                // add the empty drum and glass beads at every speed and seed
  StudyFarmFlags farm;                 // --jobs, --threads-per-run, --quiet
  std::vector<std::string> set;        // --set items applied to every run of every variant
  // Robustness variants, each a set of runs (materials x speeds + controls) evaluated as its own study:
  std::vector<double> frame_modes_hz;      // loaded frame mode moved to each frequency [Hz], > 0
  std::vector<double> vibration_scales;    // base-vibration amplitudes multiplied by each factor, > 0
  std::vector<double> variant_speeds_rpm;  // the baseline rig at each speed alone [rpm], in (0, 60]
  // Continue the interrupted study of the same request in "<out>.partial" (scenarios/studies/staged_study.h).
  bool resume = false;
  // Stop every unfinished run at this simulated time [s] with a checkpoint; the study exits with 3.
  std::optional<double> stop_at_s;
  // --report-finished DIR: write the report of the runs the study (the same request, its staging
  // folder ".<out name>.partial", or its results folder once finished) has finished so far to DIR, and
  // run nothing.
  std::optional<std::filesystem::path> report_finished;
};

// One robustness variant: what changes against the baseline (the scenario as given).
struct StudyVariant {
  std::string name;         // folder name: "baseline", "frame_mode_10Hz", "vibration_x10", "rpm_30"
  std::string description;  // one line for report.md
  std::vector<double> speeds_rpm;       // drum speeds of its runs [rpm]
  std::optional<double> frame_mode_hz;  // loaded frame mode [Hz] (load-cell stiffness chosen per run)
  double vibration_scale = 1.0;         // factor on rig.base_vibration amplitudes
};

// The baseline (speeds: options.speeds_rpm or the scenario's speed) followed by one variant per
// frame mode, vibration scale and variant speed, in that order. Throws std::invalid_argument naming the
// flag (--frame-mode-hz, --vibration-scale, --rpm-variants) for a value out of range.
std::vector<StudyVariant> study_variants(const FilterStudyCliOptions& options, const Scenario& base);

// The load-cell stiffness [N/m] that puts the frame mode a run of `s` reports (summary
// rig.mode_frequency_hz) at mode_hz: for kind gdr with the nominal settled bed (bed.fill_fraction of the
// drum at bed.packing_fraction and the material density, times the axial scale; its centre of mass at
// the centroid of the circular segment, coupling::circular_segment_centroid_depth_m), the counterweight
// chosen for that bed as the run does (run.counterweight_preload_fraction) and its static load
// (rig::load_cell_stiffness_for_loaded_mode_hz); for empty_cylinder the rig as given
// (rig::load_cell_stiffness_for_mode_hz). Throws std::invalid_argument from those.
double frame_mode_stiffness_N_m(const Scenario& s, double mode_hz);

// The --set items that turn the baseline run `s` into `variant`'s (vibration amplitudes, load-cell
// stiffness); empty for the baseline.
std::vector<std::string> variant_set_items(const Scenario& s, const StudyVariant& variant);

// Runs the study. The runs live in the staging folder ".<out name>.partial" (kept when the study is
// interrupted or a run fails); its request (scenario text, materials, speeds, seeds, controls, --set,
// variants) is stored there as filter_study_request.json, and `resume` keeps finished runs, continues
// checkpointed ones and refuses a changed request. Returns 0 when the results were committed, 3 when
// runs stopped at stop_at_s. With options.report_finished it runs nothing: the finished runs of the
// study's staging folder are reported into that folder (atomically); in the staging folder only each finished
// run's filter_evaluation.json is written where it is missing (what the study keeps of a run in place of
// its record, the same bytes whoever writes it: scenarios/studies/filter_run_evaluation.h). Either way a
// finished run is reported from its filter_evaluation.json when that was made with this analysis, else
// from its record.csv (then writing the evaluation); a run with neither is an error naming it. With
// seeds > 1 the runs are named <material>_rpm<rpm>_seed<seed>. Every
// study's folder (and each variant's) also gets the summary per material and speed over its seeds
// (seeds.md and its tables: scenarios/report/filter_study_seeds_report.h).
int run_filter_study_command(const std::filesystem::path& scenario_file, const FilterStudyCliOptions& options,
                             const std::filesystem::path& out_dir, RunFarm& farm);

}  // namespace vgdr::scenarios
