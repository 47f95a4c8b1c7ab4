#include "scenarios/run/run_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>

#include "coupling/bed_metrics.h"
#include "dsp/normalize.h"
#include "coupling/cosim.h"
#include "coupling/exchange.h"
#include "particles/bed_preparation.h"
#include "rig/laws.h"
#include "rig/rig_model.h"
#include "rig/statics.h"
#include "scenarios/report/analysis_report.h"
#include "scenarios/run/drum_bed.h"
#include "scenarios/run/gdr_checkpoint.h"
#include "scenarios/report/plot.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/report/vtk.h"
#include "scenarios/report/version.h"
#include "scenarios/schema/fingerprint.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

fs::path checkpoint_folder(const fs::path& out_dir) {
  fs::path p = out_dir;
  if (p.filename().empty()) p = p.parent_path();
  return p.parent_path() / (p.filename().string() + ".checkpoint");
}

bool recover_checkpoint(const fs::path& out_dir) {
  const fs::path dir = checkpoint_folder(out_dir), old = fs::path(dir.string() + ".old");
  if (!fs::exists(dir / "run.json") && fs::exists(old / "run.json")) {
    fs::remove_all(dir);
    fs::rename(old, dir);
  }
  return fs::exists(dir / "run.json");
}

void check_resumed_scenario(const fs::path& out_dir, const std::string& scenario_file, const std::string& values_now) {
  const fs::path file = checkpoint_folder(out_dir) / "run.json";
  std::ifstream in(file);
  if (!in) throw std::runtime_error("--resume: no checkpoint in " + checkpoint_folder(out_dir).string());
  const json id = gdr_checkpoint_from_json(json::parse(in), file.string()).scenario;
  if (!id.is_object() || !id.contains("scenario_values")) {
    std::cerr << "vgdr: warning: the checkpoint in " << checkpoint_folder(out_dir).string()
              << " was written by an older vgdr that did not store the scenario's values; not checked\n";
    return;
  }
  const std::string then = id["scenario_values"].get<std::string>();
  if (then == values_now) return;
  // The first line that differs names the key ("dotted.key = value").
  std::istringstream a(then), b(values_now);
  std::string la, lb;
  while (std::getline(a, la) && std::getline(b, lb) && la == lb) {
  }
  std::string msg = "--resume: the scenario of the run in ";
  msg.append(out_dir.string()).append(" has changed since it was started (scenario file ").append(scenario_file);
  msg.append(" or a preset it reads): '").append(la).append("' then, '").append(lb).append("' now; ");
  msg.append("restore the file(s), or start a new run (a resumed run must continue under the same settings)");
  throw std::runtime_error(msg);
}

json run_checkpoint_identity(const std::string& scenario_file, const ScenarioOverrides& o,
                             const std::string& scenario_values) {
  json id;
  id["file"] = fs::absolute(scenario_file).string();
  if (o.speed_rpm) id["rpm"] = *o.speed_rpm;
  if (o.seed) id["seed"] = *o.seed;
  if (o.material) id["material"] = *o.material;
  if (o.kind) id["kind"] = *o.kind;
  if (!o.set.empty()) id["set"] = o.set;
  id["scenario_values"] = scenario_values;
  return id;
}

dsp::Recording recording_from_rig_samples(const std::vector<rig::RigSample>& samples, std::size_t first,
                                          double sample_rate_hz, double speed_rpm, const std::string& source) {
  dsp::Recording rec;
  rec.sample_rate_hz = sample_rate_hz;
  rec.start_time_s = first < samples.size() ? samples[first].time_s : 0.0;
  rec.speed_rpm = speed_rpm;
  rec.source = source;
  rec.load_column_name = "load_N";
  const std::size_t n = samples.size() > first ? samples.size() - first : 0;
  rec.load.reserve(n);
  std::vector<double> counts, truth, saturated, drum_omega, frame_angle, current, voltage;
  for (std::size_t i = first; i < samples.size(); ++i) {
    const auto& s = samples[i];
    rec.load.push_back(s.load_adc_N);
    counts.push_back(s.counts);
    truth.push_back(s.load_true_N);
    saturated.push_back(s.saturated ? 1.0 : 0.0);
    drum_omega.push_back(s.drum_omega_rad_s);
    frame_angle.push_back(s.frame_angle_rad);
    current.push_back(s.motor_current_A);
    voltage.push_back(s.motor_voltage_V);
  }
  rec.extra_channels = {{"adc_counts", counts},
                        {"truth_load_cell_force_N", truth},
                        {"saturated", saturated},
                        {"truth_drum_omega_rad_s", drum_omega},
                        {"truth_frame_angle_rad", frame_angle},
                        {"truth_motor_current_A", current},
                        {"truth_motor_voltage_V", voltage}};
  return rec;
}

namespace {

// `step()`, with what it throws rethrown as a RunFailure, except bad input (ScenarioError,
// std::invalid_argument), which stays what it is.
template <class Step>
auto as_run_failure(Step&& step) -> decltype(step()) {
  try {
    return step();
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const RunFailure&) {
    throw;
  } catch (const std::exception& e) {
    throw RunFailure(e.what());
  }
}

// Below this wall_layer_speed_over_drum a run warns that its bed slides on the drum wall (a carried bed
// gives about 1; docs/validation.md, "Wall slip", for the values measured).
constexpr double kWallLayerSlipRatio = 0.5;

// A settled bed whose solid fraction is below this share of bed.packing_fraction warns that it starts
// loose: the dilation is measured against it (the default drum settles at 0.525, the paper-scale slice
// at 0.59 and, before its insertion left axial planes, 0.44; docs/dem-model.md, "Bed preparation").
constexpr double kLooseSettledBedShare = 0.8;

// Above this largest contact overlap over the run, as a fraction of the grain diameter, a run warns that
// its contacts are too soft (1 %: the usual limit of a soft-sphere DEM; a contact's overlap is its
// load / K1, so a stiffer K1 is the remedy).
constexpr double kSoftContactOverlapFraction = 0.01;

// The dilation is the mean over snapshots of the bed this far apart in the record, s (the paper's
// image analysis, Faqih et al.; docs/coupling.md).
constexpr double kDilationSnapshotInterval_s = 0.3;

// The rig's own spectral lines, searched for and labelled in the spectrum: the frame mode (computed
// for the settled bed; avalanches move the bed, so +-25 %), the base vibration (an imposed frequency,
// +-2 %), the drum-locked wobble at harmonic x rpm / 60 (+-10 %) and the motor's commutator torque
// ripple at segments x gear ratio x rpm / 60 (+-10 %), each where it is switched on.
std::vector<dsp::ExpectedLine> rig_lines(const rig::RigParams& p, double mode_frequency_hz, double speed_rpm) {
  std::vector<dsp::ExpectedLine> lines = {{"frame mode", mode_frequency_hz, 0.25}};
  const auto& v = p.base_vibration;
  if (v.enabled && (v.vertical_amplitude_m_s2 != 0 || v.horizontal_amplitude_m_s2 != 0))
    lines.push_back({"vibration", v.frequency_hz, 0.02});
  if (p.imperfection.enabled && p.imperfection.unbalance_kg_m != 0 && speed_rpm > 0)
    lines.push_back({"wobble", rig::wobble_frequency_hz(p.imperfection, speed_rpm), 0.1});
  const auto& d = p.drive;
  if (d.enabled && d.motor.ripple_relative_amplitude != 0 && speed_rpm > 0)
    lines.push_back({"commutator ripple", rig::commutator_ripple_frequency_hz(d, speed_rpm), 0.1});
  return lines;
}

// before + ratio (3 significant digits) + after, for the warnings that quote a ratio.
std::string with_ratio(const char* before, double ratio, const char* after) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", ratio);
  std::string s = before;
  s.append(text).append(after);
  return s;
}

// Prints a finished run's warnings on stderr: those in its summary.json (the analysis's, the run's own
// and the plots' that write_analysis_outputs added) and `late` ones from plots written after it.
void print_warnings(const json& summary, const std::vector<std::string>& late) {
  if (summary.contains("warnings")) {
    for (const auto& w : summary["warnings"]) std::cerr << "vgdr: warning: " << w.get<std::string>() << '\n';
  }
  for (const auto& w : late) std::cerr << "vgdr: warning: " << w << '\n';
}

int run_empty_cylinder(const Scenario& sc, const fs::path& out_dir, const RunOptions& options) {
  ResultsDir out(out_dir);  // an unwritable folder is refused here, before any work
  const auto t0 = std::chrono::steady_clock::now();
  const double fs_hz = sc.rig.adc.sample_rate_hz;
  const double rev_s = 60.0 / sc.run.speed_rpm;
  const double conditioning_s = sc.run.conditioning_revolutions * rev_s;
  const double total_s = conditioning_s + sc.run.record_duration_s;
  if (!options.quiet) {
    std::cerr << "vgdr: empty cylinder, " << sc.run.speed_rpm << " rpm, " << conditioning_s << " s conditioning + "
              << sc.run.record_duration_s << " s record at " << fs_hz << " Hz\n";
  }
  // The counterweight is set for the empty drum (as an operator re-balances the rig before an
  // empty-drum run); otherwise a counterweight chosen for a bed would push the load cell out of range.
  rig::RigParams rig_params = sc.rig;
  if (sc.run.counterweight_preload_fraction) {
    rig_params.counterweight.body.mass_kg = rig::choose_counterweight(
        rig_params, 0.0, Eigen::Vector3d::Zero(), *sc.run.counterweight_preload_fraction);
  }
  const auto samples = as_run_failure(
      [&] { return rig::run_rig(rig_params, sc.run.speed_rpm, total_s, static_cast<std::uint64_t>(sc.run.seed)); });
  const auto first = static_cast<std::size_t>(std::llround(conditioning_s * fs_hz));
  const dsp::Recording rec = recording_from_rig_samples(samples, first, fs_hz, sc.run.speed_rpm,
                                                        "vgdr run " + sc.file + " (empty cylinder)");

  const dsp::AnalysisOptions aopt = analysis_options(sc.analysis);
  dsp::FftPlanCache cache;
  const dsp::AnalysisResult result = dsp::analyze(rec, aopt, cache);
  std::size_t saturated = 0;
  for (std::size_t i = first; i < samples.size(); ++i) saturated += samples[i].saturated ? 1 : 0;
  json summary = analysis_summary_json(result, aopt);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary["scenario"] = {{"file", sc.file},       {"kind", sc.run.kind},     {"name", sc.run.name},
                         {"seed", sc.run.seed},   {"speed_rpm", sc.run.speed_rpm},
                         {"conditioning_s", conditioning_s}, {"record_duration_s", sc.run.record_duration_s}};
  const double mode_hz = rig::mode_frequency_hz(rig_params);
  summary["rig"] = {{"frame_inertia_about_pivot_kg_m2", rig::frame_inertia_about_pivot(rig_params)},
                    {"mode_frequency_hz", mode_hz},
                    {"static_load_N", rig::static_load_N(rig_params)},
                    {"counterweight_mass_kg", rig_params.counterweight.body.mass_kg},
                    {"saturated_samples", saturated}};
  if (saturated > 0) {
    summary["warnings"].push_back(std::to_string(saturated) + " load-cell samples saturated (beyond range)");
  }
  summary["wall_time_s"] = wall_s;
  std::vector<std::string> warnings;
  const auto lines = rig_lines(rig_params, mode_hz, sc.run.speed_rpm);
  try {
    dsp::write_recording_csv(out.path("record.csv"), rec);
    write_analysis_outputs(out.staging_dir(), "", result, analysed_raw_signal(rec, aopt), summary, warnings, lines);
    out.commit();
  } catch (const std::exception& e) {  // e.g. a full disk
    throw RunFailure(results_not_written_message(out_dir, e.what()));
  }
  if (options.final_record) *options.final_record = rec;
  print_warnings(summary, {});
  std::printf("empty cylinder at %g rpm: SD %.4g N in %.3g-%.3g Hz; strongest peaks:", sc.run.speed_rpm, result.sd,
              result.band_lo_hz, result.band_hi_hz);
  for (std::size_t i = 0; i < result.peaks.size() && i < 4; ++i) std::printf(" %.3g Hz", result.peaks[i].frequency_hz);
  std::printf("\nresults in %s (%.1f s)\n", out.final_dir().string().c_str(), wall_s);
  return 0;
}

// Formats seconds as "1h02m", "3m05s" or "12s".
std::string eta_text(double s) {
  char buf[32];
  if (!(s >= 0.0) || !std::isfinite(s)) return "?";
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%dh%02dm", int(s / 3600), int(s / 60) % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%dm%02ds", int(s / 60), int(s) % 60);
  else std::snprintf(buf, sizeof buf, "%.0fs", s);
  return buf;
}

std::vector<double> column(const std::vector<coupling::TruthSample>& t, double coupling::TruthSample::*field) {
  std::vector<double> v;
  v.reserve(t.size());
  for (const auto& s : t) v.push_back(s.*field);
  return v;
}

// CPU time of this process, all threads [s] (excludes time stopped or waiting for a core).
double process_cpu_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

std::string rig_fingerprint(const Scenario& s) {
  std::istringstream lines(scenario_values_text(s));
  std::uint64_t h = kFnv1aOffsetBasis;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("rig.", 0) != 0 || line.rfind("rig.drive.speed_rpm ", 0) == 0) continue;
    h = fnv1a_update(h, line + "\n");
  }
  char text[32];
  std::snprintf(text, sizeof text, "fnv1a-%016llx", static_cast<unsigned long long>(h));
  return text;
}

std::vector<std::pair<std::string, std::string>> record_metadata(const Scenario& s, double bed_mass_kg) {
  return {{"rig", rig_fingerprint(s)},
          {"bed_mass_kg", format_number(bed_mass_kg)},
          {"material", s.material.name},
          {"grain_diameter_m", format_number(nominal_diameter_m(s.bed))},
          {"drum_diameter_m", format_number(s.drum.diameter_m)},
          {"drum_length_m", format_number(s.drum.length_m)}};
}

namespace {

// summary["material"] of a GDR run: the preset's description and the DEM values it used.
json material_summary_json(const Scenario& sc) {
  return {{"name", material_label(sc.material)}, {"set_overrides", sc.material.set_overrides},
          {"description", sc.material.description},
          {"bond_number", sc.material.dem.bond_number},
          {"bond_number_reference_diameter_m", sc.material.bond_number_reference_diameter_m},
          {"bond_number_used", dem_material_for(sc.material, nominal_diameter_m(sc.bed)).bond_number},
          {"paper_bond_number", sc.material.paper_bond_number},
          {"paper_flow_index", sc.material.paper_flow_index},
          {"mu_s_pp", sc.material.dem.mu_s_pp},
          {"mu_d_pp", sc.material.dem.mu_d_pp}, {"mu_s_pw", sc.material.dem.mu_s_pw},
          {"mu_d_pw", sc.material.dem.mu_d_pw}, {"restitution", sc.material.dem.restitution},
          {"K1_N_m", sc.material.dem.K1_N_m}};
}

// summary["truth"] of a GDR run: COM angle, its avalanches, moment of inertia (paper Fig. 10).
json truth_summary_json(const coupling::TruthStatistics& s) {
  return {{"com_angle_mean_deg", s.com_angle_mean_deg},
          {"com_angle_sd_deg", s.com_angle_sd_deg},
          {"moment_of_inertia_mean_kg_m2", s.moment_of_inertia_mean_kg_m2},
          {"moment_of_inertia_sd_kg_m2", s.moment_of_inertia_sd_kg_m2},
          {"moment_of_inertia_rsd_percent", 100.0 * s.moment_of_inertia_sd_kg_m2 / s.moment_of_inertia_mean_kg_m2},
          {"avalanches", s.avalanches},
          {"avalanche_mean_drop_deg", s.avalanche_mean_drop_deg},
          {"avalanche_rate_hz", s.avalanche_rate_hz},
          {"avalanche_drop_deg", coupling::TruthStatisticsOptions{}.avalanche_drop_deg},
          {"avalanche_definition", "a drop of the bed's centre-of-mass angle about the drum axis by at "
                                   "least avalanche_drop_deg (coupling/bed_metrics.h)"}};
}

// The finished GDR run's result on stdout: RSD, SD, avalanches in the signal and in the bed, dilation,
// the wall layer's speed (when measured, layer_ratio finite) and the results folder.
void print_gdr_result(const Scenario& sc, const dsp::AnalysisResult& result, const coupling::TruthStatistics& truth,
                      std::uint64_t particles, double dilation_percent, double layer_ratio,
                      const fs::path& results, double wall_s) {
  char layer_text[64] = "";
  if (std::isfinite(layer_ratio))
    std::snprintf(layer_text, sizeof layer_text, ", wall layer at %.2g x the drum speed", layer_ratio);
  std::printf("%s at %g rpm: %zu particles, RSD %.4g%s %% (SD %.4g %s in %.3g-%.3g Hz), %zu avalanches in the signal, "
              "%zu in the bed (COM angle drops >= 1 deg), dilation %.3g %%%s\n"
              "results in %s (%.0f s)\n",
              material_label(sc.material).c_str(), sc.run.speed_rpm, static_cast<std::size_t>(particles), result.rsd_percent,
              plus_minus_text(result.rsd_se_percent).c_str(), result.sd, result.signal_unit.c_str(), result.band_lo_hz,
              result.band_hi_hz, result.avalanches.events.size(), truth.avalanches, dilation_percent, layer_text,
              results.string().c_str(), wall_s);
}


// One GDR run (kind gdr): the bed, the rig, the coupled time loop with its checkpoints, and the
// results folder. run() calls the steps below in order; the time loop's state is the GdrCheckpoint
// that a checkpoint stores.
class GdrRun {
 public:
  GdrRun(const Scenario& sc, const fs::path& out_dir, const RunOptions& options)
      : sc_(sc), out_dir_(out_dir), options_(options), out_(out_dir), ckpt_dir_(checkpoint_folder(out_dir)) {}
  GdrRun(const GdrRun&) = delete;
  GdrRun& operator=(const GdrRun&) = delete;

  // Returns the exit code: 0, kRunStoppedExitCode when stopped at --stop-at-s with a checkpoint, or
  // kRunInterruptedExitCode at a stop request.
  int run() {
    // The staging folders that killed runs into this results folder left (never presented as results).
    remove_abandoned_staging_folders(out_dir_, out_.staging_dir());
    const int stopped = as_run_failure([&] {
      prepare_bed();
      set_up_rig();
      set_up_loop();
      if (options_.resume) resume_loop();
      return simulate();
    });
    if (stopped != 0) return stopped;
    try {
      write_final_bed();
      write_results();
    } catch (const std::exception& e) {
      // E.g. a full disk: the staging folder goes, an existing results folder stays as it was.
      throw RunFailure(results_not_written_message(
          out_dir_, e.what(), resumable_ ? "the last checkpoint is kept: continue with --resume once the cause is fixed" : ""));
    }
    if (options_.final_particles) *options_.final_particles = bed_->engine().particles();
    return 0;
  }

 private:
  double elapsed_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  }
  double segment_wall_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - sim_start_).count();
  }
  // Simulation wall and CPU time over every segment so far (the fill and settle not included).
  double run_wall_s() const { return wall_before_s_ + segment_wall_s(); }
  double run_cpu_s() const { return cpu_before_s_ + process_cpu_s() - cpu_start_s_; }
  Eigen::Vector3d initial_com() const {
    return {state_.initial_com_m[0], state_.initial_com_m[1], state_.initial_com_m[2]};
  }
  // The first coupling-interval index at or after time_s.
  std::int64_t interval_index(double time_s) const {
    return static_cast<std::int64_t>(std::llround(coupling::ceil_to_coupling_interval_s(time_s, dtc_) / dtc_));
  }

  void prepare_bed();
  void set_up_rig();
  void set_up_loop();
  void resume_loop();
  int simulate();
  void take_due_dilation_snapshot();
  void report_progress();
  void write_checkpoint();
  void write_final_bed();
  dsp::Recording recording(std::size_t first, const std::vector<coupling::TruthSample>& tr) const;
  double add_wall_slip(json& summary, const std::vector<coupling::TruthSample>& tr) const;
  void add_bed(json& summary, double dilation_percent) const;
  std::string write_truth_plot(const dsp::AnalysisResult& result, const std::vector<coupling::TruthSample>& tr) const;
  void write_results();

  const Scenario& sc_;
  const fs::path out_dir_;
  const RunOptions& options_;
  ResultsDir out_;
  const std::chrono::steady_clock::time_point wall_start_ = std::chrono::steady_clock::now();
  const std::uint64_t seed_ = static_cast<std::uint64_t>(sc_.run.seed);
  const fs::path ckpt_dir_;
  GdrCheckpoint state_;  // read from the checkpoint when resuming

  std::optional<particles::Bed> bed_;
  double bed_mass_kg_ = 0.0, mean_d_m_ = 0.0;
  std::uint64_t particle_count_ = 0;
  std::vector<std::uint32_t> drum_walls_{0}, frame_walls_;
  coupling::BedRigMatch match_;
  rig::RigParams rig_params_;
  rig::BedLoad initial_;
  std::optional<rig::RigModel> rig_model_;
  std::optional<coupling::CoSimulation> cosim_;

  double dtc_ = 0.0, conditioning_s_ = 0.0, total_s_ = 0.0, fs_hz_ = 0.0, chunk_s_ = 0.0;
  std::vector<rig::RigSample> samples_;
  std::vector<coupling::TruthSample> truth_;
  bool resumable_ = false;
  fs::path vtk_dir_;
  // Simulation wall and CPU time of the earlier segments of a resumed run.
  double wall_before_s_ = 0.0, cpu_before_s_ = 0.0;
  std::chrono::steady_clock::time_point sim_start_;
  double cpu_start_s_ = 0.0, t_segment_start_ = 0.0;
  // Progress: one line rewritten every 2 s on a terminal; a new line every minute into a log file
  // (e.g. the run's log in a sweep).
  bool progress_on_tty_ = false;
  double progress_every_s_ = 60.0, last_report_ = -1.0, t_last_report_ = 0.0;
  double peak_overlap_ = 0.0, sim_wall_s_ = 0.0;
};

// 1. The bed: insert, settle without cohesion (unless asked), switch cohesion on -- or, when
// resuming, the engine state and the run state of the checkpoint.
void GdrRun::prepare_bed() {
  if (options_.resume) {
    std::ifstream in(ckpt_dir_ / "run.json");
    if (!in) throw std::invalid_argument("--resume: no checkpoint in " + ckpt_dir_.string());
    state_ = gdr_checkpoint_from_json(json::parse(in), (ckpt_dir_ / "run.json").string());
  }
  particles::BedPreparationParams prep = bed_preparation_params(sc_.bed, sc_.drum, seed_);
  if (options_.resume) {
    particles::WallSet walls;
    particles::DrumGeometry drum = prep.drum;
    if (prep.periodic_y) drum.end_caps = false;
    particles::add_drum_walls(walls, drum);
    std::ifstream in(ckpt_dir_ / "engine.bin", std::ios::binary);
    bed_.emplace(std::move(walls), particles::DemEngine::load(in));
  } else {
    if (!options_.quiet) std::cerr << "vgdr: filling and settling the bed ...\n";
    particles::BedPreparationReport report;
    bed_.emplace(particles::prepare_bed(prep, dem_material_for(sc_.material, nominal_diameter_m(sc_.bed)),
                                        dem_params(sc_.dem), &report));
    state_.settle_time_s = report.settle_time_s;
    state_.nominal_fill_fraction = report.nominal_fill_fraction;
  }
  const auto& e0 = bed_->engine();
  bed_mass_kg_ = e0.total_mass_kg();
  const auto& p0 = e0.particles();
  double mean_d = 0.0;
  for (double r : p0.radius) mean_d += 2.0 * r;
  mean_d /= static_cast<double>(std::max<std::size_t>(1, p0.size()));
  mean_d_m_ = mean_d;
  particle_count_ = p0.size();
  if (!options_.resume) {
    state_.area_settled_m2 = coupling::occupied_area_m2(p0.x, p0.z, mean_d_m_);
    const Eigen::Vector3d com = e0.center_of_mass_m();
    state_.initial_com_m = {com.x(), com.y(), com.z()};
  }
}

// 2. Which walls turn with the drum; the match between bed and rig. 3. The rig, starting in static
// equilibrium with the settled bed (its centre of mass as settled), the coupling of the two, and the
// bed placed in the rig's start pose.
void GdrRun::set_up_rig() {
  for (std::uint32_t w = 1; w < bed_->walls().wall_count(); ++w) {
    (sc_.drum.end_walls == "fixed" ? frame_walls_ : drum_walls_).push_back(w);
  }
  match_ = coupling::match_bed_to_rig(0.5 * sc_.drum.diameter_m, sc_.drum.length_m, sc_.drum.periodic, sc_.rig);
  rig_params_ = sc_.rig;
  rig_params_.drive.speed_rpm = sc_.run.speed_rpm;
  const Eigen::Vector3d com = initial_com();
  if (sc_.run.counterweight_preload_fraction) {
    rig_params_.counterweight.body.mass_kg = rig::choose_counterweight(
        rig_params_, match_.axial_scale * bed_mass_kg_, com, *sc_.run.counterweight_preload_fraction);
  }
  initial_ = rig::static_bed_load(rig_params_, match_.axial_scale * bed_mass_kg_, com);
  rig_model_.emplace(rig_params_, seed_ ^ 0x9e3779b97f4a7c15ULL, initial_);
  if (options_.resume) {
    std::ifstream in(ckpt_dir_ / "rig.txt");
    rig_model_->load(in);
  }
  cosim_.emplace(*bed_, drum_walls_, frame_walls_, *rig_model_, sc_.coupling, match_.axial_scale);
  if (options_.resume) {
    cosim_->set_last_bed_load(rig_model_->state().bed);
    return;
  }
  // The rig starts tilted by its static frame angle; the bed was settled in the untilted drum: it is
  // carried into the rig's pose with its walls (no start-up jolt), and its settled area is taken there.
  cosim_->place_settled_bed_in_rig_pose();
  const auto& p = bed_->engine().particles();
  state_.area_settled_m2 = coupling::occupied_area_m2(p.x, p.z, mean_d_m_);
}

// 4a. Conditioning and record are whole coupling intervals (e.g. 0.25 rev at 7 rpm = 2.142857 s runs
// 2.1430 s with 0.5 ms intervals); summary.json reports the times used. VTK snapshots of a run that
// can be interrupted and resumed (checkpoints, --stop-at-s) go to "<out>.checkpoint-vtk", which
// outlives the process, and move into the results at the end.
void GdrRun::set_up_loop() {
  dtc_ = sc_.coupling.interval_s;
  conditioning_s_ =
      coupling::ceil_to_coupling_interval_s(sc_.run.conditioning_revolutions * 60.0 / sc_.run.speed_rpm, dtc_);
  total_s_ = conditioning_s_ + coupling::ceil_to_coupling_interval_s(sc_.run.record_duration_s, dtc_);
  fs_hz_ = rig_params_.adc.sample_rate_hz;
  samples_.reserve(static_cast<std::size_t>(total_s_ * fs_hz_) + 16);
  truth_.reserve(samples_.capacity());
  resumable_ = options_.resume || options_.stop_at_s || sc_.output.checkpoint_interval_s > 0.0;
  const fs::path kept_vtk_dir = fs::path(ckpt_dir_.string() + "-vtk");
  if (sc_.output.vtk_interval_s > 0.0) {
    vtk_dir_ = resumable_ ? kept_vtk_dir : out_.path("vtk");
    if (resumable_ && !options_.resume) fs::remove_all(kept_vtk_dir);  // left by an earlier, abandoned run
    fs::create_directories(vtk_dir_);
  }
  chunk_s_ = std::max(sc_.coupling.interval_s, std::min(0.05, total_s_ / 200.0));
  if (options_.resume) return;
  // The largest overlap of the run (not of the fill): the engine's running peak over every step,
  // which the engine's checkpoint carries.
  bed_->engine().reset_peak_overlap();
  state_.next_dilation_s = conditioning_s_;
  state_.next_checkpoint_s = sc_.output.checkpoint_interval_s > 0 ? sc_.output.checkpoint_interval_s : total_s_ * 2;
}

// 4b. A resumed run continues the checkpoint's loop state with its samples; the VTK snapshots a
// killed segment wrote after its last checkpoint are removed and rewritten.
void GdrRun::resume_loop() {
  state_.time_s = cosim_->time_s();
  wall_before_s_ = state_.simulation_wall_time_s;
  cpu_before_s_ = state_.simulation_cpu_time_s;
  state_.segments += 1;
  read_pod_vector(ckpt_dir_ / "samples.bin", samples_);
  read_pod_vector(ckpt_dir_ / "truth.bin", truth_);
  if (!vtk_dir_.empty()) remove_vtk_snapshots_from(vtk_dir_, state_.vtk_index);  // written after the checkpoint
  // The wall poses of the last step (what a VTK snapshot at the checkpoint time shows; the next
  // step sets them anew). Checkpoints of older builds have no walls.bin.
  if (fs::exists(ckpt_dir_ / "walls.bin")) {
    std::vector<double> motions;
    read_pod_vector(ckpt_dir_ / "walls.bin", motions);
    set_wall_motion_values(bed_->walls(), motions, ckpt_dir_ / "walls.bin");
  }
  if (!options_.quiet) std::cerr << "vgdr: resuming at t = " << state_.time_s << " s from " << ckpt_dir_.string() << "\n";
}

// 4c. Condition, then record. The passes of the loop end at the earliest of: the next multiple of
// chunk_s (progress line), checkpoint, VTK snapshot, dilation snapshot, --stop-at-s and the end, all
// counted in whole coupling intervals from t = 0. Every sample is therefore taken at the same time
// whether the run is split (--stop-at-s, a kill and --resume) or not. Returns 0 at the end,
// kRunStoppedExitCode when the run stopped at --stop-at-s (with a checkpoint) and
// kRunInterruptedExitCode at a stop request (with a checkpoint when the run checkpoints).
int GdrRun::simulate() {
  progress_on_tty_ = ::isatty(STDERR_FILENO) != 0;
  progress_every_s_ = progress_on_tty_ ? 2.0 : 60.0;
  sim_start_ = std::chrono::steady_clock::now();
  cpu_start_s_ = process_cpu_s();
  double& t = state_.time_s;
  t_segment_start_ = t;
  const std::int64_t chunk_n = std::max<std::int64_t>(1, std::llround(chunk_s_ / dtc_));
  const std::int64_t end_index = interval_index(total_s_);
  constexpr std::int64_t never = std::numeric_limits<std::int64_t>::max();
  while (t < total_s_ - 1e-12) {
    const std::int64_t k = std::llround(t / dtc_);
    take_due_dilation_snapshot();  // due here only at t = 0, when there is no conditioning
    if (options_.stop_at_s && k >= interval_index(*options_.stop_at_s)) {
      write_checkpoint();
      std::printf("stopped at t = %g s; checkpoint in %s (continue with: vgdr run --resume %s)\n", t,
                  ckpt_dir_.string().c_str(), out_dir_.string().c_str());
      return kRunStoppedExitCode;
    }
    if (options_.stop_requested && options_.stop_requested->load()) {
      if (resumable_) write_checkpoint();
      return kRunInterruptedExitCode;
    }
    if (k >= interval_index(state_.next_checkpoint_s)) {
      write_checkpoint();
      state_.next_checkpoint_s += sc_.output.checkpoint_interval_s;
    }
    if (!vtk_dir_.empty() && k >= interval_index(state_.next_vtk_s)) {
      write_vtk_snapshot(vtk_dir_, state_.vtk_index++, *bed_, t);
      state_.next_vtk_s += sc_.output.vtk_interval_s;
    }
    std::int64_t k_next = std::min({end_index, (k / chunk_n + 1) * chunk_n, interval_index(state_.next_checkpoint_s),
                                    interval_index(state_.next_dilation_s)});
    if (!vtk_dir_.empty()) k_next = std::min(k_next, interval_index(state_.next_vtk_s));
    const std::int64_t k_stop = options_.stop_at_s ? interval_index(*options_.stop_at_s) : never;
    if (k_stop > k) k_next = std::min(k_next, k_stop);
    const double t_next = static_cast<double>(k_next) * dtc_;
    cosim_->advance_to(t_next, samples_, truth_);
    const double t_before = t;
    t = cosim_->time_s();
    if (!(t > t_before)) {  // internal invariant: every pass advances by >= one coupling interval
      throw std::logic_error("vgdr run: the coupled simulation did not advance at t = " + std::to_string(t) +
                             " s (target " + std::to_string(t_next) + " s)");
    }
    take_due_dilation_snapshot();
    report_progress();
    if (options_.progress) options_.progress(t, total_s_);
  }
  if (!options_.quiet && progress_on_tty_) std::fprintf(stderr, "\n");
  return 0;
}

// A dilation snapshot when one is due at the current time (the paper analyses snapshots every 0.3 s
// of the record).
void GdrRun::take_due_dilation_snapshot() {
  if (std::llround(state_.time_s / dtc_) < interval_index(state_.next_dilation_s)) return;
  const auto& p = bed_->engine().particles();
  state_.dilation_sum += coupling::occupied_area_m2(p.x, p.z, mean_d_m_) / state_.area_settled_m2 - 1.0;
  ++state_.dilation_n;
  state_.next_dilation_s += kDilationSnapshotInterval_s;
}

// The progress line (simulated time, phase, speed, ETA) when it is due.
void GdrRun::report_progress() {
  const double t = state_.time_s;
  const double wall = segment_wall_s();
  if (options_.quiet || !(wall - last_report_ > progress_every_s_ || t >= total_s_ - 1e-12)) return;
  // Rates over the time since the previous line (the first line: since the segment started), so
  // that a pause (SIGSTOP, a busy machine) does not distort the ETA for the rest of the run.
  const double since_wall_s = last_report_ < 0.0 ? wall : wall - last_report_;
  const double since_sim_s = t - (last_report_ < 0.0 ? t_segment_start_ : t_last_report_);
  last_report_ = wall;
  t_last_report_ = t;
  const double steps_per_s = since_sim_s / sc_.dem.timestep_s / since_wall_s;
  const double eta_s = since_wall_s / since_sim_s * (total_s_ - t);
  const char* const format =
      progress_on_tty_ ? "\rvgdr: t = %.2f / %.2f s (%s)  %.3g steps/s  %.3g particle-steps/s  ETA %s   "
                       : "vgdr: t = %.2f / %.2f s (%s)  %.3g steps/s  %.3g particle-steps/s  ETA %s\n";
  std::fprintf(stderr, format, t, total_s_, t < conditioning_s_ ? "conditioning" : "recording", steps_per_s,
               steps_per_s * static_cast<double>(particle_count_), eta_text(eta_s).c_str());
  std::fflush(stderr);
}

void GdrRun::write_checkpoint() {
  state_.scenario = options_.checkpoint_identity;
  state_.simulation_wall_time_s = run_wall_s();
  state_.simulation_cpu_time_s = run_cpu_s();
  const json j = gdr_checkpoint_json(state_);
  const auto write_files = [&](const fs::path& tmp) {
    write_checked_file(tmp / "engine.bin", [&](std::ostream& o) { bed_->engine().save(o); });
    write_checked_file(tmp / "rig.txt", [&](std::ostream& o) { rig_model_->save(o); });
    write_checked_file(tmp / "samples.bin", [&](std::ostream& o) { write_pod_vector(o, samples_); });
    write_checked_file(tmp / "truth.bin", [&](std::ostream& o) { write_pod_vector(o, truth_); });
    write_checked_file(tmp / "walls.bin", [&](std::ostream& o) { write_pod_vector(o, wall_motion_values(bed_->walls())); });
    write_checked_file(tmp / "run.json", [&](std::ostream& o) { o << j.dump(2) << "\n"; });
  };
  // The VTK snapshots the checkpoint counts are synced with it.
  replace_checkpoint_folder(ckpt_dir_, write_files, !vtk_dir_.empty() && resumable_ ? vtk_dir_ : fs::path());
}

// 4d. The last VTK snapshot, and the bed at the end of the run for the hopper's fill = "drum_bed"
// (scenarios/run/drum_bed.h); inside the staging folder, so committed with the rest of the results.
void GdrRun::write_final_bed() {
  if (!vtk_dir_.empty()) {
    write_vtk_snapshot(vtk_dir_, state_.vtk_index++, *bed_, state_.time_s);
    if (resumable_) fs::rename(vtk_dir_, out_.path("vtk"));  // committed with the rest of the results
  }
  peak_overlap_ = bed_->engine().peak_overlap_over_diameter();
  DrumBedHeader bh;
  bh.material = sc_.material.name;
  bh.bond_number_used = dem_material_for(sc_.material, nominal_diameter_m(sc_.bed)).bond_number;
  bh.drum_diameter_m = sc_.drum.diameter_m;
  bh.drum_length_m = sc_.drum.length_m;
  bh.periodic = sc_.drum.periodic;
  bh.time_s = state_.time_s;
  bh.speed_rpm = sc_.run.speed_rpm;
  bh.scenario = sc_.file;
  bh.seed = sc_.run.seed;
  write_file_atomically(out_.path("bed_final.csv"), drum_bed_csv_text(bed_->engine().particles(), bh));
  sim_wall_s_ = run_wall_s();
}

// 5. The record: what a DAQ would give plus the truth channels `tr`, from sample `first` (the end of
// conditioning).
dsp::Recording GdrRun::recording(std::size_t first, const std::vector<coupling::TruthSample>& tr) const {
  dsp::Recording rec = recording_from_rig_samples(samples_, first, fs_hz_, sc_.run.speed_rpm,
                                                  "vgdr run " + sc_.file + " (" + sc_.run.name + ")");
  using TS = coupling::TruthSample;
  const std::pair<const char*, double TS::*> channels[] = {
      {"truth_com_x_m", &TS::com_x_m},
      {"truth_com_z_m", &TS::com_z_m},
      {"truth_weight_moment_about_pivot_Nm", &TS::weight_moment_about_pivot_Nm},
      {"truth_wall_moment_about_pivot_Nm", &TS::wall_moment_about_pivot_Nm},
      {"truth_wall_torque_about_drum_axis_Nm", &TS::wall_torque_about_drum_axis_Nm},
      {"truth_moment_of_inertia_kg_m2", &TS::moment_of_inertia_kg_m2},
      {"truth_kinetic_energy_J", &TS::kinetic_energy_J},
      {"truth_wall_layer_omega_rad_s", &TS::wall_layer_omega_rad_s},
      {"truth_wall_layer_sliding_fraction", &TS::wall_layer_sliding_fraction},
      {"truth_cohesive_contacts", &TS::cohesive_contacts}};
  for (const auto& [name, field] : channels) rec.extra_channels.push_back({name, column(tr, field)});
  rec.metadata = record_metadata(sc_, match_.axial_scale * bed_mass_kg_);
  return rec;
}

// Wall slip into summary["truth"] (with a warning each): a bed carried by the wall has at least the
// kinetic energy of rigid rotation with the drum, and the particles touching the mantle turn with it
// unless the bed slides on it. Returns the wall layer's speed over the drum's (NaN when not measured).
double GdrRun::add_wall_slip(json& summary, const std::vector<coupling::TruthSample>& tr) const {
  using TS = coupling::TruthSample;
  const double ke_ratio = coupling::kinetic_energy_over_solid_body(
      column(tr, &TS::kinetic_energy_J), column(tr, &TS::moment_of_inertia_kg_m2), column(tr, &TS::drum_omega_rad_s));
  summary["truth"]["kinetic_energy_over_solid_body"] = std::isfinite(ke_ratio) ? json(ke_ratio) : json(nullptr);
  if (std::isfinite(ke_ratio) && ke_ratio < 1.0) {
    summary["warnings"].push_back(
        with_ratio("the bed's mean kinetic energy is ", ke_ratio,
                   " x that of rigid rotation with the drum (< 1): the bed slips on the drum wall, and the load-cell "
                   "signal shows that slip rather than avalanches (docs/validation.md, \"Wall slip\")"));
  }
  const double layer_ratio = coupling::wall_layer_speed_over_drum(column(tr, &TS::wall_layer_omega_rad_s),
                                                                  column(tr, &TS::drum_omega_rad_s));
  summary["truth"]["wall_layer_speed_over_drum"] = std::isfinite(layer_ratio) ? json(layer_ratio) : json(nullptr);
  summary["truth"]["wall_layer_sliding_fraction"] = dsp::mean(column(tr, &TS::wall_layer_sliding_fraction));
  if (std::isfinite(layer_ratio) && layer_ratio < kWallLayerSlipRatio) {
    summary["warnings"].push_back(
        with_ratio("the particles touching the drum mantle turn at ", layer_ratio,
                   " x the drum's speed on average: the bed slides on the drum wall, and the load-cell signal shows "
                   "that slip rather than avalanches (docs/validation.md, \"Wall slip\")"));
  }
  return layer_ratio;
}

// summary["bed"], with a warning when the settled bed starts loose. The reference's solid fraction:
// solid volume (bed mass / grain density) over the settled area (the same pixel count) x length.
void GdrRun::add_bed(json& summary, double dilation_percent) const {
  const double solid_volume_m3 = bed_mass_kg_ / bed_->engine().material().density_kg_m3;
  const double settled_solid_fraction = solid_volume_m3 / (state_.area_settled_m2 * sc_.drum.length_m);
  if (settled_solid_fraction < kLooseSettledBedShare * sc_.bed.packing_fraction) {
    std::string w = with_ratio("the settled bed's solid fraction is ", settled_solid_fraction,
                               ", well below bed.packing_fraction = ");
    w.append(format_number(sc_.bed.packing_fraction))
        .append(": the bed starts loose and compacts as it turns, so the dilation against it reads low "
                "(docs/dem-model.md, \"Bed preparation\")");
    summary["warnings"].push_back(w);
  }
  summary["bed"] = {{"particles", particle_count_},
                    {"mass_kg", bed_mass_kg_},
                    {"mass_full_drum_equivalent_kg", match_.axial_scale * bed_mass_kg_},
                    {"settle_time_s", state_.settle_time_s},
                    {"nominal_fill_fraction", state_.nominal_fill_fraction},
                    {"settled_solid_fraction", settled_solid_fraction},
                    {"max_overlap_over_diameter", peak_overlap_},
                    {"dilation_percent", dilation_percent},
                    {"dilation_method", "pixel count of particle centres projected on the x-z plane, cell = mean "
                                        "diameter; mean over snapshots every 0.3 s of the record vs the settled bed"}};
}

// Ground truth vs the filtered load cell on one time axis (truth_vs_filtered.png); returns the plot's
// warning (empty when none).
std::string GdrRun::write_truth_plot(const dsp::AnalysisResult& result,
                                     const std::vector<coupling::TruthSample>& tr) const {
  PlotSpec spec;
  spec.title = "Filtered load cell vs ground truth (bed weight moment about the pivot)";
  spec.x_label = "time [s]";
  spec.y_label = "filtered load-cell signal [" + result.signal_unit + "]";
  spec.y2_label = "bed weight moment about pivot, mean removed [N m]";
  std::vector<double> tt(result.filtered.size());
  for (std::size_t i = 0; i < tt.size(); ++i) tt[i] = result.start_time_s + static_cast<double>(i) / fs_hz_;
  const std::vector<double> m = dsp::remove_mean(column(tr, &coupling::TruthSample::weight_moment_about_pivot_Nm));
  PlotSeries a;
  a.title = "filtered load cell";
  a.color = "#d62728";
  decimate_envelope(tt, result.filtered, static_cast<std::size_t>(sc_.output.plot_max_points), a.x, a.y);
  PlotSeries b;
  b.title = "truth: bed weight moment";
  b.color = "#1f4e9c";
  b.second_y_axis = true;
  decimate_envelope(tt, m, static_cast<std::size_t>(sc_.output.plot_max_points), b.x, b.y);
  spec.series = {std::move(a), std::move(b)};
  return write_plot(out_.staging_dir(), "truth_vs_filtered", spec);
}

// 6. Exactly the pipeline a real recording goes through, the summary with the ground truth, the plots,
// the commit of the results folder and the run's one-line result.
void GdrRun::write_results() {
  const auto first = static_cast<std::size_t>(std::llround(conditioning_s_ * fs_hz_));
  const std::vector<coupling::TruthSample> tr(
      truth_.begin() + static_cast<std::ptrdiff_t>(std::min(first, truth_.size())), truth_.end());
  const dsp::Recording rec = recording(first, tr);
  dsp::write_recording_csv(out_.path("record.csv"), rec);
  if (options_.final_record) *options_.final_record = rec;
  dsp::AnalysisOptions aopt = analysis_options(sc_.analysis);
  if (!aopt.density_kg_m3) aopt.density_kg_m3 = std::nullopt;
  aopt.bed_weight_N = match_.axial_scale * bed_mass_kg_ * rig_params_.gravity_m_s2;
  dsp::FftPlanCache cache;
  const dsp::AnalysisResult result = dsp::analyze(rec, aopt, cache);
  std::size_t saturated = 0;
  for (std::size_t i = first; i < samples_.size(); ++i) saturated += samples_[i].saturated ? 1 : 0;

  json summary = analysis_summary_json(result, aopt);
  summary["scenario"] = {{"file", sc_.file}, {"kind", sc_.run.kind}, {"name", sc_.run.name}, {"seed", sc_.run.seed},
                         {"speed_rpm", sc_.run.speed_rpm}, {"conditioning_s", conditioning_s_},
                         {"record_duration_s", total_s_ - conditioning_s_}};
  summary["material"] = material_summary_json(sc_);
  using TS = coupling::TruthSample;
  // Ground truth: COM angle, its avalanches (drops >= 1 deg), moment of inertia (paper Fig. 10).
  const coupling::TruthStatistics truth_stats = coupling::truth_statistics(
      column(tr, &TS::com_x_m), column(tr, &TS::com_z_m), column(tr, &TS::moment_of_inertia_kg_m2), fs_hz_);
  summary["truth"] = truth_summary_json(truth_stats);
  const double layer_ratio = add_wall_slip(summary, tr);
  // Dilation: mean over snapshots every 0.3 s of the recording (documented in docs/coupling.md).
  const double dilation_percent = state_.dilation_n > 0 ? 100.0 * state_.dilation_sum / state_.dilation_n : 0.0;
  add_bed(summary, dilation_percent);
  summary["coupling"] = {{"interval_s", sc_.coupling.interval_s},
                         {"dem_steps_per_interval", cosim_->steps_per_interval()},
                         {"axial_scale", match_.axial_scale},
                         {"periodic_slice", sc_.drum.periodic}};
  const double mode_hz = rig::mode_frequency_hz(rig_params_, initial_);  // for the settled bed
  summary["rig"] = {{"mode_frequency_hz", mode_hz},
                    {"static_load_N", rig::static_load_N(rig_params_, initial_)},
                    {"counterweight_mass_kg", rig_params_.counterweight.body.mass_kg},
                    {"saturated_samples", saturated}};
  summary["timing"] = {{"wall_time_s", elapsed_s()},
                       {"simulation_wall_time_s", sim_wall_s_},
                       {"simulation_cpu_time_s", run_cpu_s()},
                       {"segments", state_.segments},
                       {"dem_steps", static_cast<double>(bed_->engine().step_count())},
                       {"particle_steps_per_s", total_s_ / sc_.dem.timestep_s * particle_count_ / sim_wall_s_}};
  if (peak_overlap_ > kSoftContactOverlapFraction) {
    summary["warnings"].push_back("maximum overlap reached " + std::to_string(100 * peak_overlap_) +
                                  " % of the diameter: consider a stiffer K1");
  }
  if (saturated > 0) summary["warnings"].push_back(std::to_string(saturated) + " load-cell samples saturated");
  std::vector<std::string> warnings;
  const auto lines = rig_lines(rig_params_, mode_hz, sc_.run.speed_rpm);
  write_analysis_outputs(out_.staging_dir(), "", result, analysed_raw_signal(rec, aopt), summary, warnings, lines);
  std::vector<std::string> late_warnings;  // written after summary.json
  if (auto w = write_truth_plot(result, tr); !w.empty()) late_warnings.push_back(w);
  out_.commit();
  std::error_code ec;
  fs::remove_all(ckpt_dir_, ec);  // the run is complete: its checkpoint is no longer needed
  print_warnings(summary, late_warnings);
  print_gdr_result(sc_, result, truth_stats, particle_count_, dilation_percent, layer_ratio,
                   out_.final_dir(), elapsed_s());
}

int run_gdr(const Scenario& sc, const fs::path& out_dir, const RunOptions& options) {
  GdrRun run(sc, out_dir, options);
  return run.run();
}

}  // namespace

int run_scenario(const Scenario& sc, const fs::path& out_dir, const RunOptions& options) {
  if (sc.run.kind == "empty_cylinder") {
    if (options.stop_at_s || options.resume) {
      throw std::invalid_argument(std::string(options.resume ? "--resume" : "--stop-at-s") +
                                  ": an empty-cylinder run (run.kind = \"empty_cylinder\", " + sc.file +
                                  ") has no checkpoints; it runs in seconds, run it whole");
    }
    return run_empty_cylinder(sc, out_dir, options);
  }
  return run_gdr(sc, out_dir, options);
}

}  // namespace vgdr::scenarios
