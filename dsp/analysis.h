// End-to-end GDR analysis of one recording: units -> (density normalisation) -> band-pass ->
// statistics, RSD, spectrum, peaks, avalanches, warnings. See docs/dsp.md.
#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "dsp/avalanche.h"
#include "dsp/bandpass.h"
#include "dsp/fft.h"
#include "dsp/recording.h"
#include "dsp/spectrum.h"
#include "dsp/statistics.h"

namespace vgdr::dsp {

enum class FilterKind { brickwall, butterworth };
enum class SpectrumMethod { periodogram, welch };
const char* to_string(FilterKind kind);
const char* to_string(SpectrumMethod method);

struct AnalysisOptions {
  double band_lo_hz = 0.1;  // low band edge [Hz], > 0
  double band_hi_hz = 5.0;  // high band edge [Hz], > band_lo_hz; clipped to Nyquist with a warning
  FilterKind filter = FilterKind::brickwall;
  ButterworthOptions butterworth;  // used when filter == butterworth
  // Bulk density [kg/m^3]; when set, the signal is divided by density * g and analysed as a
  // "volume" [m^3] (Faqih et al. 2006). RSD does not depend on it.
  std::optional<double> density_kg_m3;
  // Mean weight of the powder bed [N] (> 0): the RSD reference. When absent, the mean of the raw
  // signal is used instead and a warning says so.
  std::optional<double> bed_weight_N;
  // What the RSD is relative to. Absent: bed_weight when bed_weight_N is set, else raw_mean with a
  // warning. bed_weight needs bed_weight_N, load_cell_full_scale needs load_cell_full_scale_N, sd_cm3
  // needs density_kg_m3.
  std::optional<RsdReference> rsd_reference;
  // The load cell's rated capacity [N] (> 0), for rsd_reference = load_cell_full_scale.
  std::optional<double> load_cell_full_scale_N;
  std::optional<CountsCalibration> counts_calibration;  // required for recordings in counts
  SpectrumMethod spectrum_method = SpectrumMethod::periodogram;
  WelchOptions welch;
  std::size_t n_peaks = 10;             // peaks listed over the whole spectrum and inside the band
  std::size_t peak_min_separation_bins = 5;
  AvalancheOptions avalanche;
  // Saturation warning: a run of at least this many identical samples at the signal's max or min.
  std::size_t clip_run_min_samples = 20;
};
// Throws std::invalid_argument naming the option (band_lo_hz, band_hi_hz, butterworth.order,
// density_kg_m3, bed_weight_N, rsd_reference, load_cell_full_scale_N, welch.segment_samples, n_peaks,
// clip_run_min_samples, ...).
void validate(const AnalysisOptions& options);

// Mass [kg] whose weight is the sd_grams reference: 100 g, so that 100 * SD / reference is the SD in
// grams of weight.
inline constexpr double kSdGramsReferenceMass_kg = 0.1;
// Volume [m^3] of the sd_cm3 reference: 100 cm^3, so that 100 * SD / reference is the SD in cm^3.
inline constexpr double kSdCm3ReferenceVolume_m3 = 1.0e-4;

// The RSD's reference: its kind and value in the analysed signal's unit (N, or m^3 with
// options.density_kg_m3, where a force reference F becomes F / (density g)). raw_mean_signal is the
// mean of the analysed raw signal (that unit). Preconditions: validate(options) passed; throws
// std::invalid_argument when the chosen reference is zero or not finite (a raw mean of 0).
struct RsdReferenceValue {
  RsdReference kind = RsdReference::bed_weight;
  double value = 0.0;
};
RsdReferenceValue rsd_reference_value(const AnalysisOptions& options, double raw_mean_signal);

struct AnalysisResult {
  std::string source;
  std::optional<double> speed_rpm;
  double sample_rate_hz = 0.0;
  std::size_t n_samples = 0;
  double duration_s = 0.0;      // n_samples / sample_rate_hz
  double start_time_s = 0.0;
  double band_lo_hz = 0.0;      // band actually used (band_hi_hz may be clipped to Nyquist)
  double band_hi_hz = 0.0;
  FilterKind filter = FilterKind::brickwall;
  std::string signal_unit;      // "N", or "m3" with density normalisation

  double raw_mean = 0.0;        // mean of the (normalised) raw signal, signal_unit
  double raw_sd = 0.0;          // population SD of the raw signal
  double mean = 0.0;            // mean of the filtered signal (~0)
  double variance = 0.0;        // population variance of the filtered signal, signal_unit^2
  double sd = 0.0;              // its square root
  double rsd_percent = 0.0;     // 100 * sd / rsd_reference_value
  RsdReference rsd_reference = RsdReference::bed_weight;
  double rsd_reference_value = 0.0;  // in signal_unit (bed weight, or bed volume with density)
  // Record-length uncertainty of rsd_percent: standard error in percentage points by batch means
  // (batch_means_sd) of the filtered signal over blocks of one period of band_lo_hz (10 s for the
  // paper's band); absent when the record holds fewer than 2 blocks or the RSD is undefined. It is the
  // scatter a longer record of the same bed would average out, not the spread between beds (seeds).
  std::optional<double> rsd_se_percent;
  std::size_t rsd_se_blocks = 0;     // blocks it used (its own degrees of freedom + 1)
  double rsd_se_block_s = 0.0;       // their length, s: floor(sample_rate_hz / band_lo_hz) samples
  std::vector<double> rsd_block_percent;  // each block's RSD, 100 * block SD / reference, in record order
                                          // (empty with rsd_se_percent): shows a non-stationary record

  std::vector<double> filtered;      // the band-passed signal, signal_unit, same length as input
  SpectrumMethod spectrum_method = SpectrumMethod::periodogram;
  Spectrum spectrum;                 // PSD of the mean-removed raw signal, signal_unit^2/Hz
  std::vector<Peak> peaks;           // strongest peaks over (0, Nyquist]
  std::vector<Peak> peaks_in_band;   // strongest peaks in [band_lo_hz, band_hi_hz]
  AvalancheStats avalanches;         // of the filtered signal
  std::vector<std::string> warnings;
};

// Analyses one recording. Throws std::invalid_argument on bad options (validate), when the
// record cannot support the band (f_lo at or above Nyquist, shorter than one period of f_lo,
// no FFT bin in the band), when the RSD has no reference (no bed weight and a raw mean of 0), or
// when a result would not be finite (require_finite; samples far beyond any load cell's range). Reuses FFT plans from `cache` (pass one cache to many calls).
AnalysisResult analyze(const Recording& recording, const AnalysisOptions& options, FftPlanCache& cache);
// Every number of `r` that a summary reports is finite; throws std::invalid_argument naming the source
// and the first field that is not (analyze calls it last, so it never returns a NaN or inf result).
void require_finite(const AnalysisResult& r);

// Convenience overload with a private plan cache (plans are not reused across calls).
AnalysisResult analyze(const Recording& recording, const AnalysisOptions& options = {});

}  // namespace vgdr::dsp
