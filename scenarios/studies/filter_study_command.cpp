#include "scenarios/studies/filter_study_command.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>

#include "coupling/bed_metrics.h"
#include "coupling/exchange.h"
#include "dsp/filter_study.h"
#include "dsp/recording.h"
#include "rig/laws.h"
#include "rig/statics.h"
#include "dsp/filter_study_seeds.h"
#include "scenarios/report/filter_study_report.h"
#include "scenarios/report/filter_study_seeds_report.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/studies/filter_run_evaluation.h"
#include "scenarios/studies/run_summary.h"
#include "scenarios/studies/staged_study.h"
#include "scenarios/studies/sweep.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
dsp::LoadOptions short_record_options(double min_duration_s) {
  dsp::LoadOptions o;
  o.min_duration_s = min_duration_s;
  return o;
}

// "10", "2.5" -> folder-safe tags ("2.5" -> "2p5").
std::string tag(double v) {
  std::string t = format_number(v);
  std::replace(t.begin(), t.end(), '.', 'p');
  return t;
}

// One child run of one variant.
struct Case {
  std::size_t variant = 0;
  std::string material;  // "" = scenario's own; "empty_drum" = rig only
  double rpm = 0.0;
  long long seed = 0;    // the run's scenario seed
  bool control = false;
  fs::path dir;
  ScenarioOverrides overrides;
  Scenario resolved;  // the scenario as the run reads it (checked before any run starts; its cost)
};
}  // namespace

std::vector<StudyVariant> study_variants(const FilterStudyCliOptions& o, const Scenario& base) {
  std::vector<StudyVariant> v;
  const std::vector<double> speeds = o.speeds_rpm.empty() ? std::vector<double>{base.run.speed_rpm} : o.speeds_rpm;
  v.push_back({"baseline", "The scenario as given.", speeds, std::nullopt, 1.0});
  for (double f : o.frame_modes_hz) {
    if (!(std::isfinite(f) && f > 0.0)) {
      throw std::invalid_argument("--frame-mode-hz " + format_number(f) + " must be > 0");
    }
    v.push_back({"frame_mode_" + tag(f) + "Hz",
                 "Frame mode moved to " + format_number(f) + " Hz: rig.load_cell.stiffness_N_m chosen per run so that "
                 "the loaded frame mode (with the nominal bed and its counterweight) is at " + format_number(f) +
                 " Hz (baseline: " + format_number(base.rig.load_cell.target_mode_frequency_hz.value_or(
                                         rig::mode_frequency_hz(base.rig))) + " Hz target).",
                 speeds, f, 1.0});
  }
  for (double k : o.vibration_scales) {
    if (!(std::isfinite(k) && k > 0.0)) {
      throw std::invalid_argument("--vibration-scale " + format_number(k) + " must be > 0");
    }
    v.push_back({"vibration_x" + tag(k),
                 "Base vibration " + format_number(k) + " x stronger: rig.base_vibration.vertical_amplitude_m_s2 = " +
                     format_number(k * base.rig.base_vibration.vertical_amplitude_m_s2) + " m/s^2 (baseline " +
                     format_number(base.rig.base_vibration.vertical_amplitude_m_s2) + ", at " +
                     format_number(base.rig.base_vibration.frequency_hz) + " Hz).",
                 speeds, std::nullopt, k});
  }
  for (double rpm : o.variant_speeds_rpm) {
    if (!(rpm > 0.0 && rpm <= 60.0)) {
      throw std::invalid_argument("--rpm-variants " + format_number(rpm) + " is outside (0, 60]");
    }
    v.push_back({"rpm_" + tag(rpm), "The baseline rig at " + format_number(rpm) + " rpm.", {rpm}, std::nullopt, 1.0});
  }
  return v;
}

double frame_mode_stiffness_N_m(const Scenario& s, double mode_hz) {
  rig::RigParams p = s.rig;
  p.drive.speed_rpm = s.run.speed_rpm;
  if (s.run.kind != "gdr") return rig::load_cell_stiffness_for_mode_hz(p, mode_hz);
  const double radius = 0.5 * s.drum.diameter_m;
  const double scale = coupling::match_bed_to_rig(radius, s.drum.length_m, s.drum.periodic, p).axial_scale;
  const double bed_mass = scale * s.bed.fill_fraction * s.bed.packing_fraction * s.material.dem.density_kg_m3 *
                          std::numbers::pi * radius * radius * s.drum.length_m;
  const Eigen::Vector3d com(0.0, 0.0, -coupling::circular_segment_centroid_depth_m(radius, s.bed.fill_fraction));
  return rig::load_cell_stiffness_for_loaded_mode_hz(p, mode_hz, bed_mass, com, s.run.counterweight_preload_fraction);
}

std::vector<std::string> variant_set_items(const Scenario& s, const StudyVariant& v) {
  std::vector<std::string> items;
  if (v.vibration_scale != 1.0) {
    items.push_back("rig.base_vibration.vertical_amplitude_m_s2=" +
                    format_number(v.vibration_scale * s.rig.base_vibration.vertical_amplitude_m_s2));
    if (s.rig.base_vibration.horizontal_amplitude_m_s2 != 0.0) {
      items.push_back("rig.base_vibration.horizontal_amplitude_m_s2=" +
                      format_number(v.vibration_scale * s.rig.base_vibration.horizontal_amplitude_m_s2));
    }
  }
  if (v.frame_mode_hz) {
    items.push_back("rig.load_cell.stiffness_N_m=" + format_number(frame_mode_stiffness_N_m(s, *v.frame_mode_hz)));
  }
  return items;
}

namespace {

// The runs of every variant: materials x speeds + controls, each a child `vgdr run` with overrides,
// each read once here so that a bad variant is refused before any run starts; their folders under the
// study's staging folder `staging` (not created here).
std::vector<Case> study_cases(const fs::path& scenario_file, const FilterStudyCliOptions& o, const Scenario& base,
                              const std::vector<StudyVariant>& variants, const fs::path& staging) {
  std::vector<std::string> materials = o.materials;
  if (materials.empty()) materials.push_back("");
  std::vector<Case> cases;
  for (std::size_t vi = 0; vi < variants.size(); ++vi) {
    const StudyVariant& v = variants[vi];
    const fs::path runs_dir = vi == 0 ? staging / "runs" : staging / "variants" / v.name / "runs";
    for (double rpm : v.speeds_rpm) {
      std::vector<std::pair<std::string, bool>> list;  // material, control
      for (const auto& m : materials) list.push_back({m, m == "glass_beads"});
      if (o.controls) {
        list.push_back({"empty_drum", true});
        if (std::find(materials.begin(), materials.end(), "glass_beads") == materials.end()) {
          list.push_back({"glass_beads", true});
        }
      }
      for (const auto& [m, control] : list) {
        for (int k = 0; k < o.seeds; ++k) {
          Case c{vi, m, rpm, base.run.seed + k, control, {}, {}, {}};
          c.overrides.speed_rpm = rpm;
          c.overrides.seed = c.seed;
          if (m == "empty_drum") {
            c.overrides.kind = "empty_cylinder";
          } else if (!m.empty()) {
            c.overrides.material = m;
          }
          c.overrides.set = o.set;
          for (const std::string& item : threads_set_items(o.farm)) c.overrides.set.push_back(item);
          // The variant's items follow from the run as the baseline would do it (its bed, its rig).
          const Scenario run_scenario = read_scenario_with_overrides(scenario_file, c.overrides);
          for (auto& item : variant_set_items(run_scenario, v)) c.overrides.set.push_back(std::move(item));
          // Rejects a bad variant before any run starts.
          c.resolved = read_scenario_with_overrides(scenario_file, c.overrides);
          c.dir = runs_dir / ((m.empty() ? base.material.name : m) + "_rpm" + format_number(rpm) +
                              (o.seeds > 1 ? "_seed" + std::to_string(c.seed) : ""));
          cases.push_back(std::move(c));
        }
      }
    }
  }
  return cases;
}

// What the report reads of a finished case's summary.json (RunSummary: read once per case).
struct CaseFacts {
  std::optional<double> bed_weight_N;  // the full-drum-equivalent bed mass x g; none for the empty drum
  double frame_mode_hz = 0.0;          // the rig's frame mode
  double simulation_cpu_s = 0.0;       // 0 where the summary has no timing
};

// The facts of every (finished) case, in case order.
std::vector<CaseFacts> read_case_facts(const std::vector<Case>& cases, const Scenario& base) {
  std::vector<CaseFacts> facts;
  for (const Case& c : cases) {
    const RunSummary s = RunSummary::read(c.dir);
    CaseFacts f;
    if (s.has({"bed"})) f.bed_weight_N = s.number({"bed", "mass_full_drum_equivalent_kg"}) * base.rig.gravity_m_s2;
    f.frame_mode_hz = s.number({"rig", "mode_frequency_hz"});
    f.simulation_cpu_s = s.optional_number({"timing", "simulation_cpu_time_s"}).value_or(0.0);
    facts.push_back(f);
  }
  return facts;
}

// The RSD reference of the runs of variant `vi`: each bed run's own, and for the empty drum the last bed
// run's of the variant in case order (the cohesive runs' bed weight is its reference too).
std::vector<double> variant_bed_weights_N(const std::vector<Case>& cases, const std::vector<CaseFacts>& facts,
                                          std::size_t vi) {
  std::vector<std::optional<double>> own;
  double bed_weight_N = 0.0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (cases[i].variant != vi) continue;
    own.push_back(facts[i].bed_weight_N);
    if (own.back()) bed_weight_N = *own.back();
  }
  std::vector<double> weights;
  for (const auto& w : own) weights.push_back(w.value_or(bed_weight_N));
  return weights;
}

// The analysis of the finished runs of variant `vi`, in case order: each run's evaluation and signal
// extras, read from its filter_evaluation.json when that was made with this analysis, else computed
// from its record.csv and kept there (scenarios/studies/filter_run_evaluation.h).
struct VariantAnalysis {
  std::vector<dsp::RunEvaluation> evaluations;
  std::vector<dsp::RunSignalExtras> signals;
};
VariantAnalysis analyse_variant_runs(const std::vector<Case>& cases, const std::vector<CaseFacts>& facts,
                                     std::size_t vi, const Scenario& base, int seeds,
                                     const dsp::FilterStudyOptions& fo, const dsp::SeedSummaryOptions& so,
                                     dsp::FftPlanCache& cache) {
  VariantAnalysis out;
  const dsp::BandGrid grid = dsp::make_band_grid(fo.grid);
  const std::vector<double> weights = variant_bed_weights_N(cases, facts, vi);
  std::size_t k = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    if (c.variant != vi) continue;
    dsp::StudyRunSpec spec;
    spec.material = c.material.empty() ? base.material.name : c.material;
    if (seeds > 1) spec.seed = c.seed;
    spec.is_control = c.control;
    spec.truth_channel = c.material == "empty_drum" ? "" : "truth_weight_moment_about_pivot_Nm";
    spec.bed_weight_N = weights[k++];
    spec.structure.frame_mode_hz = facts[i].frame_mode_hz;
    spec.structure.vibration_hz = base.rig.base_vibration.frequency_hz;
    spec.structure.wobble_hz = rig::wobble_frequency_hz(base.rig.imperfection, c.rpm);
    const json key = filter_evaluation_key(fo, so, spec);
    std::optional<StoredRunEvaluation> stored = read_filter_evaluation(c.dir, key, spec.bed_weight_N);
    if (!stored) {
      const fs::path record = c.dir / "record.csv";
      if (!fs::exists(record))
        throw std::runtime_error("filter-study: run " + c.dir.string() + " has finished but holds neither its record.csv "
                                 "nor an evaluation made with this analysis (" + kFilterEvaluationFile + "); delete "
                                 "the run's folder and continue with --resume to run it again");
      const dsp::StudyRun run = dsp::study_run_from_recording(dsp::load_recording(record, short_record_options(0.0)), spec);
      stored = StoredRunEvaluation{dsp::evaluate_study_run(run, fo, grid, cache), {}};
      stored->signals = dsp::run_signal_extras(stored->evaluation.info, run, fo, so, cache);
      write_filter_evaluation(c.dir, key, *stored);
    }
    out.evaluations.push_back(std::move(stored->evaluation));
    out.signals.push_back(std::move(stored->signals));
  }
  return out;
}

}  // namespace

namespace {

// What identifies a filter study: the runs it makes and the scenario text they read.
json filter_study_request_json(const fs::path& scenario_file, const FilterStudyCliOptions& o) {
  json request = scenario_request_json(scenario_file);
  request["materials"] = o.materials;
  request["speeds_rpm"] = o.speeds_rpm;
  request["seeds"] = o.seeds;
  request["controls"] = o.controls;
  request["set"] = o.set;
  request["threads_per_run"] = o.farm.threads_per_run;
  request["frame_modes_hz"] = o.frame_modes_hz;
  request["vibration_scales"] = o.vibration_scales;
  request["variant_speeds_rpm"] = o.variant_speeds_rpm;
  return request;
}

// Runs the cases not finished yet on the farm; returns how many stopped at --stop-at-s.
int run_unfinished_cases(const std::vector<Case>& cases, const fs::path& scenario_file, const Scenario& base,
                         const FilterStudyCliOptions& o, const ResultsDir& out, RunFarm& farm) {
  std::vector<FarmRun> runs;
  for (const Case& c : cases) {
    fs::create_directories(c.dir.parent_path());
    if (auto run = unfinished_run(c.dir, child_run_args(scenario_file, c.dir, c.overrides), c.resolved, o.farm.quiet,
                                  o.stop_at_s)) {
      run->name = fs::relative(c.dir, out.staging_dir()).string();
      runs.push_back(std::move(*run));
    }
  }
  if (runs.empty()) return 0;
  return run_study_runs(farm, runs, study_farm_settings(o.farm, base, scenario_file, out.staging_dir()),
                        "filter-study", "; after fixing the cause, continue with --resume (finished runs are kept)")
      .stopped();
}

// Scores the (finished) runs of `cases` per variant and writes each variant's report, its summary over
// seeds and, with several variants, the summary table into `root` (each variant but the baseline in
// root/variants/<name>); a variant without a run in `cases` is left out.
std::vector<FilterStudyVariantResult> write_study_results(const std::vector<Case>& cases,
                                                          const std::vector<StudyVariant>& variants,
                                                          const Scenario& base, const FilterStudyCliOptions& o,
                                                          const fs::path& root) {
  dsp::FilterStudyOptions fo;
  fo.threads = 0;
  const dsp::SeedSummaryOptions so;
  dsp::FftPlanCache cache;
  std::vector<FilterStudyVariantResult> results;
  const std::vector<CaseFacts> facts = read_case_facts(cases, base);
  for (std::size_t vi = 0; vi < variants.size(); ++vi) {
    VariantAnalysis runs = analyse_variant_runs(cases, facts, vi, base, o.seeds, fo, so, cache);
    if (runs.evaluations.empty()) continue;
    results.push_back({variants[vi].name, variants[vi].description,
                       dsp::assemble_filter_study(fo, std::move(runs.evaluations))});
    const fs::path folder = vi == 0 ? root : root / "variants" / variants[vi].name;
    fs::create_directories(folder);
    for (const auto& w : write_filter_study(folder, results.back().study)) std::cerr << "vgdr: warning: " << w << '\n';
    std::vector<double> variant_cpu;
    for (std::size_t i = 0; i < cases.size(); ++i)
      if (cases[i].variant == vi) variant_cpu.push_back(facts[i].simulation_cpu_s);
    const dsp::SeedStudySummary summary = dsp::summarize_over_seeds(results.back().study, runs.signals, so);
    for (const auto& w : write_filter_study_seeds(folder, results.back().study, summary, variant_cpu))
      std::cerr << "vgdr: warning: " << w << '\n';
  }
  if (results.size() > 1) write_filter_study_variants(root, results);
  return results;
}

// The cases whose run has finished (summary.json), without the empty-drum runs of a variant that has no
// finished bed run (their RSD reference is the bed runs' weight).
std::vector<Case> finished_cases(const std::vector<Case>& cases) {
  std::vector<Case> done;
  for (const Case& c : cases)
    if (fs::exists(c.dir / kRunSummaryFile)) done.push_back(c);
  std::vector<Case> kept;
  for (const Case& c : done) {
    const bool has_bed = std::any_of(done.begin(), done.end(), [&](const Case& d) {
      return d.variant == c.variant && d.material != "empty_drum";
    });
    if (c.material != "empty_drum" || has_bed) kept.push_back(c);
  }
  return kept;
}

// --report-finished: the report of the runs the study of `out_dir` has finished so far (its staging
// folder, while it runs or was interrupted) or of all its runs (its results folder, once it finished:
// the report again with this binary's analysis), written to `report_dir`; runs nothing and writes
// nothing in the study's folders but the finished runs' missing filter_evaluation.json (the study may be
// running: it would write the same bytes).
int report_finished_runs(const fs::path& scenario_file, const FilterStudyCliOptions& o, const fs::path& out_dir,
                         const Scenario& base, const std::vector<StudyVariant>& variants) {
  const std::string flag = "--report-finished " + o.report_finished->string();
  if (fs::weakly_canonical(fs::absolute(*o.report_finished)) == fs::weakly_canonical(fs::absolute(out_dir)))
    throw std::invalid_argument(flag + ": that is the study's own results folder (--out); give another folder");
  fs::path staging = partial_dir_for(out_dir);
  if (!fs::is_directory(staging)) staging = out_dir;  // a finished study: its results folder holds the runs
  if (!fs::exists(staging / "filter_study_request.json")) {
    throw std::invalid_argument(flag + ": no study to report on: neither " + partial_dir_for(out_dir).string() +
                                " nor " + out_dir.string() + " holds a filter study (start it first, with the "
                                "same command without this flag)");
  }
  try {
    check_or_store_request(staging / "filter_study_request.json", filter_study_request_json(scenario_file, o), true,
                           "filter study");
  } catch (const std::exception& e) {
    const std::string what = e.what();
    const std::string prefix = "--resume: ";
    throw std::invalid_argument(flag + ": " + (what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what));
  }
  const std::vector<Case> all = study_cases(scenario_file, o, base, variants, staging);
  const std::vector<Case> done = finished_cases(all);
  if (done.empty()) throw std::invalid_argument(flag + ": none of the " + std::to_string(all.size()) +
                                                " runs in " + staging.string() + " has finished yet");
  ResultsDir report(*o.report_finished);
  write_study_results(done, variants, base, o, report.staging_dir());
  report.commit();
  std::printf("report of the %zu finished runs of %zu (the study in %s) written to %s (see seeds.md)\n", done.size(),
              all.size(), staging.string().c_str(), report.final_dir().string().c_str());
  return 0;
}

}  // namespace

int run_filter_study_command(const fs::path& scenario_file, const FilterStudyCliOptions& o, const fs::path& out_dir,
                             RunFarm& farm) {
  if (o.seeds < 1) throw std::invalid_argument("--seeds " + std::to_string(o.seeds) + " must be >= 1");
  const Scenario base = read_scenario(scenario_file, o.set);
  const std::vector<StudyVariant> variants = study_variants(o, base);
  if (o.report_finished) return report_finished_runs(scenario_file, o, out_dir, base, variants);
  ResultsDir out(out_dir, ResultsDir::KeepPartial{o.resume});
  const StudyLock lock(out.staging_dir(), "filter_study.lock", "filter study");
  check_or_store_request(out.path("filter_study_request.json"), filter_study_request_json(scenario_file, o), o.resume,
                         "filter study");
  if (o.resume) remove_abandoned_temporaries(out.staging_dir());
  const std::vector<Case> cases = study_cases(scenario_file, o, base, variants, out.staging_dir());
  if (const int stopped = run_unfinished_cases(cases, scenario_file, base, o, out, farm); stopped > 0) {
    std::printf("%d of %zu runs stopped at t = %s s with a checkpoint; the runs are in %s; continue with the same "
                "command and --resume\n",
                stopped, cases.size(), format_number(*o.stop_at_s).c_str(), out.staging_dir().string().c_str());
    return 3;
  }
  const std::vector<FilterStudyVariantResult> results = write_study_results(cases, variants, base, o, out.staging_dir());
  std::error_code ec;
  fs::remove(lock.file(), ec);  // the flock itself ends with the object
  out.commit();
  std::size_t n_runs = 0;
  for (const auto& r : results) n_runs += r.study.runs.size();
  std::printf("filter study of %zu runs (%zu variant%s) written to %s (see report.md)\n", n_runs, variants.size(),
              variants.size() == 1 ? "" : "s", out.final_dir().string().c_str());
  return 0;
}

}  // namespace vgdr::scenarios
