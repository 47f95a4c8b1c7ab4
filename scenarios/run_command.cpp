#include "scenarios/run_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numbers>

#include "rig/rig_model.h"
#include "rig/statics.h"
#include "scenarios/analysis_report.h"
#include "scenarios/results_dir.h"
#include "scenarios/version.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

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
  const auto samples = rig::run_rig(sc.rig, sc.run.speed_rpm, total_s, static_cast<std::uint64_t>(sc.run.seed));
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
  summary["rig"] = {{"frame_inertia_about_pivot_kg_m2", rig::frame_inertia_about_pivot(sc.rig)},
                    {"mode_frequency_hz", rig::mode_frequency_hz(sc.rig)},
                    {"static_load_N", rig::static_load_N(sc.rig)},
                    {"saturated_samples", saturated}};
  if (saturated > 0) {
    summary["warnings"].push_back(std::to_string(saturated) + " load-cell samples saturated (beyond range)");
  }
  summary["wall_time_s"] = wall_s;
  std::vector<std::string> warnings;
  write_analysis_outputs(out.staging_dir(), "", result, analysed_raw_signal(rec, aopt), summary, warnings);
  out.commit();
  for (const auto& w : result.warnings) std::cerr << "vgdr: warning: " << w << '\n';
  for (const auto& w : warnings) std::cerr << "vgdr: warning: " << w << '\n';
  std::printf("empty cylinder at %g rpm: SD %.4g N in %.3g-%.3g Hz; strongest peaks:", sc.run.speed_rpm, result.sd,
              result.band_lo_hz, result.band_hi_hz);
  for (std::size_t i = 0; i < result.peaks.size() && i < 4; ++i) std::printf(" %.3g Hz", result.peaks[i].frequency_hz);
  std::printf("\nresults in %s (%.1f s)\n", out.final_dir().string().c_str(), wall_s);
  return 0;
}

}  // namespace

int run_scenario(const Scenario& sc, const fs::path& out_dir, const RunOptions& options) {
  if (sc.run.kind == "empty_cylinder") return run_empty_cylinder(sc, out_dir, options);
  throw ScenarioError(sc.file + ": run.kind = \"" + sc.run.kind + "\" is not available in this build yet");
}

}  // namespace vgdr::scenarios
