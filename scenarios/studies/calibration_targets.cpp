#include "scenarios/studies/calibration_targets.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "dsp/format.h"
#include "scenarios/cli/commands.h"

namespace vgdr::scenarios {

namespace {
// The value of a recording's "# key = value" header line, if it has one.
std::optional<std::string> metadata_value(const dsp::Recording& r, const std::string& key) {
  for (const auto& [k, v] : r.metadata) {
    if (k == key) return v;
  }
  return std::nullopt;
}

// The options of `vgdr analyze --band LO:HI --filter F [--bed-mass-kg M]` for the scenario's band.
AnalyzeCliOptions analyze_options_for(const AnalysisSection& a, const std::optional<double>& bed_mass_kg) {
  AnalyzeCliOptions cli;
  cli.band = format_number(a.band_lo_hz) + ":" + format_number(a.band_hi_hz);
  cli.filter = a.filter;
  cli.butterworth_order = a.butterworth_order;
  cli.bed_mass_kg = bed_mass_kg;
  return cli;
}

// The bed mass [kg] the RSD of `file` is relative to: --bed-mass-kg, else the file's "# bed_mass_kg".
double bed_mass_of(const dsp::Recording& r, const std::string& file, const std::optional<double>& flag) {
  if (flag) return *flag;
  const std::optional<std::string> text = metadata_value(r, "bed_mass_kg");
  if (!text) {
    throw std::invalid_argument(file + ": no bed mass: the RSD is relative to the bed weight; pass --bed-mass-kg M "
                                "or add a '# bed_mass_kg = M' line to the file");
  }
  double m = 0.0;
  const auto parsed = std::from_chars(text->data(), text->data() + text->size(), m);
  if (parsed.ec != std::errc() || parsed.ptr != text->data() + text->size()) m = 0.0;  // not a number: refused below
  if (!(m > 0.0) || !std::isfinite(m))
    throw std::invalid_argument(file + ": '# bed_mass_kg = " + *text + "' must be a finite number > 0 (kg)");
  return m;
}

// The per-speed targets from the recordings (see calibration_targets).
void add_recording_targets(const CalibrationTargetFlags& f, const AnalysisSection& analysis, CalibrationTargets& t) {
  if (!f.recording_speeds_rpm.empty() && f.recording_speeds_rpm.size() != f.recordings.size()) {
    throw std::invalid_argument("--rpm: " + std::to_string(f.recording_speeds_rpm.size()) + " speeds for " +
                                std::to_string(f.recordings.size()) + " recordings (give one per recording)");
  }
  std::string first_rig_file, first_mass_file;
  for (std::size_t i = 0; i < f.recordings.size(); ++i) {
    const std::string& file = f.recordings[i];
    const AnalyzeCliOptions probe = analyze_options_for(analysis, std::nullopt);
    const dsp::AnalysisOptions band_only = make_analysis_options(probe);
    dsp::Recording rec = dsp::load_recording(file, make_load_options(probe, 1.0 / band_only.band_lo_hz));
    if (!f.recording_speeds_rpm.empty()) rec.speed_rpm = f.recording_speeds_rpm[i];
    if (!rec.speed_rpm)
      throw std::invalid_argument(file + ": no drum speed: add a '# speed_rpm = ...' line to the file or pass --rpm");
    const double mass = bed_mass_of(rec, file, f.bed_mass_kg);
    if (!t.bed_mass_kg) {
      t.bed_mass_kg = mass;
      first_mass_file = file;
    } else if (std::abs(mass - *t.bed_mass_kg) > kMaxBedMassMismatch * *t.bed_mass_kg) {
      throw std::invalid_argument("recordings of different beds: " + first_mass_file + " has bed_mass_kg = " +
                                  format_number(*t.bed_mass_kg) + ", " + file + " has " + format_number(mass) +
                                  " (allowed difference " + format_number(100 * kMaxBedMassMismatch) +
                                  " %); calibrate one powder bed's recordings together");
    }
    if (const std::optional<std::string> rig = metadata_value(rec, "rig")) {
      if (!t.rig) {
        t.rig = *rig;
        first_rig_file = file;
      } else if (*rig != *t.rig) {
        throw std::invalid_argument("recordings of different rigs: " + first_rig_file + " has '# rig = " + *t.rig +
                                    "', " + file + " has '# rig = " + *rig + "'; calibrate one rig's recordings together");
      }
    }
    const dsp::AnalysisResult r = dsp::analyze(rec, make_analysis_options(analyze_options_for(analysis, mass)));
    if (!r.rsd_se_percent) {
      throw std::invalid_argument(file + ": " + format_number(r.duration_s, 4) +
                                  " s is too short for the band: its record-length SE needs two periods of the low "
                                  "band edge " + format_number(r.band_lo_hz) + " Hz (>= " +
                                  format_number(2.0 / r.band_lo_hz, 4) + " s)");
    }
    for (const RsdTarget& other : t.per_speed) {
      if (other.speed_rpm == *rec.speed_rpm)
        throw std::invalid_argument("--recordings: " + other.source + " and " + file + " are both at " +
                                    format_number(*rec.speed_rpm) + " rpm; give one recording per speed");
    }
    t.per_speed.push_back({*rec.speed_rpm, r.rsd_percent, *r.rsd_se_percent, file});
  }
  if (t.per_speed.size() < 2)
    throw std::invalid_argument("--recordings: give recordings at two speeds or more (one speed cannot tell K from "
                                "the rig's own scatter)");
  std::sort(t.per_speed.begin(), t.per_speed.end(), [](auto& a, auto& b) { return a.speed_rpm < b.speed_rpm; });
}
}  // namespace

CalibrationTargets calibration_targets(const CalibrationTargetFlags& f, const AnalysisSection& analysis) {
  const int given = (f.recordings.empty() ? 0 : 1) + (f.target_rsd.empty() ? 0 : 1) +
                    (f.target_flow_index.empty() ? 0 : 1);
  if (given != 1) {
    throw std::invalid_argument(std::string(given == 0 ? "no target: give " : "conflicting targets: give only one of ") +
                                "--recordings, --target-rsd or --target-flow-index");
  }
  if (f.recordings.empty() && (!f.recording_speeds_rpm.empty() || f.bed_mass_kg)) {
    throw std::invalid_argument(std::string(f.bed_mass_kg ? "--bed-mass-kg" : "--rpm") +
                                " belongs to --recordings (the targets given as numbers carry their own speeds)");
  }
  if (f.bed_mass_kg && !(*f.bed_mass_kg > 0.0)) throw_invalid_value("--bed-mass-kg", *f.bed_mass_kg, "> 0 (kg)");
  if (!(f.target_relative_se > 0.0 && f.target_relative_se < 1.0))
    throw_invalid_value("--target-relative-se", f.target_relative_se, "in (0, 1)");
  TargetParseRules rules;
  rules.relative_se = f.target_relative_se;
  CalibrationTargets t;
  if (!f.recordings.empty()) add_recording_targets(f, analysis, t);
  if (!f.target_rsd.empty()) t.per_speed = parse_target_rsd(f.target_rsd, rules);
  if (!f.target_flow_index.empty()) {
    t.flow_index = parse_value_target(f.target_flow_index, "--target-flow-index", rules);
    t.speeds_rpm = kFlowIndexSpeedsRpm;
  }
  for (const RsdTarget& s : t.per_speed) t.speeds_rpm.push_back(s.speed_rpm);
  if (!f.target_dilation.empty())
    t.dilation_percent = parse_value_target(f.target_dilation, "--target-dilation-percent", rules);
  return t;
}

}  // namespace vgdr::scenarios
