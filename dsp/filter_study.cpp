#include "dsp/format.h"
#include "dsp/filter_study.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <exception>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "dsp/normalize.h"
#include "dsp/statistics.h"

namespace vgdr::dsp {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool positive_finite(double v) { return std::isfinite(v) && v > 0; }

void require(bool ok, const std::string& field, double value, const std::string& allowed) {
  if (!ok) throw std::invalid_argument(field + " = " + format_number(value, 6) + " must be " + allowed);
}

// Sorted union of `edges` and `extra`, dropping values within 1e-9 relative of one already kept
// (the extra, exact value wins).
std::vector<double> insert_edge(std::vector<double> edges, double extra) {
  std::erase_if(edges, [extra](double v) { return std::abs(v - extra) <= 1e-9 * extra; });
  edges.push_back(extra);
  std::sort(edges.begin(), edges.end());
  return edges;
}

double max_ignoring_nan(double a, double b) {
  if (std::isnan(a)) return b;
  if (std::isnan(b)) return a;
  return std::max(a, b);
}

std::string percent(double fraction, int precision = 3) {
  return (std::abs(fraction) < 1e-6 ? std::string("0") : format_number(100.0 * fraction, precision)) + " %";
}

// Below this share of the truth variance the band holds no measurable bed signal (round-off level
// for the brick-wall): metrics relative to T are then NaN rather than ratios of round-off.
constexpr double kNegligibleTruthFraction = 1e-12;

std::string band_text(const Band& b) { return format_number(b.lo_hz, 4) + "–" + format_number(b.hi_hz, 4) + " Hz"; }

}  // namespace

const char* to_string(TruthScalingMethod method) {
  return method == TruthScalingMethod::given_factor ? "given_factor" : "regression";
}

std::string label(const StudyRun& run) {
  std::string text = run.material;
  if (run.speed_rpm) text += " " + format_number(*run.speed_rpm, 6) + " rpm";
  if (run.seed) text += " seed " + std::to_string(*run.seed);
  return text;
}

void validate(const StudyRun& run) {
  const std::string p = "run '" + label(run) + "': ";
  if (!positive_finite(run.sample_rate_hz))
    throw std::invalid_argument(p + "sample_rate_hz = " + format_number(run.sample_rate_hz, 6) + " must be finite and > 0");
  if (run.load_N.size() < 2)
    throw std::invalid_argument(p + "load_N has " + std::to_string(run.load_N.size()) +
                                " samples, needs >= 2");
  for (double v : run.load_N)
    if (!std::isfinite(v)) throw std::invalid_argument(p + "load_N contains a non-finite value");
  if (!run.truth.empty() && run.truth.size() != run.load_N.size())
    throw std::invalid_argument(p + "truth has " + std::to_string(run.truth.size()) +
                                " samples, must be empty or as long as load_N (" +
                                std::to_string(run.load_N.size()) + ")");
  for (double v : run.truth)
    if (!std::isfinite(v)) throw std::invalid_argument(p + "truth contains a non-finite value");
  if (run.truth_to_load_factor && (!std::isfinite(*run.truth_to_load_factor) || *run.truth_to_load_factor == 0))
    throw std::invalid_argument(p + "truth_to_load_factor = " + format_number(*run.truth_to_load_factor, 6) +
                                " must be finite and != 0");
  if (!std::isfinite(run.bed_weight_N) || run.bed_weight_N < 0)
    throw std::invalid_argument(p + "bed_weight_N = " + format_number(run.bed_weight_N, 6) + " must be finite and >= 0");
  const double nyquist = run.sample_rate_hz / 2;
  if (!positive_finite(run.structure.frame_mode_hz))
    throw std::invalid_argument(p + "structure.frame_mode_hz = " + format_number(run.structure.frame_mode_hz, 6) +
                                " must be finite and > 0");
  if (!positive_finite(run.structure.vibration_hz) || run.structure.vibration_hz > nyquist)
    throw std::invalid_argument(p + "structure.vibration_hz = " + format_number(run.structure.vibration_hz, 6) +
                                " must be in (0, " + format_number(nyquist, 6) + "] (Nyquist)");
  if (run.structure.wobble_hz && !positive_finite(*run.structure.wobble_hz))
    throw std::invalid_argument(p + "structure.wobble_hz = " + format_number(*run.structure.wobble_hz, 6) +
                                " must be finite and > 0");
}

StudyRun study_run_from_recording(const Recording& recording, const StudyRunSpec& spec) {
  StudyRun run;
  run.material = spec.material;
  run.speed_rpm = recording.speed_rpm;
  run.seed = spec.seed;
  run.is_control = spec.is_control;
  run.sample_rate_hz = recording.sample_rate_hz;
  run.load_N = to_newtons(recording);
  run.truth_name = spec.truth_channel;
  run.truth_to_load_factor = spec.truth_to_load_factor;
  run.bed_weight_N = spec.bed_weight_N;
  run.structure = spec.structure;
  if (!spec.truth_channel.empty()) {
    const auto it = std::find_if(recording.extra_channels.begin(), recording.extra_channels.end(),
                                 [&](const auto& c) { return c.first == spec.truth_channel; });
    if (it == recording.extra_channels.end()) {
      std::string present;
      for (const auto& c : recording.extra_channels) present += (present.empty() ? "" : ", ") + c.first;
      throw std::invalid_argument("truth_channel '" + spec.truth_channel + "' not in recording '" +
                                  recording.source + "' (channels: " + (present.empty() ? "none" : present) +
                                  ")");
    }
    run.truth = it->second;
  }
  validate(run);
  return run;
}

std::vector<double> log_spaced(double min, double max, std::size_t n) {
  if (!(min > 0) || !(max >= min) || n == 0)
    throw std::invalid_argument("log_spaced: need 0 < min <= max and n >= 1");
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = n == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(n - 1);
    v[i] = min * std::pow(max / min, u);
  }
  v.front() = min;
  if (n > 1) v.back() = max;
  return v;
}

BandGrid make_band_grid(const BandGridOptions& o) {
  require(positive_finite(o.lo_min_hz), "grid.lo_min_hz", o.lo_min_hz, "finite and > 0");
  require(std::isfinite(o.lo_max_hz) && o.lo_max_hz >= o.lo_min_hz, "grid.lo_max_hz", o.lo_max_hz,
          "finite and >= grid.lo_min_hz = " + format_number(o.lo_min_hz, 6));
  require(o.lo_count >= 1, "grid.lo_count", static_cast<double>(o.lo_count), ">= 1");
  require(positive_finite(o.hi_min_hz), "grid.hi_min_hz", o.hi_min_hz, "finite and > 0");
  require(std::isfinite(o.hi_max_hz) && o.hi_max_hz >= o.hi_min_hz, "grid.hi_max_hz", o.hi_max_hz,
          "finite and >= grid.hi_min_hz = " + format_number(o.hi_min_hz, 6));
  require(o.hi_count >= 1, "grid.hi_count", static_cast<double>(o.hi_count), ">= 1");
  require(positive_finite(o.paper_lo_hz), "grid.paper_lo_hz", o.paper_lo_hz, "finite and > 0");
  require(std::isfinite(o.paper_hi_hz) && o.paper_hi_hz > o.paper_lo_hz, "grid.paper_hi_hz", o.paper_hi_hz,
          "finite and > grid.paper_lo_hz = " + format_number(o.paper_lo_hz, 6));
  BandGrid g;
  g.lo_edges_hz = insert_edge(log_spaced(o.lo_min_hz, o.lo_max_hz, o.lo_count), o.paper_lo_hz);
  g.hi_edges_hz = insert_edge(log_spaced(o.hi_min_hz, o.hi_max_hz, o.hi_count), o.paper_hi_hz);
  bool found = false;
  for (double lo : g.lo_edges_hz) {
    for (double hi : g.hi_edges_hz) {
      if (lo >= hi) continue;
      if (lo == o.paper_lo_hz && hi == o.paper_hi_hz) {
        g.paper_index = g.bands.size();
        found = true;
      }
      g.bands.push_back({lo, hi});
    }
  }
  if (!found) throw std::logic_error("make_band_grid: paper band missing");  // cannot happen
  return g;
}

void validate(const FilterStudyOptions& o) {
  make_band_grid(o.grid);
  if (o.filters.empty()) throw std::invalid_argument("filters is empty: name at least one filter");
  for (std::size_t i = 0; i < o.filters.size(); ++i)
    for (std::size_t j = i + 1; j < o.filters.size(); ++j)
      if (o.filters[i] == o.filters[j])
        throw std::invalid_argument(std::string("filters lists '") + to_string(o.filters[i]) + "' twice");
  validate(o.butterworth);
  require(positive_finite(o.frame_half_width_hz), "frame_half_width_hz", o.frame_half_width_hz, "finite and > 0");
  require(positive_finite(o.vibration_half_width_hz), "vibration_half_width_hz", o.vibration_half_width_hz,
          "finite and > 0");
  require(positive_finite(o.wobble_half_width_hz), "wobble_half_width_hz", o.wobble_half_width_hz,
          "finite and > 0");
  require(positive_finite(o.peak_segment_s), "peak_segment_s", o.peak_segment_s, "finite and > 0");
  require(positive_finite(o.ranking.max_rsd_error), "ranking.max_rsd_error", o.ranking.max_rsd_error,
          "finite and > 0");
  require(std::isfinite(o.ranking.min_separation_ratio) && o.ranking.min_separation_ratio >= 0,
          "ranking.min_separation_ratio", o.ranking.min_separation_ratio, "finite and >= 0");
  require(o.ranking.best_count >= 1, "ranking.best_count", static_cast<double>(o.ranking.best_count), ">= 1");
  const AdequacyOptions& a = o.adequacy;
  require(positive_finite(a.max_rsd_error), "adequacy.max_rsd_error", a.max_rsd_error, "finite and > 0");
  require(a.min_correlation > -1 && a.min_correlation <= 1, "adequacy.min_correlation", a.min_correlation,
          "in (-1, 1]");
  require(a.min_truth_fraction >= 0 && a.min_truth_fraction <= 1, "adequacy.min_truth_fraction",
          a.min_truth_fraction, "in [0, 1]");
  require(std::isfinite(a.max_leakage_db), "adequacy.max_leakage_db", a.max_leakage_db, "finite");
  require(std::isfinite(a.max_structural_residual) && a.max_structural_residual >= 0,
          "adequacy.max_structural_residual", a.max_structural_residual, "finite and >= 0");
}

std::vector<double> truth_equivalent_load(std::span<const double> truth, double factor) {
  std::vector<double> e(truth.size());
  if (truth.empty()) return e;
  const double m = mean(truth);
  for (std::size_t i = 0; i < e.size(); ++i) e[i] = factor * (truth[i] - m);
  return e;
}

double pearson_correlation(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size() || x.empty())
    throw std::invalid_argument("pearson_correlation: need two equally long, non-empty signals");
  const double mx = mean(x), my = mean(y);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = x[i] - mx, dy = y[i] - my;
    sxy += dx * dy;
    sxx += dx * dx;
    syy += dy * dy;
  }
  if (sxx == 0.0 || syy == 0.0) return kNaN;
  return std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
}

double power_ratio_db(double numerator, double denominator) {
  if (numerator == 0.0 && denominator == 0.0) return kNaN;
  if (denominator == 0.0) return kInf;
  if (numerator == 0.0) return -kInf;
  return 10.0 * std::log10(numerator / denominator);
}

double window_power(const Spectrum& s, double centre_hz, double half_width_hz) {
  double p = 0.0;
  for (std::size_t k = 1; k < s.psd.size(); ++k)
    if (std::abs(s.frequency_hz[k] - centre_hz) <= half_width_hz) p += s.psd[k];
  return p;
}

double separation_ratio(std::span<const RunSd> cohesive, std::span<const RunSd> controls) {
  if (cohesive.empty() || controls.empty()) return kNaN;
  double ratio = kInf;
  for (const RunSd& c : cohesive) {
    for (const RunSd& k : controls) {
      if (k.sd_load_N == 0.0) {
        if (c.sd_load_N == 0.0) return kNaN;
        continue;  // +inf: the minimum is elsewhere
      }
      // RSD_c / RSD_k = (SD_c / W_c) / (SD_k / W_k); an empty-drum control (W_k = 0) uses W_c.
      const double weights = c.bed_weight_N > 0.0 && k.bed_weight_N > 0.0 ? k.bed_weight_N / c.bed_weight_N : 1.0;
      ratio = std::min(ratio, c.sd_load_N / k.sd_load_N * weights);
    }
  }
  return ratio;
}

std::vector<double> band_pass(std::span<const double> x, double sample_rate_hz, const Band& band, FilterKind filter,
                              const ButterworthOptions& butterworth, FftPlanCache& cache) {
  if (filter == FilterKind::brickwall) return brickwall_bandpass(x, sample_rate_hz, band.lo_hz, band.hi_hz, cache);
  return butterworth_bandpass(x, sample_rate_hz, band.lo_hz, band.hi_hz, butterworth);
}

double rsd_percent_of_bed_weight(double sd_N, double bed_weight_N) {
  return bed_weight_N > 0 ? 100.0 * sd_N / bed_weight_N : kNaN;
}

namespace {

// Window power of the brick-wall output: the load spectrum with every bin outside `bins` zeroed.
double masked_window_power(const Spectrum& s, const BinRange& bins, double centre_hz, double half_width_hz) {
  double p = 0.0;
  for (std::size_t k = std::max<std::size_t>(bins.first, 1); k <= bins.last && k < s.psd.size(); ++k)
    if (std::abs(s.frequency_hz[k] - centre_hz) <= half_width_hz) p += s.psd[k];
  return p;
}

struct LineWindows {
  double frame_hz, frame_w, vibration_hz, vibration_w;
  std::optional<double> wobble_hz;
  double wobble_w;
};

// Spectra of one run shared by all bands: load, load - e (the brick-wall residual before masking).
struct RunSpectra {
  Spectrum load;
  Spectrum diff;  // periodogram of L - e (only with truth)
};

BandMetrics evaluate_band_impl(std::span<const double> load, std::span<const double> e, double fs,
                               double bed_weight_N, const LineWindows& lines, const Band& band,
                               FilterKind filter, const ButterworthOptions& butterworth, const RunSpectra& spectra,
                               FftPlanCache& cache) {
  BandMetrics m;
  m.band = band;
  m.filter = filter;
  const bool has_truth = !e.empty();
  const std::vector<double> F = band_pass(load, fs, band, filter, butterworth, cache);
  std::vector<double> T;
  if (has_truth) T = band_pass(e, fs, band, filter, butterworth, cache);
  m.sd_load_N = standard_deviation(F);
  m.rsd_load_percent = rsd_percent_of_bed_weight(m.sd_load_N, bed_weight_N);

  // Filtered spectra: brick-wall = masked load spectrum (exact); Butterworth = periodogram of F.
  std::optional<BinRange> bins;
  Spectrum filtered_spec, residual_spec;
  std::vector<double> R;
  if (has_truth) {
    R.resize(F.size());
    for (std::size_t i = 0; i < F.size(); ++i) R[i] = F[i] - T[i];
  }
  if (filter == FilterKind::brickwall) {
    bins = brickwall_bins(load.size(), fs, band.lo_hz, band.hi_hz);
  } else {
    filtered_spec = periodogram(F, fs, cache);
    if (has_truth) residual_spec = periodogram(R, fs, cache);
  }
  auto leakage_db = [&](double centre, double w) {
    const double before = window_power(spectra.load, centre, w);
    const double after = bins ? masked_window_power(spectra.load, *bins, centre, w)
                              : window_power(filtered_spec, centre, w);
    return power_ratio_db(after, before);
  };
  m.frame_leakage_db = leakage_db(lines.frame_hz, lines.frame_w);
  m.vibration_leakage_db = leakage_db(lines.vibration_hz, lines.vibration_w);
  m.wobble_leakage_db = lines.wobble_hz ? leakage_db(*lines.wobble_hz, lines.wobble_w) : kNaN;

  if (!has_truth) {
    m.sd_truth_band_N = m.sd_truth_broadband_N = kNaN;
    m.corr_filtered_truth = m.corr_broadband_truth = kNaN;
    m.rsd_truth_band_percent = m.rsd_truth_broadband_percent = kNaN;
    m.rsd_error_band = m.rsd_error_broadband = m.snr_db = m.truth_fraction_in_band = kNaN;
    m.residual_truth_correlation = kNaN;
    m.frame_residual_fraction = m.vibration_residual_fraction = m.wobble_residual_fraction = kNaN;
    return m;
  }
  m.sd_truth_band_N = standard_deviation(T);
  m.sd_truth_broadband_N = standard_deviation(e);
  m.corr_broadband_truth = pearson_correlation(F, e);
  m.rsd_truth_band_percent = rsd_percent_of_bed_weight(m.sd_truth_band_N, bed_weight_N);
  m.rsd_truth_broadband_percent = rsd_percent_of_bed_weight(m.sd_truth_broadband_N, bed_weight_N);
  m.rsd_error_broadband = m.sd_truth_broadband_N > 0 ? m.sd_load_N / m.sd_truth_broadband_N - 1.0 : kNaN;
  const double var_T = m.sd_truth_band_N * m.sd_truth_band_N;
  m.truth_fraction_in_band =
      m.sd_truth_broadband_N > 0 ? var_T / (m.sd_truth_broadband_N * m.sd_truth_broadband_N) : kNaN;
  if (!(m.truth_fraction_in_band > kNegligibleTruthFraction)) {
    m.corr_filtered_truth = m.rsd_error_band = m.snr_db = m.residual_truth_correlation = kNaN;
    m.frame_residual_fraction = m.vibration_residual_fraction = m.wobble_residual_fraction = kNaN;
    return m;
  }
  m.corr_filtered_truth = pearson_correlation(F, T);
  m.rsd_error_band = m.sd_load_N / m.sd_truth_band_N - 1.0;
  m.snr_db = power_ratio_db(var_T, variance(R));
  m.residual_truth_correlation = pearson_correlation(R, T);
  // Residual power near each line, in variance units (PSD sum times the bin width), over var T.
  auto residual_fraction = [&](double centre, double w) {
    const Spectrum& s = bins ? spectra.diff : residual_spec;
    const double p = bins ? masked_window_power(s, *bins, centre, w) : window_power(s, centre, w);
    return p * s.resolution_hz / var_T;
  };
  m.frame_residual_fraction = residual_fraction(lines.frame_hz, lines.frame_w);
  m.vibration_residual_fraction = residual_fraction(lines.vibration_hz, lines.vibration_w);
  m.wobble_residual_fraction = lines.wobble_hz ? residual_fraction(*lines.wobble_hz, lines.wobble_w) : kNaN;
  return m;
}

LineWindows line_windows(const StructuralFrequencies& s, const FilterStudyOptions& o) {
  return {s.frame_mode_hz, o.frame_half_width_hz, s.vibration_hz, o.vibration_half_width_hz, s.wobble_hz,
          o.wobble_half_width_hz};
}

RunSpectra run_spectra(std::span<const double> load, std::span<const double> e, double fs, FftPlanCache& cache) {
  RunSpectra s;
  s.load = periodogram(load, fs, cache);
  if (!e.empty()) {
    std::vector<double> d(load.size());
    for (std::size_t i = 0; i < d.size(); ++i) d[i] = load[i] - e[i];
    s.diff = periodogram(d, fs, cache);
  }
  return s;
}

}  // namespace

BandMetrics evaluate_band(std::span<const double> load_N, std::span<const double> e, double sample_rate_hz,
                          double bed_weight_N, const StructuralFrequencies& structure, const Band& band,
                          FilterKind filter, const FilterStudyOptions& options, FftPlanCache& cache) {
  if (!e.empty() && e.size() != load_N.size())
    throw std::invalid_argument("evaluate_band: truth-equivalent must be empty or as long as the load");
  const RunSpectra spectra = run_spectra(load_N, e, sample_rate_hz, cache);
  return evaluate_band_impl(load_N, e, sample_rate_hz, bed_weight_N, line_windows(structure, options), band,
                            filter, options.butterworth, spectra, cache);
}

const BandMetrics& StudyResult::metrics_at(std::size_t run, std::size_t filter, std::size_t band) const {
  return metrics.at((run * options.filters.size() + filter) * grid.bands.size() + band);
}

const BandAggregate& StudyResult::aggregate_at(std::size_t filter, std::size_t band) const {
  return aggregates.at(filter * grid.bands.size() + band);
}

std::size_t StudyResult::paper_rank(std::size_t filter) const {
  return aggregate_at(filter, grid.paper_index).rank;
}

namespace {

// A run's description and, when it has a truth channel, its truth-equivalent e (the truth scaled
// to newtons and centred; empty without truth), with the truth's spectral peak and centroid over
// (0, grid.hi_max_hz] (Welch, ~peak_segment_s segments).
RunInfo describe_run(const StudyRun& run, const FilterStudyOptions& options, FftPlanCache& cache,
                     std::vector<double>& e) {
  RunInfo info;
  info.label = label(run);
  info.material = run.material;
  info.speed_rpm = run.speed_rpm;
  info.seed = run.seed;
  info.is_control = run.is_control;
  info.has_truth = !run.truth.empty();
  info.truth_name = run.truth_name;
  info.sample_rate_hz = run.sample_rate_hz;
  info.n_samples = run.load_N.size();
  info.bed_weight_N = run.bed_weight_N;
  info.structure = run.structure;
  info.truth_to_load_factor = info.regression_slope = info.regression_correlation = kNaN;
  info.truth_peak_hz = info.truth_centroid_hz = kNaN;
  info.scaling = run.truth_to_load_factor ? TruthScalingMethod::given_factor : TruthScalingMethod::regression;
  e.clear();
  if (!info.has_truth) return info;
  const double truth_sd = standard_deviation(run.truth);
  if (truth_sd > 0) {
    info.regression_slope = linear_fit(run.truth, run.load_N).slope;  // dsp/statistics.h
    info.regression_correlation = pearson_correlation(run.truth, run.load_N);
  }
  info.truth_to_load_factor = run.truth_to_load_factor ? *run.truth_to_load_factor : info.regression_slope;
  if (!std::isfinite(info.truth_to_load_factor)) info.truth_to_load_factor = 0.0;  // constant truth
  e = truth_equivalent_load(run.truth, info.truth_to_load_factor);
  WelchOptions w;
  w.segment_samples = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::llround(options.peak_segment_s * run.sample_rate_hz)), 2, e.size());
  const Spectrum s = welch(e, run.sample_rate_hz, w, cache);
  double best = -1.0, sum_p = 0.0, sum_fp = 0.0;
  for (std::size_t k = 1; k < s.psd.size() && s.frequency_hz[k] <= options.grid.hi_max_hz; ++k) {
    if (s.psd[k] > best) {
      best = s.psd[k];
      info.truth_peak_hz = s.frequency_hz[k];
    }
    sum_p += s.psd[k];
    sum_fp += s.frequency_hz[k] * s.psd[k];
  }
  if (sum_p > 0) info.truth_centroid_hz = sum_fp / sum_p;
  else info.truth_peak_hz = kNaN;
  return info;
}

// Every (filter, band) evaluation of one run into out (filter-major, then band; out.size() ==
// filters x bands), shared out to options.threads workers (0: the hardware's) by an atomic counter.
// The first exception of any worker stops the others and is rethrown.
void evaluate_run_bands(const StudyRun& run, const std::vector<double>& e, const FilterStudyOptions& options,
                        const BandGrid& grid, FftPlanCache& cache, std::span<BandMetrics> out) {
  const std::size_t n_bands = grid.bands.size(), n_eval = out.size();
  const RunSpectra spectra = run_spectra(run.load_N, e, run.sample_rate_hz, cache);
  const LineWindows lines = line_windows(run.structure, options);
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < n_eval;) {
      try {
        out[i] = evaluate_band_impl(run.load_N, e, run.sample_rate_hz, run.bed_weight_N, lines, grid.bands[i % n_bands],
                                    options.filters[i / n_bands], options.butterworth, spectra, cache);
      } catch (...) {
        const std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n_eval;  // stop the other workers
      }
    }
  };
  const unsigned n_threads = std::max<std::size_t>(
      1, std::min<std::size_t>(n_eval, options.threads ? options.threads : std::thread::hardware_concurrency()));
  std::vector<std::thread> workers;
  for (unsigned t = 1; t < n_threads; ++t) workers.emplace_back(work);
  work();
  for (auto& w : workers) w.join();
  if (error) std::rethrow_exception(error);
}

// One band's aggregate over the runs for filter f: means and extremes over the cohesive runs with
// truth, the separation from the controls, and whether the ranking rule lets it compete.
BandAggregate aggregate_band(const StudyResult& result, std::size_t f, std::size_t b, bool any_control,
                             const RankingOptions& rk) {
  BandAggregate a;
  a.band_index = b;
  a.band = result.grid.bands[b];
  a.filter = result.options.filters[f];
  a.max_frame_leakage_db = a.max_vibration_leakage_db = kNaN;
  std::vector<RunSd> cohesive_sd, control_sd;
  double sum_cb = 0, sum_cf = 0, sum_tf = 0;
  a.min_corr_filtered = kInf;
  a.min_snr_db = kInf;
  a.max_abs_rsd_error_band = a.max_abs_rsd_error_broadband = 0.0;
  for (std::size_t r = 0; r < result.runs.size(); ++r) {
    const BandMetrics& m = result.metrics_at(r, f, b);
    a.max_frame_leakage_db = max_ignoring_nan(a.max_frame_leakage_db, m.frame_leakage_db);
    a.max_vibration_leakage_db = max_ignoring_nan(a.max_vibration_leakage_db, m.vibration_leakage_db);
    const RunSd sd{m.sd_load_N, result.runs[r].bed_weight_N};
    if (result.runs[r].is_control) {
      control_sd.push_back(sd);
      continue;
    }
    cohesive_sd.push_back(sd);
    if (!result.runs[r].has_truth) continue;
    ++a.cohesive_runs;
    // NaN metrics (a flat truth) propagate into the sums and make the band unrankable.
    sum_cb += m.corr_broadband_truth;
    sum_cf += m.corr_filtered_truth;
    sum_tf += m.truth_fraction_in_band;
    a.min_corr_filtered = std::isnan(m.corr_filtered_truth) ? kNaN : std::min(a.min_corr_filtered, m.corr_filtered_truth);
    a.min_snr_db = std::isnan(m.snr_db) ? kNaN : std::min(a.min_snr_db, m.snr_db);
    a.max_abs_rsd_error_band =
        std::isnan(m.rsd_error_band) ? kNaN : std::max(a.max_abs_rsd_error_band, std::abs(m.rsd_error_band));
    a.max_abs_rsd_error_broadband = std::isnan(m.rsd_error_broadband)
                                        ? kNaN
                                        : std::max(a.max_abs_rsd_error_broadband, std::abs(m.rsd_error_broadband));
  }
  a.separation_ratio = separation_ratio(cohesive_sd, control_sd);
  if (a.cohesive_runs == 0) {
    a.mean_corr_broadband = a.mean_corr_filtered = a.min_corr_filtered = kNaN;
    a.max_abs_rsd_error_band = a.max_abs_rsd_error_broadband = a.min_snr_db = a.mean_truth_fraction = kNaN;
    a.ineligible_reason = "no cohesive run with truth";
    return a;
  }
  const double n = static_cast<double>(a.cohesive_runs);
  a.mean_corr_broadband = sum_cb / n;
  a.mean_corr_filtered = sum_cf / n;
  a.mean_truth_fraction = sum_tf / n;
  if (!(a.max_abs_rsd_error_band <= rk.max_rsd_error)) {
    a.ineligible_reason =
        "max |RSD error| " + percent(a.max_abs_rsd_error_band) + " > " + percent(rk.max_rsd_error);
  } else if (any_control && !(a.separation_ratio >= rk.min_separation_ratio)) {
    a.ineligible_reason = "separation ratio " + format_number(a.separation_ratio, 3) + " < " + format_number(rk.min_separation_ratio, 3);
  } else if (std::isnan(a.mean_corr_broadband)) {
    a.ineligible_reason = "correlation undefined";
  } else {
    a.eligible = true;
  }
  return a;
}

// Ranks filter f's bands that have cohesive runs: eligible first, then by decreasing score (NaN
// last), ties by lower band index; sets each aggregate's rank and returns the order.
std::vector<std::size_t> rank_bands(StudyResult& result, std::size_t f) {
  const std::size_t n_bands = result.grid.bands.size();
  std::vector<std::size_t> order;
  for (std::size_t b = 0; b < n_bands; ++b)
    if (result.aggregates[f * n_bands + b].cohesive_runs > 0) order.push_back(b);
  auto score = [&](std::size_t b) {
    const double s = result.aggregates[f * n_bands + b].mean_corr_broadband;
    return std::isnan(s) ? -kInf : s;
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    const bool ex = result.aggregates[f * n_bands + x].eligible, ey = result.aggregates[f * n_bands + y].eligible;
    if (ex != ey) return ex;
    return score(x) > score(y);
  });
  for (std::size_t i = 0; i < order.size(); ++i) result.aggregates[f * n_bands + order[i]].rank = i + 1;
  return order;
}

}  // namespace

RunEvaluation evaluate_study_run(const StudyRun& run, const FilterStudyOptions& options, const BandGrid& grid,
                                 FftPlanCache& cache) {
  validate(run);
  if (!(options.grid.hi_max_hz < run.sample_rate_hz / 2))
    throw std::invalid_argument("grid.hi_max_hz = " + format_number(options.grid.hi_max_hz, 6) +
                                " must be below the Nyquist frequency " + format_number(run.sample_rate_hz / 2, 6) +
                                " Hz of run '" + label(run) + "'");
  RunEvaluation ev;
  std::vector<double> e;
  ev.info = describe_run(run, options, cache, e);
  ev.metrics.resize(options.filters.size() * grid.bands.size());
  evaluate_run_bands(run, e, options, grid, cache, ev.metrics);
  return ev;
}

void set_bed_weight(RunEvaluation& ev, double bed_weight_N) {
  ev.info.bed_weight_N = bed_weight_N;
  for (BandMetrics& m : ev.metrics) {
    m.rsd_load_percent = rsd_percent_of_bed_weight(m.sd_load_N, bed_weight_N);
    if (!ev.info.has_truth) continue;
    m.rsd_truth_band_percent = rsd_percent_of_bed_weight(m.sd_truth_band_N, bed_weight_N);
    m.rsd_truth_broadband_percent = rsd_percent_of_bed_weight(m.sd_truth_broadband_N, bed_weight_N);
  }
}

StudyResult assemble_filter_study(const FilterStudyOptions& options, std::vector<RunEvaluation> runs) {
  validate(options);
  StudyResult result;
  result.options = options;
  result.grid = make_band_grid(options.grid);
  const std::size_t n_filters = options.filters.size();
  const std::size_t n_bands = result.grid.bands.size();
  for (RunEvaluation& ev : runs) {
    if (ev.metrics.size() != n_filters * n_bands)
      throw std::invalid_argument("assemble_filter_study: run '" + ev.info.label + "' has " +
                                  std::to_string(ev.metrics.size()) + " band metrics, the options give " +
                                  std::to_string(n_filters * n_bands) + " (filters x bands)");
    result.metrics.insert(result.metrics.end(), ev.metrics.begin(), ev.metrics.end());
    result.runs.push_back(std::move(ev.info));
  }
  bool any_control = false;
  for (const RunInfo& r : result.runs) any_control = any_control || r.is_control;
  result.aggregates.resize(n_filters * n_bands);
  result.ranking.resize(n_filters);
  for (std::size_t f = 0; f < n_filters; ++f) {
    for (std::size_t b = 0; b < n_bands; ++b)
      result.aggregates[f * n_bands + b] = aggregate_band(result, f, b, any_control, options.ranking);
    result.ranking[f] = rank_bands(result, f);
  }
  for (std::size_t r = 0; r < result.runs.size(); ++r) {
    if (result.runs[r].is_control || !result.runs[r].has_truth) continue;
    for (std::size_t f = 0; f < n_filters; ++f)
      result.paper_band_assessments.push_back(assess_band(result, r, f, result.grid.paper_index, options.adequacy));
  }
  return result;
}

StudyResult run_filter_study(std::span<const StudyRun> runs, const FilterStudyOptions& options,
                             FftPlanCache& cache) {
  validate(options);
  const BandGrid grid = make_band_grid(options.grid);
  std::vector<RunEvaluation> evaluations;
  for (const StudyRun& run : runs) evaluations.push_back(evaluate_study_run(run, options, grid, cache));
  return assemble_filter_study(options, std::move(evaluations));
}

BandAssessment assess_band(const StudyResult& study, std::size_t run_index, std::size_t filter,
                           std::size_t band_index, const AdequacyOptions& o) {
  BandAssessment a;
  a.run_index = run_index;
  a.band_index = band_index;
  a.filter = study.options.filters.at(filter);
  const RunInfo& run = study.runs.at(run_index);
  const BandMetrics& m = study.metrics_at(run_index, filter, band_index);
  const Band& b = m.band;
  auto fail = [&](std::string why) {
    a.adequate = false;
    a.reasons.push_back(std::move(why));
  };
  if (!run.has_truth) {
    fail("not assessed: the run has no truth channel");
    return a;
  }
  if (run.truth_peak_hz > b.hi_hz)
    fail("the bed signal peaks at " + format_number(run.truth_peak_hz, 3) + " Hz, above the band's high edge " +
         format_number(b.hi_hz, 4) + " Hz");
  else if (run.truth_peak_hz < b.lo_hz)
    fail("the bed signal peaks at " + format_number(run.truth_peak_hz, 3) + " Hz, below the band's low edge " +
         format_number(b.lo_hz, 4) + " Hz");
  if (run.truth_centroid_hz > b.hi_hz)
    fail("the bed signal's spectral centroid " + format_number(run.truth_centroid_hz, 3) + " Hz lies above the band's high edge " +
         format_number(b.hi_hz, 4) + " Hz");
  if (!(m.truth_fraction_in_band >= o.min_truth_fraction))
    fail("only " + percent(m.truth_fraction_in_band) + " of the bed-signal variance lies in " + band_text(b) +
         " (< " + percent(o.min_truth_fraction) + ")");
  const bool truth_in_band = m.truth_fraction_in_band > kNegligibleTruthFraction;
  if (!truth_in_band) fail("the band holds no measurable bed signal: the filtered load is all contamination");
  const StructuralFrequencies& s = run.structure;
  if (m.frame_leakage_db > o.max_leakage_db)
    fail("frame mode " + format_number(s.frame_mode_hz, 3) + " Hz " +
         (s.frame_mode_hz <= b.hi_hz ? "lies inside the band" : "is too close to the high edge") + " (leakage " +
         format_number(m.frame_leakage_db, 3) + " dB > " + format_number(o.max_leakage_db, 3) + " dB" +
         (std::isfinite(m.frame_residual_fraction)
              ? "; residual power there " + percent(m.frame_residual_fraction) + " of the in-band bed power)"
              : ")"));
  else if (m.frame_residual_fraction > o.max_structural_residual)
    fail("frame-mode ringing near " + format_number(s.frame_mode_hz, 3) + " Hz adds " + percent(m.frame_residual_fraction) +
         " of the in-band bed power as error (> " + percent(o.max_structural_residual) + ")");
  if (m.vibration_leakage_db > o.max_leakage_db)
    fail("vibration peak " + format_number(s.vibration_hz, 4) + " Hz leaks through (" + format_number(m.vibration_leakage_db, 3) +
         " dB > " + format_number(o.max_leakage_db, 3) + " dB)");
  if (!truth_in_band) return a;  // the checks below are relative to the band-limited truth
  if (s.wobble_hz && m.wobble_residual_fraction > o.max_structural_residual)
    fail("drum wobble at " + format_number(*s.wobble_hz, 3) + " Hz inside the band adds " + percent(m.wobble_residual_fraction) +
         " of the in-band bed power as error (> " + percent(o.max_structural_residual) + ")");
  if (!(std::abs(m.rsd_error_band) <= o.max_rsd_error))
    fail("RSD off by " + std::string(m.rsd_error_band > 0 ? "+" : "") + percent(m.rsd_error_band) +
         " against the band-limited bed signal (limit " + percent(o.max_rsd_error) + "; the error " +
         (std::abs(m.residual_truth_correlation) >= 0.5
              ? "correlates with the bed signal, r = " + format_number(m.residual_truth_correlation, 2) +
                    ": a gain error of the rig's dynamic response)"
              : "is mostly added contamination, r = " + format_number(m.residual_truth_correlation, 2) + ")"));
  if (!(m.corr_filtered_truth >= o.min_correlation))
    fail("correlation with the band-limited bed signal " + format_number(m.corr_filtered_truth, 3) + " < " +
         format_number(o.min_correlation, 3));
  return a;
}

}  // namespace vgdr::dsp
