// One-sided power spectral densities (periodogram, Welch) and a spectral peak finder.
//
// Scaling (signal unit U, sample rate fs, N samples, DFT X_k = sum_j x_j e^{-2 pi i jk/N}):
//   periodogram  P_k = c_k |X_k|^2 / (fs N),          k = 0..floor(N/2), f_k = k fs / N,
//   Welch        P_k = mean over segments of c_k |sum_j w_j x_j e^{..}|^2 / (fs sum_j w_j^2),
// with c_k = 1 at DC and (N even) at Nyquist, 2 otherwise. PSD unit: U^2/Hz. Parseval: for the
// periodogram, sum_k P_k * (fs/N) equals the population variance of the mean-removed signal.
#pragma once
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dsp/fft.h"

namespace vgdr::dsp {

struct Spectrum {
  std::vector<double> frequency_hz;  // f_k = k * resolution_hz
  std::vector<double> psd;           // one-sided PSD [signal unit^2 / Hz]
  double resolution_hz = 0.0;        // bin spacing fs / (segment length)
};

// Periodogram of x - mean(x). Preconditions: x.size() >= 2, sample_rate_hz > 0.
Spectrum periodogram(std::span<const double> x, double sample_rate_hz, FftPlanCache& cache);

struct WelchOptions {
  std::size_t segment_samples = 16384;  // segment length L (>= 2; clipped to the record length)
  // Segments overlap by 50 % (step L/2) and use a periodic Hann window
  // w_j = 0.5 - 0.5 cos(2 pi j / L); each segment has its own mean removed.
};
void validate(const WelchOptions& options);

// Welch's averaged periodogram. Preconditions: x.size() >= 2, sample_rate_hz > 0.
Spectrum welch(std::span<const double> x, double sample_rate_hz, const WelchOptions& options,
               FftPlanCache& cache);

struct Peak {
  double frequency_hz = 0.0;
  double power = 0.0;  // PSD value at the peak bin [signal unit^2 / Hz]
  std::size_t bin = 0;
};

struct PeakOptions {
  std::size_t max_peaks = 10;               // return at most this many
  double f_min_hz = 0.0;                    // search range [f_min_hz, f_max_hz], inclusive
  double f_max_hz = std::numeric_limits<double>::infinity();
  std::size_t min_separation_bins = 5;      // chosen peaks are at least this many bins apart
};
void validate(const PeakOptions& options);

// The strongest local maxima of spec.psd (psd[k-1] < psd[k] >= psd[k+1], k interior) with
// frequency in [f_min_hz, f_max_hz], chosen greedily by decreasing power subject to the minimum
// separation; returned in decreasing power.
std::vector<Peak> find_peaks(const Spectrum& spec, const PeakOptions& options);

// A line the instrument itself is expected to put into the spectrum (frame mode, base vibration,
// drum wobble), searched for in a window around its expected frequency.
struct ExpectedLine {
  std::string name;              // label, e.g. "frame mode"
  double frequency_hz = 0.0;     // expected frequency [Hz], finite, > 0
  double relative_window = 0.1;  // search [f (1 - w), f (1 + w)], at least +-1 bin; w in (0, 1)
};
void validate(const ExpectedLine& line);  // throws std::invalid_argument naming the line and field

struct LineMatch {
  ExpectedLine line;
  double search_lo_hz = 0.0;  // the window searched [Hz]
  double search_hi_hz = 0.0;
  std::optional<Peak> peak;   // strongest local maximum in the window; empty when it has none
};

// For each expected line, the strongest local maximum of spec.psd in its search window. Ranking
// peaks by window rather than by power labels a narrow line (180 Hz vibration) that is weaker than
// the noise on a broad resonance (the frame mode) and would be lost in a global power ranking.
// Precondition: spec.resolution_hz > 0.
std::vector<LineMatch> match_expected_lines(const Spectrum& spec, std::span<const ExpectedLine> lines);

}  // namespace vgdr::dsp
