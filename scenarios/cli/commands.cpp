#include "scenarios/cli/commands.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string_view>

#include "dsp/statistics.h"
#include "scenarios/report/analysis_report.h"
#include "scenarios/report/demo_recording.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/schema/bed_schema.h"
#include "scenarios/schema/scenario.h"
#include "scenarios/schema/schema.h"
#include "rig/rsd_references.h"
#include "rig/statics.h"
#include "scenarios/studies/sweep.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
double parse_double(const std::string& s, const std::string& what) {
  double v = 0.0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v)) {
    throw std::invalid_argument(what + ": '" + s + "' is not a finite number");
  }
  return v;
}

void print_warnings(const std::vector<std::string>& warnings, const std::string& what) {
  for (const auto& w : warnings) std::cerr << "vgdr: warning (" << what << "): " << w << '\n';
}
}  // namespace

std::pair<double, double> parse_band(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    throw std::invalid_argument("--band '" + text + "': expected lo:hi in Hz, e.g. 0.1:5");
  }
  const double lo = parse_double(text.substr(0, colon), "--band low edge");
  const double hi = parse_double(text.substr(colon + 1), "--band high edge");
  if (!(lo > 0.0) || !(hi > lo)) {
    throw std::invalid_argument("--band '" + text + "': need 0 < lo < hi (Hz)");
  }
  return {lo, hi};
}

LineSpec parse_line_spec(const std::string& text) {
  const std::string usage = "--line '" + text + "': expected NAME=HZ[:WINDOW] or NAME=K/rev[:WINDOW], e.g. "
                            "vibration=180 or wobble=2/rev:0.1 (WINDOW: relative half-width in (0, 1), default 0.1)";
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw std::invalid_argument(usage);
  LineSpec spec;
  spec.name = text.substr(0, eq);
  std::string value = text.substr(eq + 1);
  if (const auto colon = value.find(':'); colon != std::string::npos) {
    spec.relative_window = parse_double(value.substr(colon + 1), "--line '" + text + "' window");
    value = value.substr(0, colon);
  }
  constexpr std::string_view per_rev = "/rev";
  if (value.size() > per_rev.size() && value.ends_with(per_rev)) {
    spec.per_revolution = true;
    value.resize(value.size() - per_rev.size());
  }
  spec.value = parse_double(value, "--line '" + text + "' frequency");
  if (!(spec.value > 0)) throw std::invalid_argument("--line '" + text + "': the frequency must be > 0");
  if (!(spec.relative_window > 0 && spec.relative_window < 1))
    throw std::invalid_argument("--line '" + text + "': the window must be in (0, 1)");
  return spec;
}

std::vector<LineSpec> parse_line_specs(const std::vector<std::string>& texts) {
  std::vector<LineSpec> specs;
  specs.reserve(texts.size());
  for (const auto& t : texts) specs.push_back(parse_line_spec(t));
  return specs;
}

std::vector<dsp::ExpectedLine> expected_lines(const std::vector<LineSpec>& specs, std::optional<double> speed_rpm,
                                              const std::string& source) {
  std::vector<dsp::ExpectedLine> lines;
  for (const LineSpec& l : specs) {
    if (l.per_revolution && !(speed_rpm && *speed_rpm > 0)) {
      throw std::invalid_argument("--line " + l.name + "=" + format_number(l.value) + "/rev: " + source +
                                  " has no drum speed ('# speed_rpm = ...' line or --rpm)");
    }
    lines.push_back({l.name, l.per_revolution ? l.value * *speed_rpm / 60.0 : l.value, l.relative_window});
  }
  return lines;
}

std::span<const RsdReferenceName> rsd_reference_names() {
  static constexpr RsdReferenceName kNames[] = {
      {"bed-weight", dsp::RsdReference::bed_weight},
      {"load-cell-mean", dsp::RsdReference::raw_mean},
      {"load-cell-full-scale", dsp::RsdReference::load_cell_full_scale},
      {"sd-grams", dsp::RsdReference::sd_grams},
      {"sd-cm3", dsp::RsdReference::sd_cm3},
  };
  return kNames;
}

dsp::RsdReference parse_rsd_reference(const std::string& text) {
  std::string allowed;
  for (const auto& n : rsd_reference_names()) {
    if (text == n.name) return n.kind;
    allowed += (allowed.empty() ? "" : ", ") + std::string(n.name);
  }
  throw std::invalid_argument("--rsd-reference '" + text + "': allowed values are " + allowed);
}

dsp::AnalysisOptions make_analysis_options(const AnalyzeCliOptions& cli) {
  dsp::AnalysisOptions o;
  if (cli.rsd_reference) o.rsd_reference = parse_rsd_reference(*cli.rsd_reference);
  if (cli.rig_scenario) o.load_cell_full_scale_N = read_scenario(*cli.rig_scenario).rig.load_cell.range_N;
  if (o.rsd_reference == dsp::RsdReference::load_cell_full_scale && !cli.rig_scenario)
    throw std::invalid_argument("--rsd-reference load-cell-full-scale needs --rig-scenario FILE (the rig's "
                                "load_cell.range_N)");
  if (o.rsd_reference == dsp::RsdReference::bed_weight && !cli.bed_mass_kg)
    throw std::invalid_argument("--rsd-reference bed-weight needs --bed-mass-kg");
  if (o.rsd_reference == dsp::RsdReference::sd_cm3 && !cli.density_kg_m3)
    throw std::invalid_argument("--rsd-reference sd-cm3 needs --density-kg-m3 (the volume signal)");
  std::tie(o.band_lo_hz, o.band_hi_hz) = parse_band(cli.band);
  if (cli.filter == "brick-wall") {
    o.filter = dsp::FilterKind::brickwall;
  } else if (cli.filter == "butterworth") {
    o.filter = dsp::FilterKind::butterworth;
  } else {
    throw std::invalid_argument("--filter '" + cli.filter + "': allowed values are brick-wall, butterworth");
  }
  o.butterworth.order = cli.butterworth_order;
  if (cli.spectrum == "periodogram") {
    o.spectrum_method = dsp::SpectrumMethod::periodogram;
  } else if (cli.spectrum == "welch") {
    o.spectrum_method = dsp::SpectrumMethod::welch;
  } else {
    throw std::invalid_argument("--spectrum '" + cli.spectrum + "': allowed values are periodogram, welch");
  }
  if (cli.density_kg_m3) {
    if (!(*cli.density_kg_m3 > 0.0)) throw std::invalid_argument("--density-kg-m3 must be > 0");
    o.density_kg_m3 = cli.density_kg_m3;
  }
  if (cli.bed_mass_kg) {
    if (!(*cli.bed_mass_kg > 0.0)) throw std::invalid_argument("--bed-mass-kg must be > 0");
    o.bed_weight_N = *cli.bed_mass_kg * kStandardGravity_m_s2;
  }
  if (cli.calibration) {
    const std::string& c = *cli.calibration;
    const auto colon = c.find(':');
    dsp::CountsCalibration cal;
    cal.newtons_per_count = parse_double(c.substr(0, colon), "--calibration N per count");
    if (colon != std::string::npos) cal.offset_counts = parse_double(c.substr(colon + 1), "--calibration offset");
    if (cal.newtons_per_count == 0.0) throw std::invalid_argument("--calibration: N per count must be != 0");
    o.counts_calibration = cal;
  }
  o.n_peaks = cli.n_peaks;
  try {
    dsp::validate(o);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("analysis options: ") + e.what());
  }
  return o;
}

dsp::LoadOptions make_load_options(const AnalyzeCliOptions& cli, double min_duration_s) {
  dsp::LoadOptions o;
  if (cli.sample_rate_hz) {
    if (!(*cli.sample_rate_hz > 0.0)) throw std::invalid_argument("--sample-rate must be > 0 (Hz)");
    o.sample_rate_hz = cli.sample_rate_hz;
  }
  o.min_duration_s = min_duration_s;
  o.load_column = cli.load_column;
  if (cli.max_abs_load) {
    if (!(*cli.max_abs_load > 0.0)) throw_invalid_value("--max-abs-load", *cli.max_abs_load, "> 0");
    o.max_abs_load = *cli.max_abs_load;
  }
  if (cli.max_deviation_mads) {
    if (!(*cli.max_deviation_mads >= 0.0))
      throw_invalid_value("--max-deviation-mads", *cli.max_deviation_mads, ">= 0 (0: off)");
    o.max_deviation_mads = *cli.max_deviation_mads;
  }
  if (!cli.unit.empty()) {
    if (cli.unit == "N") o.default_unit = dsp::LoadUnit::newton;
    else if (cli.unit == "kg") o.default_unit = dsp::LoadUnit::kilogram;
    else if (cli.unit == "lbf") o.default_unit = dsp::LoadUnit::pound_force;
    else if (cli.unit == "counts") o.default_unit = dsp::LoadUnit::counts;
    else throw std::invalid_argument("--unit '" + cli.unit + "': allowed values are N, kg, lbf, counts");
  }
  dsp::validate(o);
  return o;
}

int run_analyze(const fs::path& recording_path, const AnalyzeCliOptions& cli, const fs::path& out_dir) {
  const dsp::AnalysisOptions options = make_analysis_options(cli);
  const std::vector<LineSpec> line_specs = parse_line_specs(cli.lines);
  ResultsDir out(out_dir);  // fails now, before any work, if --out is not writable
  const dsp::Recording rec = dsp::load_recording(recording_path, make_load_options(cli, 1.0 / options.band_lo_hz));
  const auto lines = expected_lines(line_specs, rec.speed_rpm, recording_path.string());
  dsp::FftPlanCache cache;
  const dsp::AnalysisResult result = dsp::analyze(rec, options, cache);
  std::vector<std::string> warnings;
  write_analysis_outputs(out.staging_dir(), "", result, analysed_raw_signal(rec, options),
                         analysis_summary_json(result, options), warnings, lines);
  out.commit();
  print_warnings(result.warnings, recording_path.string());
  print_warnings(warnings, "plots");
  std::printf("%s: SD %.6g %s, RSD %.4g%s %% (%s), band %.3g-%.3g Hz, %zu avalanches\nresults in %s\n",
              recording_path.string().c_str(), result.sd, result.signal_unit.c_str(), result.rsd_percent,
              plus_minus_text(result.rsd_se_percent).c_str(),
              dsp::to_string(result.rsd_reference), result.band_lo_hz, result.band_hi_hz,
              result.avalanches.events.size(), out.final_dir().string().c_str());
  return 0;
}

int run_flow_index(const std::vector<fs::path>& recordings, const std::vector<double>& speeds_rpm,
                   const AnalyzeCliOptions& cli, const fs::path& out_dir) {
  if (recordings.empty()) throw std::invalid_argument("flow-index: give the recordings at 5, 10, 15 and 20 rpm");
  if (!speeds_rpm.empty() && speeds_rpm.size() != recordings.size()) {
    throw std::invalid_argument("--rpm: " + std::to_string(speeds_rpm.size()) + " speeds for " +
                                std::to_string(recordings.size()) + " recordings");
  }
  const dsp::AnalysisOptions options = make_analysis_options(cli);
  const std::vector<LineSpec> line_specs = parse_line_specs(cli.lines);
  ResultsDir out(out_dir);
  const dsp::LoadOptions load_options = make_load_options(cli, 1.0 / options.band_lo_hz);
  dsp::FftPlanCache cache;
  std::vector<dsp::SpeedRsd> rsds;
  std::vector<SpeedResult> curve;
  json per_speed = json::array();
  dsp::RsdReference reference = dsp::RsdReference::bed_weight;  // the same options for every record
  for (std::size_t i = 0; i < recordings.size(); ++i) {
    dsp::Recording rec = dsp::load_recording(recordings[i], load_options);
    if (!speeds_rpm.empty()) rec.speed_rpm = speeds_rpm[i];
    if (!rec.speed_rpm) {
      throw std::invalid_argument(recordings[i].string() +
                                  ": no drum speed: add a '# speed_rpm = ...' line to the file or pass --rpm");
    }
    const dsp::AnalysisResult r = dsp::analyze(rec, options, cache);
    const std::string prefix = sweep_rpm_tag(*rec.speed_rpm) + "_";
    std::vector<std::string> warnings;
    json summary = analysis_summary_json(r, options);
    write_analysis_outputs(out.staging_dir(), prefix, r, analysed_raw_signal(rec, options), summary,
                           warnings, expected_lines(line_specs, rec.speed_rpm, recordings[i].string()));
    print_warnings(r.warnings, recordings[i].string());
    rsds.push_back({*rec.speed_rpm, r.rsd_percent, r.rsd_se_percent});
    reference = r.rsd_reference;
    curve.push_back({*rec.speed_rpm, r.rsd_percent, std::nullopt, r.sd, std::nullopt, r.signal_unit});
    per_speed.push_back({{"file", recordings[i].string()}, {"speed_rpm", *rec.speed_rpm}, {"sd", r.sd},
                         {"signal_unit", r.signal_unit}, {"rsd_percent", r.rsd_percent},
                         {"rsd_se_percent", json_or_null(r.rsd_se_percent)},
                         {"rsd_block_percent", r.rsd_block_percent},
                         {"rsd_reference", dsp::to_string(r.rsd_reference)}});
  }
  const dsp::FlowIndex fi = dsp::flow_index(rsds);
  std::sort(curve.begin(), curve.end(), [](auto& a, auto& b) { return a.speed_rpm < b.speed_rpm; });
  json j;
  j["flow_index"] = fi.value;
  j["flow_index_record_se"] = json_or_null(fi.record_se_percent);
  j["definition"] = "mean RSD [%] of the band-passed load-cell signal over 5, 10, 15 and 20 rpm (Faqih et al. 2006)";
  j["rsd_reference"] = dsp::to_string(reference);
  j["per_speed"] = per_speed;
  j["ignored_speeds_rpm"] = fi.ignored_speeds;
  j["band_hz"] = {options.band_lo_hz, options.band_hi_hz};
  write_file_atomically(out.path("flow_index.json"), j.dump(2) + "\n");
  std::string w = write_sd_vs_rpm_plot(out.staging_dir(), "sd_vs_rpm", {{"recordings", curve}}, false);
  if (w.empty()) w = write_sd_vs_rpm_plot(out.staging_dir(), "rsd_vs_rpm", {{"recordings", curve}}, true);
  out.commit();
  if (!w.empty()) std::cerr << "vgdr: warning: " << w << '\n';
  const std::string se_text =
      fi.record_se_percent ? plus_minus_text(fi.record_se_percent) + " (record-length SE)" : std::string();
  std::printf("flow index %.4g%s (mean RSD over 5, 10, 15, 20 rpm; RSD relative to %s)\nresults in %s\n", fi.value,
              se_text.c_str(), dsp::to_string(reference), out.final_dir().string().c_str());
  return 0;
}

int run_demo_recording(const fs::path& out_csv, double speed_rpm, double duration_s, std::uint64_t seed) {
  DemoRecordingParams p;
  p.speed_rpm = speed_rpm;
  p.duration_s = duration_s;
  p.seed = seed;
  const DemoRecording demo = make_demo_recording(p);
  dsp::Recording rec;
  rec.sample_rate_hz = p.sample_rate_hz;
  rec.load = demo.load_N;
  rec.speed_rpm = speed_rpm;
  rec.extra_channels.push_back({"truth_avalanche_load_N", demo.avalanche_load_N});
  rec.source = "vgdr demo-recording (seed " + std::to_string(seed) + ")";
  if (out_csv.has_parent_path()) fs::create_directories(out_csv.parent_path());
  const fs::path tmp = out_csv.string() + ".tmp";
  dsp::write_recording_csv(tmp, rec);
  fs::rename(tmp, out_csv);
  std::printf("wrote %s (%zu samples at %g Hz, %g rpm)\n", out_csv.string().c_str(), rec.load.size(),
              rec.sample_rate_hz, speed_rpm);
  return 0;
}

namespace {
// "x:z" in metres (--bed-com-m); throws naming the flag.
Eigen::Vector3d parse_com_m(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos)
    throw std::invalid_argument("--bed-com-m '" + text + "': expected x:z in metres, e.g. -0.024:-0.041");
  return {parse_double(text.substr(0, colon), "--bed-com-m x"), 0.0,
          parse_double(text.substr(colon + 1), "--bed-com-m z")};
}

// One material's candidate references on the scenario's rig, as JSON (N; factor = bed weight / reference).
json rsd_references_json(const Scenario& sc, const MaterialSpec& m, const RsdReferencesArgs& a,
                         std::optional<double> preload) {
  const double mass_kg =
      a.bed_mass_kg ? *a.bed_mass_kg : rig::fill_bed_mass_kg(sc.rig.drum, sc.bed.fill_fraction, m.bulk_density_kg_m3);
  const Eigen::Vector3d com =
      a.bed_com_m ? parse_com_m(*a.bed_com_m)
                  : rig::settled_bed_com_m(rig::drum_mass_properties(sc.rig.drum).inner_radius_m, sc.bed.fill_fraction);
  const rig::RsdReferenceLoads l = rig::rsd_reference_loads(sc.rig, mass_kg, com, preload);
  const double g = sc.rig.gravity_m_s2;
  const double grams_N = dsp::kSdGramsReferenceMass_kg * g;
  // The sd-cm3 reference as a force: 100 cm^3 of this powder's bulk density.
  const double cm3_N = dsp::kSdCm3ReferenceVolume_m3 * m.bulk_density_kg_m3 * g;
  json refs = json::array();
  auto add = [&](const char* name, const char* flag, double value_N) {
    refs.push_back({{"name", name}, {"rsd_reference_flag", flag}, {"reference_N", value_N},
                    {"factor_from_bed_weight", rig::rsd_factor_from_bed_weight(l.bed_weight_N, value_N)}});
  };
  add("bed weight", "bed-weight", l.bed_weight_N);
  add(preload ? "load-cell mean with the counterweight chosen at the preload"
              : "load-cell mean with the given counterweight",
      "load-cell-mean", l.load_cell_mean_N);
  add("load-cell mean without counterweight (bed + drum + frame share)", "", l.load_cell_no_counterweight_N);
  add("load-cell full scale", "load-cell-full-scale", l.load_cell_full_scale_N);
  add("drum + bed weight", "", l.drum_and_bed_weight_N);
  add("bed share of the reading (empty rig tared)", "", l.bed_share_N);
  add("none: the SD in grams of weight (100 g-force)", "sd-grams", grams_N);
  add("none: the SD of the volume signal in cm3 (100 cm3 of the powder)", "sd-cm3", cm3_N);
  return {{"material", m.name}, {"bulk_density_kg_m3", m.bulk_density_kg_m3},
          {"paper_flow_index", m.paper_flow_index < 0 ? json(nullptr) : json(m.paper_flow_index)},
          {"fill_fraction", sc.bed.fill_fraction}, {"bed_mass_kg", mass_kg},
          {"bed_com_m", {com.x(), com.z()}},
          {"counterweight_preload_fraction", preload ? json(*preload) : json(nullptr)},
          {"counterweight_mass_kg", l.counterweight_mass_kg}, {"references", refs}};
}
}  // namespace

int run_rsd_references(const RsdReferencesArgs& a) {
  Scenario sc = read_scenario(a.scenario);
  if (a.counterweight_kg && a.preload_fraction)
    throw std::invalid_argument("--counterweight-kg and --preload exclude each other");
  if (a.counterweight_kg && !(*a.counterweight_kg >= 0.0))
    throw std::invalid_argument("--counterweight-kg " + std::to_string(*a.counterweight_kg) + " must be >= 0");
  if (a.counterweight_kg) sc.rig.counterweight.body.mass_kg = *a.counterweight_kg;
  const std::optional<double> preload =
      a.counterweight_kg ? std::nullopt : (a.preload_fraction ? a.preload_fraction : sc.run.counterweight_preload_fraction);
  if (a.preload_fraction && !(*a.preload_fraction > 0.0 && *a.preload_fraction < 1.0))
    throw std::invalid_argument("--preload " + std::to_string(*a.preload_fraction) + " must be in (0, 1)");
  if (a.bed_mass_kg && !(*a.bed_mass_kg > 0.0)) throw std::invalid_argument("--bed-mass-kg must be > 0");
  std::vector<MaterialSpec> materials;
  for (const auto& name : a.materials) materials.push_back(load_material_preset(name));
  if (materials.empty()) materials.push_back(sc.material);
  json out;
  out["scenario"] = a.scenario;
  out["definition"] = "RSD_reference = RSD_bed_weight x factor_from_bed_weight (the same band-passed SD); loads "
                      "of the rig in static equilibrium with a rigid bed (rig/rsd_references.h)";
  out["load_cell_range_N"] = sc.rig.load_cell.range_N;
  out["materials"] = json::array();
  for (const auto& m : materials) out["materials"].push_back(rsd_references_json(sc, m, a, preload));
  std::cout << out.dump(2) << '\n';
  return 0;
}

}  // namespace vgdr::scenarios
