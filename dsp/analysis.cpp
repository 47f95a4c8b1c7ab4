#include "dsp/format.h"
#include "dsp/analysis.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "dsp/normalize.h"

namespace vgdr::dsp {
namespace {

// Runs of >= min_run identical samples equal to the signal's maximum or minimum.
void clipping_warnings(std::span<const double> x, double fs, double t0, std::size_t min_run,
                       std::vector<std::string>& warnings) {
  const auto [lo_it, hi_it] = std::minmax_element(x.begin(), x.end());
  const double lo = *lo_it, hi = *hi_it;
  if (lo == hi) {
    warnings.push_back("signal is constant (" + format_number(lo, 6) + "): nothing to analyse");
    return;
  }
  for (const double level : {hi, lo}) {
    std::size_t runs = 0, longest = 0, longest_at = 0;
    for (std::size_t i = 0; i < x.size();) {
      if (x[i] != level) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < x.size() && x[j] == level) ++j;
      if (j - i >= min_run) {
        ++runs;
        if (j - i > longest) {
          longest = j - i;
          longest_at = i;
        }
      }
      i = j;
    }
    if (runs > 0)
      warnings.push_back("possible saturation/clipping: " + std::to_string(runs) + " run(s) of >= " +
                         std::to_string(min_run) + " identical samples at the " +
                         (level == hi ? "maximum " : "minimum ") + format_number(level, 6) + " (longest " +
                         std::to_string(longest) + " samples at t = " +
                         format_number(t0 + static_cast<double>(longest_at) / fs, 6) + " s)");
  }
}

// Throws for a value that is not finite: the one message of require_finite.
void require_finite_value(const std::string& source, const char* field, double v) {
  if (!std::isfinite(v))
    throw std::invalid_argument(source + ": " + field + " = " + format_number(v) +
                                " is not finite: the signal's values are too large to analyse (a load "
                                "cell's samples are far smaller; see docs/reliability.md)");
}

}  // namespace

const char* to_string(FilterKind kind) {
  return kind == FilterKind::brickwall ? "brickwall" : "butterworth";
}
const char* to_string(SpectrumMethod method) {
  return method == SpectrumMethod::periodogram ? "periodogram" : "welch";
}

void validate(const AnalysisOptions& o) {
  if (!std::isfinite(o.band_lo_hz) || o.band_lo_hz <= 0)
    throw std::invalid_argument("band_lo_hz = " + format_number(o.band_lo_hz, 6) + " must be finite and > 0");
  if (!std::isfinite(o.band_hi_hz) || o.band_hi_hz <= o.band_lo_hz)
    throw std::invalid_argument("band_hi_hz = " + format_number(o.band_hi_hz, 6) + " must be finite and > band_lo_hz = " +
                                format_number(o.band_lo_hz, 6));
  validate(o.butterworth);
  if (o.density_kg_m3 && (!std::isfinite(*o.density_kg_m3) || *o.density_kg_m3 <= 0))
    throw std::invalid_argument("density_kg_m3 = " + format_number(*o.density_kg_m3, 6) + " must be finite and > 0");
  if (o.bed_weight_N && (!std::isfinite(*o.bed_weight_N) || *o.bed_weight_N <= 0))
    throw std::invalid_argument("bed_weight_N = " + format_number(*o.bed_weight_N, 6) + " must be finite and > 0");
  if (o.load_cell_full_scale_N && (!std::isfinite(*o.load_cell_full_scale_N) || *o.load_cell_full_scale_N <= 0))
    throw std::invalid_argument("load_cell_full_scale_N = " + format_number(*o.load_cell_full_scale_N, 6) +
                                " must be finite and > 0");
  if (o.rsd_reference == RsdReference::bed_weight && !o.bed_weight_N)
    throw std::invalid_argument("rsd_reference = bed_weight needs bed_weight_N (--bed-mass-kg)");
  if (o.rsd_reference == RsdReference::load_cell_full_scale && !o.load_cell_full_scale_N)
    throw std::invalid_argument("rsd_reference = load_cell_full_scale needs load_cell_full_scale_N (--rig)");
  if (o.rsd_reference == RsdReference::sd_cm3 && !o.density_kg_m3)
    throw std::invalid_argument("rsd_reference = sd_cm3 needs density_kg_m3 (--density-kg-m3)");
  if (o.counts_calibration) validate(*o.counts_calibration);
  validate(o.welch);
  if (o.n_peaks < 1) throw std::invalid_argument("n_peaks = 0 must be >= 1");
  validate(o.avalanche);
  if (o.clip_run_min_samples < 2)
    throw std::invalid_argument("clip_run_min_samples = " + std::to_string(o.clip_run_min_samples) +
                                " must be >= 2");
}

RsdReferenceValue rsd_reference_value(const AnalysisOptions& o, double raw_mean_signal) {
  const RsdReference kind =
      o.rsd_reference ? *o.rsd_reference : (o.bed_weight_N ? RsdReference::bed_weight : RsdReference::raw_mean);
  // A force [N] in the analysed signal's unit.
  auto signal_unit = [&](double force_N) {
    return o.density_kg_m3 ? force_N / (*o.density_kg_m3 * kStandardGravity_m_s2) : force_N;
  };
  RsdReferenceValue r{kind, 0.0};
  switch (kind) {
    case RsdReference::bed_weight: r.value = signal_unit(o.bed_weight_N.value_or(0.0)); break;
    case RsdReference::raw_mean: r.value = raw_mean_signal; break;
    case RsdReference::load_cell_full_scale: r.value = signal_unit(o.load_cell_full_scale_N.value_or(0.0)); break;
    case RsdReference::sd_grams: r.value = signal_unit(kSdGramsReferenceMass_kg * kStandardGravity_m_s2); break;
    case RsdReference::sd_cm3: r.value = kSdCm3ReferenceVolume_m3; break;
  }
  if (!(r.value != 0.0 && std::isfinite(r.value))) {
    const std::string what = kind == RsdReference::raw_mean ? "the mean of the raw signal" : to_string(kind);
    throw std::invalid_argument("the RSD reference, " + what + ", is " + format_number(r.value) +
                                (o.density_kg_m3 ? " m3" : " N") +
                                ": the RSD is undefined; give the bed weight (bed_weight_N / --bed-mass-kg)");
  }
  return r;
}

AnalysisResult analyze(const Recording& rec, const AnalysisOptions& o) {
  FftPlanCache cache;
  return analyze(rec, o, cache);
}

namespace {

// The band against the recording: band_lo below Nyquist, band_hi below it for the Butterworth filter
// (clipped to it, with a warning, for the brick wall), the record at least one period of band_lo long
// (a warning under ten). Sets r.band_lo_hz, r.band_hi_hz; r.duration_s must be set.
void check_band_against_record(const AnalysisOptions& o, double fs, AnalysisResult& r) {
  const double nyquist = fs / 2;
  if (o.band_lo_hz >= nyquist)
    throw std::invalid_argument("band_lo_hz = " + format_number(o.band_lo_hz, 6) + " Hz is not below the Nyquist frequency " +
                                format_number(nyquist, 6) + " Hz of the recording");
  r.band_lo_hz = o.band_lo_hz;
  r.band_hi_hz = o.band_hi_hz;
  if (o.band_hi_hz >= nyquist) {
    if (o.filter == FilterKind::butterworth)
      throw std::invalid_argument("band_hi_hz = " + format_number(o.band_hi_hz, 6) + " Hz must be below the Nyquist frequency " +
                                  format_number(nyquist, 6) + " Hz for the butterworth filter");
    if (o.band_hi_hz > nyquist) {
      r.band_hi_hz = nyquist;
      r.warnings.push_back("band_hi_hz = " + format_number(o.band_hi_hz, 6) + " Hz is above the Nyquist frequency " +
                           format_number(nyquist, 6) + " Hz; band clipped to Nyquist");
    }
  }
  const double period = 1.0 / o.band_lo_hz;
  // A record of exactly one (or ten) periods passes whatever the rounding of its sample rate.
  const double duration_s = r.duration_s * (1.0 + kRecordDurationRelativeTolerance);
  if (duration_s < period)
    throw std::invalid_argument("record of " + format_number(r.duration_s, 6) + " s is shorter than one period (" + format_number(period, 6) +
                                " s) of band_lo_hz = " + format_number(o.band_lo_hz, 6) + " Hz");
  if (duration_s < 10 * period)
    r.warnings.push_back("record of " + format_number(r.duration_s, 6) + " s is shorter than 10 periods (" + format_number(10 * period, 6) +
                         " s) of band_lo_hz = " + format_number(o.band_lo_hz, 6) + " Hz: the low band edge is poorly resolved");
}

// The RSD of r.filtered against its reference, and its standard error from batch means over blocks of
// one period of band_lo (with each block's RSD). r.filtered, r.sd, r.raw_mean, r.n_samples and the band
// must be set.
void rsd_and_its_error(const AnalysisOptions& o, double fs, AnalysisResult& r) {
  if (!o.rsd_reference && !o.bed_weight_N) {
    r.warnings.push_back(
        "no bed weight given (bed_weight_N / --bed-mass-kg): RSD is relative to the mean of the raw signal (" +
        format_number(r.raw_mean, 6) + " " + r.signal_unit + "), which includes the drum and frame dead weight");
  }
  try {
    const RsdReferenceValue ref = rsd_reference_value(o, r.raw_mean);
    r.rsd_reference = ref.kind;
    r.rsd_reference_value = ref.value;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(r.source + ": " + e.what());
  }
  r.rsd_percent = rsd_percent(r.sd, r.rsd_reference_value);
  // One period of band_lo in samples; the relative 1e-9 keeps a sample rate read from a time column
  // (1999.9999999 Hz) from losing a sample per block to rounding.
  const double period_samples = fs / r.band_lo_hz;
  const auto block_samples = static_cast<std::size_t>(std::floor(period_samples * (1.0 + 1e-9)));
  r.rsd_se_block_s = static_cast<double>(block_samples) / fs;
  if (std::isfinite(r.rsd_percent) && block_samples >= 1 && r.n_samples / block_samples >= 2) {
    const BatchMeansSd b = batch_means_sd(r.filtered, block_samples);
    r.rsd_se_percent = r.rsd_percent * b.relative_se;
    r.rsd_se_blocks = b.blocks;
    for (const double sd_k : b.block_sd) r.rsd_block_percent.push_back(rsd_percent(sd_k, r.rsd_reference_value));
  }
}

// The spectrum of the unfiltered signal and its peaks, over all frequencies and inside the band.
void spectrum_and_peaks(const std::vector<double>& signal, double fs, const AnalysisOptions& o, FftPlanCache& cache,
                        AnalysisResult& r) {
  r.spectrum_method = o.spectrum_method;
  r.spectrum = o.spectrum_method == SpectrumMethod::periodogram ? periodogram(signal, fs, cache)
                                                                : welch(signal, fs, o.welch, cache);
  for (double v : r.spectrum.psd) require_finite_value(r.source, "spectrum", v);
  PeakOptions all;
  all.max_peaks = o.n_peaks;
  all.min_separation_bins = o.peak_min_separation_bins;
  all.f_min_hz = 0.0;
  all.f_max_hz = fs / 2;
  r.peaks = find_peaks(r.spectrum, all);
  PeakOptions band = all;
  band.f_min_hz = r.band_lo_hz;
  band.f_max_hz = r.band_hi_hz;
  r.peaks_in_band = find_peaks(r.spectrum, band);
}

}  // namespace

AnalysisResult analyze(const Recording& rec, const AnalysisOptions& o, FftPlanCache& cache) {
  validate(o);
  validate(rec);
  const std::size_t n = rec.load.size();
  if (n < 2) throw std::invalid_argument("recording.load has " + std::to_string(n) + " samples; need >= 2");
  AnalysisResult r;
  r.source = rec.source;
  r.speed_rpm = rec.speed_rpm;
  r.sample_rate_hz = rec.sample_rate_hz;
  r.n_samples = n;
  r.duration_s = static_cast<double>(n) / rec.sample_rate_hz;
  r.start_time_s = rec.start_time_s;
  r.filter = o.filter;
  const double fs = rec.sample_rate_hz;
  check_band_against_record(o, fs, r);
  clipping_warnings(rec.load, fs, rec.start_time_s, o.clip_run_min_samples, r.warnings);

  std::vector<double> signal = to_newtons(rec, o.counts_calibration);
  if (o.density_kg_m3) signal = weight_to_volume_m3(signal, *o.density_kg_m3, kStandardGravity_m_s2);
  r.signal_unit = std::string(o.density_kg_m3 ? "m3" : "N");
  for (double v : signal) require_finite_value(r.source, "load in N (after the unit conversion)", v);
  r.raw_mean = mean(signal);
  r.raw_sd = standard_deviation(signal);

  r.filtered = o.filter == FilterKind::brickwall
                   ? brickwall_bandpass(signal, fs, r.band_lo_hz, r.band_hi_hz, cache)
                   : butterworth_bandpass(signal, fs, r.band_lo_hz, r.band_hi_hz, o.butterworth);
  // What follows (statistics, peaks, the avalanche detector) needs a finite signal: stop here if not.
  for (double v : r.filtered) require_finite_value(r.source, "filtered signal", v);
  r.mean = mean(r.filtered);
  r.variance = variance(r.filtered);
  r.sd = standard_deviation(r.filtered);
  rsd_and_its_error(o, fs, r);
  spectrum_and_peaks(signal, fs, o, cache, r);
  r.avalanches = detect_avalanches(r.filtered, fs, rec.start_time_s, o.avalanche);
  require_finite(r);
  return r;
}

void require_finite(const AnalysisResult& r) {
  const auto check = [&](const char* field, double v) { require_finite_value(r.source, field, v); };
  check("raw.mean", r.raw_mean);
  check("raw.sd", r.raw_sd);
  check("filtered.mean", r.mean);
  check("filtered.variance", r.variance);
  check("filtered.sd", r.sd);
  check("rsd_percent", r.rsd_percent);
  check("rsd_reference.value", r.rsd_reference_value);
  if (r.rsd_se_percent) check("rsd_se_percent", *r.rsd_se_percent);
  for (double v : r.rsd_block_percent) check("rsd_se.block_rsd_percent", v);
  for (double v : r.filtered) check("filtered signal", v);
  for (double v : r.spectrum.psd) check("spectrum", v);
  for (const Peak& p : r.peaks) check("peaks", p.power);
  const AvalancheStats& a = r.avalanches;
  for (double v : {a.threshold, a.mean_amplitude, a.sd_amplitude, a.mean_interval_s, a.sd_interval_s, a.rate_hz})
    check("avalanches", v);
  for (double v : a.histogram_edges) check("avalanches.histogram_edges", v);
}

}  // namespace vgdr::dsp
