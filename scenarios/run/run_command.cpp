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
#include <type_traits>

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
#include "scenarios/report/plot.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/report/vtk.h"
#include "scenarios/report/version.h"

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
  std::ifstream in(checkpoint_folder(out_dir) / "run.json");
  if (!in) throw std::runtime_error("--resume: no checkpoint in " + checkpoint_folder(out_dir).string());
  const json id = json::parse(in).value("scenario", json::object());
  if (!id.contains("scenario_values")) {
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

// Below this wall_layer_speed_over_drum a run warns that its bed slides on the drum wall (a carried bed
// gives about 1; docs/validation.md, "Wall slip", for the values measured).
constexpr double kWallLayerSlipRatio = 0.5;

// A settled bed whose solid fraction is below this share of bed.packing_fraction warns that it starts
// loose: the dilation is measured against it (the default drum settles at 0.525, the paper-scale slice
// at 0.59 and, before its insertion left axial planes, 0.44; docs/dem-model.md, "Bed preparation").
constexpr double kLooseSettledBedShare = 0.8;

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
  ResultsDir out(out_dir);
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
  const auto samples = rig::run_rig(rig_params, sc.run.speed_rpm, total_s, static_cast<std::uint64_t>(sc.run.seed));
  const auto first = static_cast<std::size_t>(std::llround(conditioning_s * fs_hz));
  const dsp::Recording rec = recording_from_rig_samples(samples, first, fs_hz, sc.run.speed_rpm,
                                                        "vgdr run " + sc.file + " (empty cylinder)");
  dsp::write_recording_csv(out.path("record.csv"), rec);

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
  write_analysis_outputs(out.staging_dir(), "", result, analysed_raw_signal(rec, aopt), summary, warnings, lines);
  out.commit();
  print_warnings(summary, {});
  std::printf("empty cylinder at %g rpm: SD %.4g N in %.3g-%.3g Hz; strongest peaks:", sc.run.speed_rpm, result.sd,
              result.band_lo_hz, result.band_hi_hz);
  for (std::size_t i = 0; i < result.peaks.size() && i < 4; ++i) std::printf(" %.3g Hz", result.peaks[i].frequency_hz);
  std::printf("\nresults in %s (%.1f s)\n", out.final_dir().string().c_str(), wall_s);
  return 0;
}

template <class T>
void write_pod_vector(std::ostream& o, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::uint64_t n = v.size();
  o.write(reinterpret_cast<const char*>(&n), sizeof n);
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}

template <class T>
void read_pod_vector(const fs::path& file, std::vector<T>& v) {
  std::ifstream in(file, std::ios::binary);
  std::uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw std::runtime_error("truncated checkpoint file " + file.string());
}

// The motion of every wall as 18 numbers each (rotation column-major, translation, angular
// velocity, velocity), for a checkpoint, and back.
constexpr std::size_t kValuesPerMotion = 18;
std::vector<double> wall_motion_values(const particles::WallSet& walls) {
  std::vector<double> v;
  for (std::uint32_t w = 0; w < walls.wall_count(); ++w) {
    const particles::RigidMotion& m = walls.motion(w);
    v.insert(v.end(), m.rotation.data(), m.rotation.data() + 9);
    for (const Eigen::Vector3d* x : {&m.translation_m, &m.angular_velocity_rad_s, &m.velocity_m_s}) {
      v.insert(v.end(), x->data(), x->data() + 3);
    }
  }
  return v;
}
void set_wall_motion_values(particles::WallSet& walls, const std::vector<double>& v, const fs::path& file) {
  if (v.size() != kValuesPerMotion * walls.wall_count()) {
    throw std::runtime_error("checkpoint file " + file.string() + " holds " + std::to_string(v.size()) +
                             " numbers, the drum's walls need " + std::to_string(kValuesPerMotion * walls.wall_count()));
  }
  for (std::uint32_t w = 0; w < walls.wall_count(); ++w) {
    const double* p = v.data() + kValuesPerMotion * w;
    particles::RigidMotion m;
    m.rotation = Eigen::Map<const Eigen::Matrix3d>(p);
    m.translation_m = Eigen::Map<const Eigen::Vector3d>(p + 9);
    m.angular_velocity_rad_s = Eigen::Map<const Eigen::Vector3d>(p + 12);
    m.velocity_m_s = Eigen::Map<const Eigen::Vector3d>(p + 15);
    walls.set_motion(w, m);
  }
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

int run_gdr(const Scenario& sc, const fs::path& out_dir, const RunOptions& options) {
  ResultsDir out(out_dir);
  const auto wall_start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count(); };
  const auto seed = static_cast<std::uint64_t>(sc.run.seed);

  // 1. The bed: insert, settle without cohesion (unless asked), switch cohesion on -- or, when
  // resuming, the engine state of the checkpoint.
  const fs::path ckpt_dir = checkpoint_folder(out_dir);
  json ck;  // the checkpoint's run state (empty when starting fresh)
  if (options.resume) {
    std::ifstream in(ckpt_dir / "run.json");
    if (!in) throw std::runtime_error("--resume: no checkpoint in " + ckpt_dir.string());
    ck = json::parse(in);
  }
  particles::BedPreparationParams prep = bed_preparation_params(sc.bed, sc.drum, seed);
  particles::BedPreparationReport prep_report;
  std::optional<particles::Bed> bed_holder;
  if (options.resume) {
    particles::WallSet walls;
    particles::DrumGeometry drum = prep.drum;
    if (prep.periodic_y) drum.end_caps = false;
    particles::add_drum_walls(walls, drum);
    std::ifstream in(ckpt_dir / "engine.bin", std::ios::binary);
    bed_holder.emplace(std::move(walls), particles::DemEngine::load(in));
    prep_report.settle_time_s = ck["settle_time_s"].get<double>();
    prep_report.nominal_fill_fraction = ck["nominal_fill_fraction"].get<double>();
  } else {
    if (!options.quiet) std::cerr << "vgdr: filling and settling the bed ...\n";
    bed_holder.emplace(particles::prepare_bed(prep, dem_material_for(sc.material, nominal_diameter_m(sc.bed)), dem_params(sc.dem), &prep_report));
  }
  particles::Bed& bed = *bed_holder;
  const auto& e0 = bed.engine();
  const double bed_mass_kg = e0.total_mass_kg();
  const auto& p0 = e0.particles();
  double mean_d = 0.0;
  for (double r : p0.radius) mean_d += 2.0 * r;
  mean_d /= static_cast<double>(std::max<std::size_t>(1, p0.size()));
  const double area_settled =
      options.resume ? ck["area_settled_m2"].get<double>() : coupling::occupied_area_m2(p0.x, p0.z, mean_d);

  // 2. Which walls turn with the drum; the match between bed and rig.
  std::vector<std::uint32_t> drum_walls{0}, frame_walls;
  for (std::uint32_t w = 1; w < bed.walls().wall_count(); ++w) {
    (sc.drum.end_walls == "fixed" ? frame_walls : drum_walls).push_back(w);
  }
  const coupling::BedRigMatch match =
      coupling::match_bed_to_rig(0.5 * sc.drum.diameter_m, sc.drum.length_m, sc.drum.periodic, sc.rig);

  // 3. The rig, starting in static equilibrium with the settled bed.
  rig::RigParams rig_params = sc.rig;
  rig_params.drive.speed_rpm = sc.run.speed_rpm;
  const Eigen::Vector3d com =
      options.resume ? Eigen::Vector3d(ck["initial_com_m"][0].get<double>(), ck["initial_com_m"][1].get<double>(),
                                       ck["initial_com_m"][2].get<double>())
                     : e0.center_of_mass_m();
  if (sc.run.counterweight_preload_fraction) {
    rig_params.counterweight.body.mass_kg = rig::choose_counterweight(
        rig_params, match.axial_scale * bed_mass_kg, com, *sc.run.counterweight_preload_fraction);
  }
  const rig::BedLoad initial = rig::static_bed_load(rig_params, match.axial_scale * bed_mass_kg, com);
  rig::RigModel rig_model(rig_params, seed ^ 0x9e3779b97f4a7c15ULL, initial);
  if (options.resume) {
    std::ifstream in(ckpt_dir / "rig.txt");
    rig_model.load(in);
  }
  coupling::CoSimulation cosim(bed, drum_walls, frame_walls, rig_model, sc.coupling, match.axial_scale);
  if (options.resume) cosim.set_last_bed_load(rig_model.state().bed);

  // 4. Condition, then record, with a progress line and optional VTK snapshots.
  // Conditioning and record are whole coupling intervals (e.g. 0.25 rev at 7 rpm = 2.142857 s runs
  // 2.1430 s with 0.5 ms intervals); summary.json reports the times used.
  const double dtc = sc.coupling.interval_s;
  const double conditioning_s =
      coupling::ceil_to_coupling_interval_s(sc.run.conditioning_revolutions * 60.0 / sc.run.speed_rpm, dtc);
  const double total_s = conditioning_s + coupling::ceil_to_coupling_interval_s(sc.run.record_duration_s, dtc);
  const double fs_hz = rig_params.adc.sample_rate_hz;
  std::vector<rig::RigSample> samples;
  std::vector<coupling::TruthSample> truth;
  samples.reserve(static_cast<std::size_t>(total_s * fs_hz) + 16);
  truth.reserve(samples.capacity());
  // VTK snapshots of a run that can be interrupted and resumed (checkpoints, --stop-at-s) go to
  // "<out>.checkpoint-vtk", which outlives the process, and move into the results at the end; the
  // snapshots a killed segment wrote after its last checkpoint are removed on resume and rewritten.
  const bool resumable = options.resume || options.stop_at_s || sc.output.checkpoint_interval_s > 0.0;
  const fs::path kept_vtk_dir = fs::path(ckpt_dir.string() + "-vtk");
  fs::path vtk_dir;
  if (sc.output.vtk_interval_s > 0.0) {
    vtk_dir = resumable ? kept_vtk_dir : out.path("vtk");
    if (resumable && !options.resume) fs::remove_all(kept_vtk_dir);  // left by an earlier, abandoned run
    fs::create_directories(vtk_dir);
  }
  const double chunk_s = std::max(sc.coupling.interval_s, std::min(0.05, total_s / 200.0));
  const std::uint64_t particle_count = p0.size();
  double t = 0.0, next_vtk = 0.0, last_report = -1.0, t_last_report = 0.0, dilation_sum = 0.0;
  int vtk_index = 0, dilation_n = 0;
  // The largest overlap of the run (not of the fill): the engine's running peak over every step,
  // which the engine's checkpoint carries.
  if (!options.resume) bed.engine().reset_peak_overlap();
  // Simulation wall time of the earlier segments of a resumed run, and the number of segments.
  double wall_before_s = 0.0, cpu_before_s = 0.0;  // and the CPU time of all threads
  int segments = 1;
  double next_dilation = conditioning_s;
  double next_checkpoint = sc.output.checkpoint_interval_s > 0 ? sc.output.checkpoint_interval_s : total_s * 2;
  if (options.resume) {
    t = cosim.time_s();
    next_vtk = ck["next_vtk_s"].get<double>();
    vtk_index = ck["vtk_index"].get<int>();
    dilation_sum = ck["dilation_sum"].get<double>();
    dilation_n = ck["dilation_n"].get<int>();
    next_dilation = ck["next_dilation_s"].get<double>();
    next_checkpoint = ck["next_checkpoint_s"].get<double>();
    wall_before_s = ck.value("simulation_wall_time_s", 0.0);
    cpu_before_s = ck.value("simulation_cpu_time_s", 0.0);
    segments = ck.value("segments", 1) + 1;
    read_pod_vector(ckpt_dir / "samples.bin", samples);
    read_pod_vector(ckpt_dir / "truth.bin", truth);
    if (!vtk_dir.empty()) remove_vtk_snapshots_from(vtk_dir, vtk_index);  // written after the checkpoint
    // The wall poses of the last step (what a VTK snapshot at the checkpoint time shows; the next
    // step sets them anew). Checkpoints of older builds have no walls.bin.
    if (fs::exists(ckpt_dir / "walls.bin")) {
      std::vector<double> motions;
      read_pod_vector(ckpt_dir / "walls.bin", motions);
      set_wall_motion_values(bed.walls(), motions, ckpt_dir / "walls.bin");
    }
    if (!options.quiet) std::cerr << "vgdr: resuming at t = " << t << " s from " << ckpt_dir.string() << "\n";
  }
  // Progress: one line rewritten every 2 s on a terminal; a new line every minute into a log file
  // (e.g. the run's log in a sweep).
  const bool progress_on_tty = ::isatty(STDERR_FILENO) != 0;
  const double progress_every_s = progress_on_tty ? 2.0 : 60.0;
  const char* const progress_format =
      progress_on_tty ? "\rvgdr: t = %.2f / %.2f s (%s)  %.3g steps/s  %.3g particle-steps/s  ETA %s   "
                      : "vgdr: t = %.2f / %.2f s (%s)  %.3g steps/s  %.3g particle-steps/s  ETA %s\n";
  const auto sim_start = std::chrono::steady_clock::now();
  const double cpu_start_s = process_cpu_s();
  const auto segment_wall_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - sim_start).count();
  };
  // Simulation wall and CPU time over every segment so far (the fill and settle not included).
  const auto run_wall_s = [&] { return wall_before_s + segment_wall_s(); };
  const auto run_cpu_s = [&] { return cpu_before_s + process_cpu_s() - cpu_start_s; };
  const double t_segment_start = t;
  auto write_checkpoint = [&] {
    json j;
    j["time_s"] = t;
    j["next_vtk_s"] = next_vtk;
    j["vtk_index"] = vtk_index;
    j["dilation_sum"] = dilation_sum;
    j["dilation_n"] = dilation_n;
    j["next_dilation_s"] = next_dilation;
    j["next_checkpoint_s"] = next_checkpoint;
    j["area_settled_m2"] = area_settled;
    j["initial_com_m"] = {com.x(), com.y(), com.z()};
    j["settle_time_s"] = prep_report.settle_time_s;
    j["nominal_fill_fraction"] = prep_report.nominal_fill_fraction;
    j["scenario"] = options.checkpoint_identity;
    j["simulation_wall_time_s"] = run_wall_s();
    j["simulation_cpu_time_s"] = run_cpu_s();
    j["segments"] = segments;
    const fs::path tmp = fs::path(ckpt_dir.string() + ".tmp");
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    // Every file is checked after it is closed and synced to disk before the renames, so a full disk
    // or an I/O error stops the run with the previous checkpoint intact.
    write_checked_file(tmp / "engine.bin", [&](std::ostream& o) { bed.engine().save(o); });
    write_checked_file(tmp / "rig.txt", [&](std::ostream& o) { rig_model.save(o); });
    write_checked_file(tmp / "samples.bin", [&](std::ostream& o) { write_pod_vector(o, samples); });
    write_checked_file(tmp / "truth.bin", [&](std::ostream& o) { write_pod_vector(o, truth); });
    write_checked_file(tmp / "walls.bin", [&](std::ostream& o) { write_pod_vector(o, wall_motion_values(bed.walls())); });
    write_checked_file(tmp / "run.json", [&](std::ostream& o) { o << j.dump(2) << "\n"; });
    sync_path(tmp);
    if (!vtk_dir.empty() && resumable) sync_path(vtk_dir);  // the snapshots the checkpoint counts
    // Replace the previous checkpoint so that a kill at any moment leaves one complete checkpoint:
    // in ckpt_dir, or (between the two renames) in ckpt_dir.old, which recover_checkpoint() restores.
    const fs::path old = fs::path(ckpt_dir.string() + ".old");
    fs::remove_all(old);
    if (fs::exists(ckpt_dir)) fs::rename(ckpt_dir, old);
    fs::rename(tmp, ckpt_dir);
    sync_path(fs::absolute(ckpt_dir).parent_path());
    fs::remove_all(old);
  };
  // The passes of the loop below end at the earliest of: the next multiple of chunk_s (progress
  // line), checkpoint, VTK snapshot, dilation snapshot, --stop-at-s and the end, all counted in whole
  // coupling intervals from t = 0. Every sample is therefore taken at the same time whether the run
  // is split (--stop-at-s, a kill and --resume) or not.
  const auto interval_index = [dtc](double time_s) {  // first coupling-interval index at or after time_s
    return static_cast<std::int64_t>(std::llround(coupling::ceil_to_coupling_interval_s(time_s, dtc) / dtc));
  };
  const std::int64_t chunk_n = std::max<std::int64_t>(1, std::llround(chunk_s / dtc));
  const std::int64_t end_index = interval_index(total_s);
  constexpr std::int64_t never = std::numeric_limits<std::int64_t>::max();
  while (t < total_s - 1e-12) {
    const std::int64_t k = std::llround(t / dtc);
    if (options.stop_at_s && k >= interval_index(*options.stop_at_s)) {
      write_checkpoint();
      std::printf("stopped at t = %g s; checkpoint in %s (continue with: vgdr run --resume %s)\n", t,
                  ckpt_dir.string().c_str(), out_dir.string().c_str());
      return 3;
    }
    if (k >= interval_index(next_checkpoint)) {
      write_checkpoint();
      next_checkpoint += sc.output.checkpoint_interval_s;
    }
    if (!vtk_dir.empty() && k >= interval_index(next_vtk)) {
      write_vtk_snapshot(vtk_dir, vtk_index++, bed, t);
      next_vtk += sc.output.vtk_interval_s;
    }
    std::int64_t k_next = std::min({end_index, (k / chunk_n + 1) * chunk_n, interval_index(next_checkpoint),
                                    interval_index(next_dilation)});
    if (!vtk_dir.empty()) k_next = std::min(k_next, interval_index(next_vtk));
    const std::int64_t k_stop = options.stop_at_s ? interval_index(*options.stop_at_s) : never;
    if (k_stop > k) k_next = std::min(k_next, k_stop);
    const double t_next = static_cast<double>(k_next) * dtc;
    cosim.advance_to(t_next, samples, truth);
    const double t_before = t;
    t = cosim.time_s();
    if (!(t > t_before)) {  // internal invariant: every pass advances by >= one coupling interval
      throw std::logic_error("vgdr run: the coupled simulation did not advance at t = " + std::to_string(t) +
                             " s (target " + std::to_string(t_next) + " s)");
    }
    if (std::llround(t / dtc) >= interval_index(next_dilation)) {  // the paper analyses snapshots every 0.3 s
      const auto& p = bed.engine().particles();
      dilation_sum += coupling::occupied_area_m2(p.x, p.z, mean_d) / area_settled - 1.0;
      ++dilation_n;
      next_dilation += 0.3;
    }
    const double wall = segment_wall_s();
    if (!options.quiet && (wall - last_report > progress_every_s || t >= total_s - 1e-12)) {
      // Rates over the time since the previous line (the first line: since the segment started), so
      // that a pause (SIGSTOP, a busy machine) does not distort the ETA for the rest of the run.
      const double since_wall_s = last_report < 0.0 ? wall : wall - last_report;
      const double since_sim_s = t - (last_report < 0.0 ? t_segment_start : t_last_report);
      last_report = wall;
      t_last_report = t;
      const double steps_per_s = since_sim_s / sc.dem.timestep_s / since_wall_s;
      const double eta_s = since_wall_s / since_sim_s * (total_s - t);
      std::fprintf(stderr, progress_format, t, total_s, t < conditioning_s ? "conditioning" : "recording",
                   steps_per_s, steps_per_s * static_cast<double>(particle_count), eta_text(eta_s).c_str());
      std::fflush(stderr);
    }
  }
  if (!options.quiet && progress_on_tty) std::fprintf(stderr, "\n");
  if (!vtk_dir.empty()) {
    write_vtk_snapshot(vtk_dir, vtk_index++, bed, t);
    if (resumable) fs::rename(vtk_dir, out.path("vtk"));  // committed with the rest of the results
  }
  const double peak_overlap = bed.engine().peak_overlap_over_diameter();
  {
    // The bed at the end of the run, for the hopper's fill = "drum_bed" (scenarios/run/drum_bed.h);
    // inside the staging folder, so committed with the rest of the results.
    DrumBedHeader bh;
    bh.material = sc.material.name;
    bh.bond_number_used = dem_material_for(sc.material, nominal_diameter_m(sc.bed)).bond_number;
    bh.drum_diameter_m = sc.drum.diameter_m;
    bh.drum_length_m = sc.drum.length_m;
    bh.periodic = sc.drum.periodic;
    bh.time_s = t;
    bh.speed_rpm = sc.run.speed_rpm;
    bh.scenario = sc.file;
    bh.seed = sc.run.seed;
    write_file_atomically(out.path("bed_final.csv"), drum_bed_csv_text(bed.engine().particles(), bh));
  }
  const double sim_wall_s = run_wall_s();

  // 5. The record: what a DAQ would give plus the truth channels, from the end of conditioning.
  const auto first = static_cast<std::size_t>(std::llround(conditioning_s * fs_hz));
  dsp::Recording rec = recording_from_rig_samples(samples, first, fs_hz, sc.run.speed_rpm,
                                                  "vgdr run " + sc.file + " (" + sc.run.name + ")");
  std::vector<coupling::TruthSample> tr(truth.begin() + static_cast<std::ptrdiff_t>(std::min(first, truth.size())),
                                        truth.end());
  using TS = coupling::TruthSample;
  rec.extra_channels.push_back({"truth_com_x_m", column(tr, &TS::com_x_m)});
  rec.extra_channels.push_back({"truth_com_z_m", column(tr, &TS::com_z_m)});
  rec.extra_channels.push_back({"truth_weight_moment_about_pivot_Nm", column(tr, &TS::weight_moment_about_pivot_Nm)});
  rec.extra_channels.push_back({"truth_wall_moment_about_pivot_Nm", column(tr, &TS::wall_moment_about_pivot_Nm)});
  rec.extra_channels.push_back({"truth_wall_torque_about_drum_axis_Nm", column(tr, &TS::wall_torque_about_drum_axis_Nm)});
  rec.extra_channels.push_back({"truth_moment_of_inertia_kg_m2", column(tr, &TS::moment_of_inertia_kg_m2)});
  rec.extra_channels.push_back({"truth_kinetic_energy_J", column(tr, &TS::kinetic_energy_J)});
  rec.extra_channels.push_back({"truth_wall_layer_omega_rad_s", column(tr, &TS::wall_layer_omega_rad_s)});
  rec.extra_channels.push_back({"truth_wall_layer_sliding_fraction", column(tr, &TS::wall_layer_sliding_fraction)});
  rec.extra_channels.push_back({"truth_cohesive_contacts", column(tr, &TS::cohesive_contacts)});
  dsp::write_recording_csv(out.path("record.csv"), rec);

  // 6. Exactly the pipeline a real recording goes through.
  dsp::AnalysisOptions aopt = analysis_options(sc.analysis);
  if (!aopt.density_kg_m3) aopt.density_kg_m3 = std::nullopt;
  const double bed_weight_N = match.axial_scale * bed_mass_kg * rig_params.gravity_m_s2;
  aopt.bed_weight_N = bed_weight_N;
  dsp::FftPlanCache cache;
  const dsp::AnalysisResult result = dsp::analyze(rec, aopt, cache);
  std::size_t saturated = 0;
  for (std::size_t i = first; i < samples.size(); ++i) saturated += samples[i].saturated ? 1 : 0;

  json summary = analysis_summary_json(result, aopt);
  summary["scenario"] = {{"file", sc.file}, {"kind", sc.run.kind}, {"name", sc.run.name}, {"seed", sc.run.seed},
                         {"speed_rpm", sc.run.speed_rpm}, {"conditioning_s", conditioning_s},
                         {"record_duration_s", total_s - conditioning_s}};
  summary["material"] = {{"name", sc.material.name}, {"description", sc.material.description},
                         {"bond_number", sc.material.dem.bond_number},
                         {"bond_number_reference_diameter_m", sc.material.bond_number_reference_diameter_m},
                         {"bond_number_used", dem_material_for(sc.material, nominal_diameter_m(sc.bed)).bond_number},
                         {"paper_bond_number", sc.material.paper_bond_number},
                         {"paper_flow_index", sc.material.paper_flow_index},
                         {"mu_s_pp", sc.material.dem.mu_s_pp},
                         {"mu_d_pp", sc.material.dem.mu_d_pp}, {"mu_s_pw", sc.material.dem.mu_s_pw},
                         {"mu_d_pw", sc.material.dem.mu_d_pw}, {"restitution", sc.material.dem.restitution},
                         {"K1_N_m", sc.material.dem.K1_N_m}};
  // Ground truth: COM angle, its avalanches (drops >= 1 deg), moment of inertia (paper Fig. 10).
  const coupling::TruthStatistics truth_stats = coupling::truth_statistics(
      column(tr, &TS::com_x_m), column(tr, &TS::com_z_m), column(tr, &TS::moment_of_inertia_kg_m2), fs_hz);
  summary["truth"] = {{"com_angle_mean_deg", truth_stats.com_angle_mean_deg},
                      {"com_angle_sd_deg", truth_stats.com_angle_sd_deg},
                      {"moment_of_inertia_mean_kg_m2", truth_stats.moment_of_inertia_mean_kg_m2},
                      {"moment_of_inertia_sd_kg_m2", truth_stats.moment_of_inertia_sd_kg_m2},
                      {"moment_of_inertia_rsd_percent",
                       100.0 * truth_stats.moment_of_inertia_sd_kg_m2 / truth_stats.moment_of_inertia_mean_kg_m2},
                      {"avalanches", truth_stats.avalanches},
                      {"avalanche_mean_drop_deg", truth_stats.avalanche_mean_drop_deg},
                      {"avalanche_rate_hz", truth_stats.avalanche_rate_hz},
                      {"avalanche_drop_deg", coupling::TruthStatisticsOptions{}.avalanche_drop_deg},
                      {"avalanche_definition", "a drop of the bed's centre-of-mass angle about the drum axis by at "
                                               "least avalanche_drop_deg (coupling/bed_metrics.h)"}};
  // Wall slip: a bed carried by the wall has at least the kinetic energy of rigid rotation with the drum.
  const double ke_ratio = coupling::kinetic_energy_over_solid_body(
      column(tr, &TS::kinetic_energy_J), column(tr, &TS::moment_of_inertia_kg_m2), column(tr, &TS::drum_omega_rad_s));
  summary["truth"]["kinetic_energy_over_solid_body"] = std::isfinite(ke_ratio) ? json(ke_ratio) : json(nullptr);
  if (std::isfinite(ke_ratio) && ke_ratio < 1.0) {
    summary["warnings"].push_back(
        with_ratio("the bed's mean kinetic energy is ", ke_ratio,
                   " x that of rigid rotation with the drum (< 1): the bed slips on the drum wall, and the load-cell "
                   "signal shows that slip rather than avalanches (docs/validation.md, \"Wall slip\")"));
  }
  // Wall slip, directly: the particles touching the mantle turn with it unless the bed slides on it.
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
  // Dilation: mean over snapshots every 0.3 s of the recording (documented in docs/coupling.md).
  const double dilation_percent = dilation_n > 0 ? 100.0 * dilation_sum / dilation_n : 0.0;
  // The reference's solid fraction: solid volume (bed mass / grain density) over the settled area (the
  // same pixel count) x length.
  const double solid_volume_m3 = bed_mass_kg / bed.engine().material().density_kg_m3;
  const double settled_solid_fraction = solid_volume_m3 / (area_settled * sc.drum.length_m);
  if (settled_solid_fraction < kLooseSettledBedShare * sc.bed.packing_fraction) {
    std::string w = with_ratio("the settled bed's solid fraction is ", settled_solid_fraction,
                               ", well below bed.packing_fraction = ");
    w.append(format_number(sc.bed.packing_fraction))
        .append(": the bed starts loose and compacts as it turns, so the dilation against it reads low "
                "(docs/dem-model.md, \"Bed preparation\")");
    summary["warnings"].push_back(w);
  }
  summary["bed"] = {{"particles", particle_count},
                    {"mass_kg", bed_mass_kg},
                    {"mass_full_drum_equivalent_kg", match.axial_scale * bed_mass_kg},
                    {"settle_time_s", prep_report.settle_time_s},
                    {"nominal_fill_fraction", prep_report.nominal_fill_fraction},
                    {"settled_solid_fraction", settled_solid_fraction},
                    {"max_overlap_over_diameter", peak_overlap},
                    {"dilation_percent", dilation_percent},
                    {"dilation_method", "pixel count of particle centres projected on the x-z plane, cell = mean "
                                        "diameter; mean over snapshots every 0.3 s of the record vs the settled bed"}};
  summary["coupling"] = {{"interval_s", sc.coupling.interval_s},
                         {"dem_steps_per_interval", cosim.steps_per_interval()},
                         {"axial_scale", match.axial_scale},
                         {"periodic_slice", sc.drum.periodic}};
  const double mode_hz = rig::mode_frequency_hz(rig_params, initial);  // for the settled bed
  summary["rig"] = {{"mode_frequency_hz", mode_hz},
                    {"static_load_N", rig::static_load_N(rig_params, initial)},
                    {"counterweight_mass_kg", rig_params.counterweight.body.mass_kg},
                    {"saturated_samples", saturated}};
  summary["timing"] = {{"wall_time_s", elapsed()},
                       {"simulation_wall_time_s", sim_wall_s},
                       {"simulation_cpu_time_s", run_cpu_s()},
                       {"segments", segments},
                       {"dem_steps", static_cast<double>(bed.engine().step_count())},
                       {"particle_steps_per_s", total_s / sc.dem.timestep_s * particle_count / sim_wall_s}};
  if (peak_overlap > 0.01) {
    summary["warnings"].push_back("maximum overlap reached " + std::to_string(100 * peak_overlap) +
                                  " % of the diameter: consider a stiffer K1");
  }
  if (saturated > 0) summary["warnings"].push_back(std::to_string(saturated) + " load-cell samples saturated");
  std::vector<std::string> warnings;
  const auto lines = rig_lines(rig_params, mode_hz, sc.run.speed_rpm);
  write_analysis_outputs(out.staging_dir(), "", result, analysed_raw_signal(rec, aopt), summary, warnings, lines);

  // Ground truth vs the filtered load cell on one time axis.
  std::vector<std::string> late_warnings;  // written after summary.json
  {
    PlotSpec spec;
    spec.title = "Filtered load cell vs ground truth (bed weight moment about the pivot)";
    spec.x_label = "time [s]";
    spec.y_label = "filtered load-cell signal [" + result.signal_unit + "]";
    spec.y2_label = "bed weight moment about pivot, mean removed [N m]";
    std::vector<double> tt(result.filtered.size());
    for (std::size_t i = 0; i < tt.size(); ++i) tt[i] = result.start_time_s + static_cast<double>(i) / fs_hz;
    const std::vector<double> m = dsp::remove_mean(column(tr, &TS::weight_moment_about_pivot_Nm));
    PlotSeries a;
    a.title = "filtered load cell";
    a.color = "#d62728";
    decimate_envelope(tt, result.filtered, static_cast<std::size_t>(sc.output.plot_max_points), a.x, a.y);
    PlotSeries b;
    b.title = "truth: bed weight moment";
    b.color = "#1f4e9c";
    b.second_y_axis = true;
    decimate_envelope(tt, m, static_cast<std::size_t>(sc.output.plot_max_points), b.x, b.y);
    spec.series = {std::move(a), std::move(b)};
    if (auto w = write_plot(out.staging_dir(), "truth_vs_filtered", spec); !w.empty()) late_warnings.push_back(w);
  }
  out.commit();
  {
    std::error_code ec;
    fs::remove_all(ckpt_dir, ec);  // the run is complete: its checkpoint is no longer needed
  }
  print_warnings(summary, late_warnings);
  char layer_text[64] = "";
  if (std::isfinite(layer_ratio))
    std::snprintf(layer_text, sizeof layer_text, ", wall layer at %.2g x the drum speed", layer_ratio);
  std::printf("%s at %g rpm: %zu particles, RSD %.4g%s %% (SD %.4g %s in %.3g-%.3g Hz), %zu avalanches in the signal, "
              "%zu in the bed (COM angle drops >= 1 deg), dilation %.3g %%%s\n"
              "results in %s (%.0f s)\n",
              sc.material.name.c_str(), sc.run.speed_rpm, static_cast<std::size_t>(particle_count), result.rsd_percent,
              plus_minus_text(result.rsd_se_percent).c_str(), result.sd, result.signal_unit.c_str(), result.band_lo_hz, result.band_hi_hz,
              result.avalanches.events.size(), truth_stats.avalanches, dilation_percent, layer_text,
              out.final_dir().string().c_str(), elapsed());
  return 0;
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
