#include "scenarios/studies/filter_run_evaluation.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dsp/format.h"
#include "scenarios/report/results_dir.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A double as JSON: the number (it round-trips exactly), or format_number's "nan", "inf", "-inf".
json number(double v) { return std::isfinite(v) ? json(v) : json(format_number(v)); }

double number_from(const json& j, const std::string& field) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  throw std::invalid_argument(field + ": " + j.dump() + " is not a number, \"nan\", \"inf\" or \"-inf\"");
}

const json& field(const json& j, const std::string& name) {
  if (!j.is_object() || !j.contains(name)) throw std::invalid_argument("no field '" + name + "'");
  return j.at(name);
}

json numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(number(x));
  return a;
}

std::vector<double> numbers_from(const json& j, const std::string& name) {
  std::vector<double> v;
  for (const json& x : field(j, name)) v.push_back(number_from(x, name));
  return v;
}

template <class T>
json optional_json(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

dsp::FilterKind filter_from(const std::string& s) {
  if (s == dsp::to_string(dsp::FilterKind::brickwall)) return dsp::FilterKind::brickwall;
  if (s == dsp::to_string(dsp::FilterKind::butterworth)) return dsp::FilterKind::butterworth;
  throw std::invalid_argument("filter: '" + s + "' is neither brickwall nor butterworth");
}

dsp::TruthScalingMethod scaling_from(const std::string& s) {
  for (auto m : {dsp::TruthScalingMethod::given_factor, dsp::TruthScalingMethod::regression})
    if (s == dsp::to_string(m)) return m;
  throw std::invalid_argument("scaling: '" + s + "' is not a truth scaling method");
}

json structure_json(const dsp::StructuralFrequencies& s) {
  return {{"frame_mode_hz", number(s.frame_mode_hz)}, {"vibration_hz", number(s.vibration_hz)},
          {"wobble_hz", s.wobble_hz ? number(*s.wobble_hz) : json(nullptr)}};
}

dsp::StructuralFrequencies structure_from(const json& j) {
  dsp::StructuralFrequencies s;
  s.frame_mode_hz = number_from(field(j, "frame_mode_hz"), "frame_mode_hz");
  s.vibration_hz = number_from(field(j, "vibration_hz"), "vibration_hz");
  if (!field(j, "wobble_hz").is_null()) s.wobble_hz = number_from(j.at("wobble_hz"), "wobble_hz");
  return s;
}

json info_json(const dsp::RunInfo& r) {
  return {{"label", r.label}, {"material", r.material}, {"speed_rpm", optional_json(r.speed_rpm)},
          {"seed", optional_json(r.seed)}, {"is_control", r.is_control}, {"has_truth", r.has_truth},
          {"truth_name", r.truth_name}, {"sample_rate_hz", number(r.sample_rate_hz)}, {"n_samples", r.n_samples},
          {"structure", structure_json(r.structure)}, {"scaling", dsp::to_string(r.scaling)},
          {"truth_to_load_factor", number(r.truth_to_load_factor)}, {"regression_slope", number(r.regression_slope)},
          {"regression_correlation", number(r.regression_correlation)}, {"truth_peak_hz", number(r.truth_peak_hz)},
          {"truth_centroid_hz", number(r.truth_centroid_hz)}};
}

dsp::RunInfo info_from(const json& j, double bed_weight_N) {
  dsp::RunInfo r;
  r.label = field(j, "label").get<std::string>();
  r.material = field(j, "material").get<std::string>();
  if (!field(j, "speed_rpm").is_null()) r.speed_rpm = j.at("speed_rpm").get<double>();
  if (!field(j, "seed").is_null()) r.seed = j.at("seed").get<long long>();
  r.is_control = field(j, "is_control").get<bool>();
  r.has_truth = field(j, "has_truth").get<bool>();
  r.truth_name = field(j, "truth_name").get<std::string>();
  r.sample_rate_hz = number_from(field(j, "sample_rate_hz"), "sample_rate_hz");
  r.n_samples = field(j, "n_samples").get<std::size_t>();
  r.bed_weight_N = bed_weight_N;
  r.structure = structure_from(field(j, "structure"));
  r.scaling = scaling_from(field(j, "scaling").get<std::string>());
  for (auto [name, dest] : {std::pair{"truth_to_load_factor", &r.truth_to_load_factor},
                            std::pair{"regression_slope", &r.regression_slope},
                            std::pair{"regression_correlation", &r.regression_correlation},
                            std::pair{"truth_peak_hz", &r.truth_peak_hz},
                            std::pair{"truth_centroid_hz", &r.truth_centroid_hz}})
    *dest = number_from(field(j, name), name);
  return r;
}

// The doubles of BandMetrics after its band and filter, by name: one list for writing and reading.
std::vector<std::pair<const char*, double dsp::BandMetrics::*>> metric_fields() {
  using M = dsp::BandMetrics;
  return {{"sd_load_N", &M::sd_load_N},
          {"sd_truth_band_N", &M::sd_truth_band_N},
          {"sd_truth_broadband_N", &M::sd_truth_broadband_N},
          {"corr_filtered_truth", &M::corr_filtered_truth},
          {"corr_broadband_truth", &M::corr_broadband_truth},
          {"rsd_load_percent", &M::rsd_load_percent},
          {"rsd_truth_band_percent", &M::rsd_truth_band_percent},
          {"rsd_truth_broadband_percent", &M::rsd_truth_broadband_percent},
          {"rsd_error_band", &M::rsd_error_band},
          {"rsd_error_broadband", &M::rsd_error_broadband},
          {"snr_db", &M::snr_db},
          {"truth_fraction_in_band", &M::truth_fraction_in_band},
          {"residual_truth_correlation", &M::residual_truth_correlation},
          {"frame_leakage_db", &M::frame_leakage_db},
          {"vibration_leakage_db", &M::vibration_leakage_db},
          {"wobble_leakage_db", &M::wobble_leakage_db},
          {"frame_residual_fraction", &M::frame_residual_fraction},
          {"vibration_residual_fraction", &M::vibration_residual_fraction},
          {"wobble_residual_fraction", &M::wobble_residual_fraction}};
}

// The metrics as columns (one array per field): compact and readable.
json metrics_json(const std::vector<dsp::BandMetrics>& metrics) {
  json j;
  json lo = json::array(), hi = json::array(), filter = json::array();
  for (const auto& m : metrics) lo.push_back(m.band.lo_hz), hi.push_back(m.band.hi_hz), filter.push_back(dsp::to_string(m.filter));
  j["band_lo_hz"] = lo, j["band_hi_hz"] = hi, j["filter"] = filter;
  for (const auto& [name, member] : metric_fields()) {
    json col = json::array();
    for (const auto& m : metrics) col.push_back(number(m.*member));
    j[name] = col;
  }
  return j;
}

std::vector<dsp::BandMetrics> metrics_from(const json& j) {
  const std::vector<double> lo = numbers_from(j, "band_lo_hz"), hi = numbers_from(j, "band_hi_hz");
  const json& filter = field(j, "filter");
  if (hi.size() != lo.size() || filter.size() != lo.size())
    throw std::invalid_argument("metrics: band_lo_hz, band_hi_hz and filter differ in length");
  std::vector<dsp::BandMetrics> metrics(lo.size());
  for (std::size_t i = 0; i < lo.size(); ++i) {
    metrics[i].band = {lo[i], hi[i]};
    metrics[i].filter = filter_from(filter[i].get<std::string>());
  }
  for (const auto& [name, member] : metric_fields()) {
    const std::vector<double> col = numbers_from(j, name);
    if (col.size() != metrics.size()) throw std::invalid_argument(std::string("metrics: ") + name + " has the wrong length");
    for (std::size_t i = 0; i < col.size(); ++i) metrics[i].*member = col[i];
  }
  return metrics;
}

std::vector<std::pair<const char*, double dsp::DrumLineEffect::*>> line_fields() {
  using L = dsp::DrumLineEffect;
  return {{"share_of_in_band_variance", &L::share_of_in_band_variance}, {"window_fraction", &L::window_fraction},
          {"prominence", &L::prominence}, {"rsd_percent", &L::rsd_percent},
          {"rsd_notched_percent", &L::rsd_notched_percent}, {"rsd_change", &L::rsd_change},
          {"rsd_error_band", &L::rsd_error_band}, {"rsd_error_notched", &L::rsd_error_notched},
          {"rsd_error_band_notched", &L::rsd_error_band_notched}};
}

json signals_json(const dsp::RunSignalExtras& x) {
  json lines = nullptr;
  if (x.lines) {
    lines = {{"lines", x.lines->lines}};
    for (const auto& [name, member] : line_fields()) lines[name] = number((*x.lines).*member);
  }
  json profile = json::array();
  for (const auto& p : x.profile_rsd_percent) profile.push_back(numbers(p));
  return {{"lines", lines}, {"block_rsd_percent", numbers(x.block_rsd_percent)}, {"profile_lo_hz", number(x.profile_lo_hz)},
          {"profile_hi_hz", numbers(x.profile_hi_hz)}, {"profile_rsd_percent", profile}};
}

dsp::RunSignalExtras signals_from(const json& j) {
  dsp::RunSignalExtras x;
  if (!field(j, "lines").is_null()) {
    const json& l = j.at("lines");
    dsp::DrumLineEffect e;
    e.lines = field(l, "lines").get<std::size_t>();
    for (const auto& [name, member] : line_fields()) e.*member = number_from(field(l, name), name);
    x.lines = e;
  }
  x.block_rsd_percent = numbers_from(j, "block_rsd_percent");
  x.profile_lo_hz = number_from(field(j, "profile_lo_hz"), "profile_lo_hz");
  x.profile_hi_hz = numbers_from(j, "profile_hi_hz");
  for (const json& p : field(j, "profile_rsd_percent")) {
    std::vector<double> v;
    for (const json& y : p) v.push_back(number_from(y, "profile_rsd_percent"));
    if (v.size() != x.profile_hi_hz.size()) throw std::invalid_argument("profile_rsd_percent: the wrong length");
    x.profile_rsd_percent.push_back(std::move(v));
  }
  return x;
}

bool has_signals(const dsp::RunSignalExtras& x) {
  return x.lines || !x.block_rsd_percent.empty() || !x.profile_hi_hz.empty();
}

}  // namespace

json filter_evaluation_key(const dsp::FilterStudyOptions& o, const dsp::SeedSummaryOptions& seeds,
                           const dsp::StudyRunSpec& spec) {
  json filters = json::array();
  for (dsp::FilterKind f : o.filters) filters.push_back(dsp::to_string(f));
  const dsp::BandGridOptions& g = o.grid;
  return {{"format", kFilterEvaluationFormat},
          {"grid", {{"lo_min_hz", g.lo_min_hz}, {"lo_max_hz", g.lo_max_hz}, {"lo_count", g.lo_count},
                    {"hi_min_hz", g.hi_min_hz}, {"hi_max_hz", g.hi_max_hz}, {"hi_count", g.hi_count},
                    {"paper_lo_hz", g.paper_lo_hz}, {"paper_hi_hz", g.paper_hi_hz}}},
          {"filters", filters},
          {"butterworth", {{"order", o.butterworth.order}, {"pad_periods", o.butterworth.pad_periods}}},
          {"half_widths_hz", {o.frame_half_width_hz, o.vibration_half_width_hz, o.wobble_half_width_hz}},
          {"peak_segment_s", o.peak_segment_s},
          {"seed_summary", {{"block_s", seeds.block_s}, {"line_half_width_hz", seeds.line_half_width_hz},
                            {"rule_profile_points", seeds.rule_profile_points}}},
          {"run", {{"material", spec.material}, {"seed", optional_json(spec.seed)}, {"is_control", spec.is_control},
                   {"truth_channel", spec.truth_channel},
                   {"truth_to_load_factor", spec.truth_to_load_factor ? number(*spec.truth_to_load_factor) : json(nullptr)},
                   {"structure", structure_json(spec.structure)}}}};
}

json filter_evaluation_json(const json& key, const StoredRunEvaluation& s) {
  return {{"key", key}, {"bed_weight_N", number(s.evaluation.info.bed_weight_N)},
          {"info", info_json(s.evaluation.info)}, {"metrics", metrics_json(s.evaluation.metrics)},
          {"signals", signals_json(s.signals)}};
}

StoredRunEvaluation stored_evaluation_from_json(const json& j) {
  StoredRunEvaluation s;
  s.evaluation.info = info_from(field(j, "info"), number_from(field(j, "bed_weight_N"), "bed_weight_N"));
  s.evaluation.metrics = metrics_from(field(j, "metrics"));
  s.signals = signals_from(field(j, "signals"));
  return s;
}

std::optional<StoredRunEvaluation> read_filter_evaluation(const fs::path& run_dir, const json& key,
                                                          double bed_weight_N) {
  const fs::path file = run_dir / kFilterEvaluationFile;
  if (!fs::exists(file)) return std::nullopt;
  json j;
  StoredRunEvaluation s;
  try {
    std::ifstream in(file);
    j = json::parse(in);
    if (field(j, "key") != key) return std::nullopt;
    s = stored_evaluation_from_json(j);
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": not a filter-study run evaluation of this vgdr (" + e.what() +
                             "); delete it and keep the run's record.csv to evaluate the run again");
  }
  if (s.evaluation.info.bed_weight_N != bed_weight_N) {
    if (has_signals(s.signals)) return std::nullopt;
    dsp::set_bed_weight(s.evaluation, bed_weight_N);
  }
  return s;
}

void write_filter_evaluation(const fs::path& run_dir, const json& key, const StoredRunEvaluation& stored) {
  write_file_atomically(run_dir / kFilterEvaluationFile, filter_evaluation_json(key, stored).dump() + "\n");
}

}  // namespace vgdr::scenarios
