// Band-pass filters: the paper's FFT brick-wall filter and a zero-phase Butterworth band-pass.
#pragma once
#include <complex>
#include <cstddef>
#include <span>
#include <vector>

#include "dsp/fft.h"

namespace vgdr::dsp {

// Inclusive range of rfft bins [first, last] of an n-sample record kept by the brick-wall filter.
struct BinRange {
  std::size_t first = 0;
  std::size_t last = 0;
  std::size_t count() const { return last - first + 1; }
};

// Bins k with f_lo_hz <= k fs / n <= f_hi_hz; a bin exactly at an edge is kept (a relative slack of
// 1e-9 bin absorbs rounding of k fs / n). Bins above Nyquist do not exist, so f_hi_hz is effectively
// min(f_hi_hz, fs/2). Throws std::invalid_argument when 0 <= f_lo_hz < f_hi_hz fails or no bin
// falls in the band (message gives the resolution fs / n).
BinRange brickwall_bins(std::size_t n, double sample_rate_hz, double f_lo_hz, double f_hi_hz);

// The filter of Faqih et al. (2006): forward FFT of x, every bin outside brickwall_bins() set to
// zero (with f_lo_hz > 0 this removes the mean), inverse FFT, scaled by 1/n. Preconditions:
// x.size() >= 2, sample_rate_hz > 0.
std::vector<double> brickwall_bandpass(std::span<const double> x, double sample_rate_hz,
                                       double f_lo_hz, double f_hi_hz, FftPlanCache& cache);

// H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
struct SecondOrderSection {
  double b0 = 1, b1 = 0, b2 = 0;
  double a1 = 0, a2 = 0;
};

// Digital Butterworth band-pass of prototype order `order` (the band-pass has 2*order poles and is
// returned as `order` second-order sections, each with zeros at z = +1 and z = -1). Designed from
// the analog low-pass prototype (poles exp(i pi (2k + order - 1) / (2 order))) by the low-pass to
// band-pass transform s -> (s^2 + W0^2) / (B s) with pre-warped edges W = 2 fs tan(pi f / fs),
// W0^2 = W_lo W_hi, B = W_hi - W_lo, then the bilinear transform; each section is scaled to unit
// gain at the centre frequency. Preconditions (std::invalid_argument naming the field):
// 1 <= order <= 20, 0 < f_lo_hz < f_hi_hz < fs / 2.
std::vector<SecondOrderSection> design_butterworth_bandpass(int order, double f_lo_hz, double f_hi_hz,
                                                            double sample_rate_hz);

// Complex frequency response of a cascade at frequency f_hz.
std::complex<double> frequency_response(std::span<const SecondOrderSection> sections, double f_hz,
                                        double sample_rate_hz);

// Causal filtering (transposed direct form II) from rest.
std::vector<double> sos_filter(std::span<const SecondOrderSection> sections, std::span<const double> x);

// Zero-phase forward-backward filtering (magnitude response |H|^2, no phase shift). Edges: each
// pass starts from the steady state of a constant input equal to its first sample (so a DC offset
// causes no start-up transient); optionally the signal is first extended at both ends by
// pad_samples samples of odd reflection (2 x_0 - x_i), clipped to x.size() - 1. Either way the first
// and last few time constants tau = 1 / (2 pi f_lo sin(pi / (2 order))) of the output carry edge
// transients of the order of the in-band amplitude (docs/dsp.md).
std::vector<double> filtfilt(std::span<const SecondOrderSection> sections, std::span<const double> x,
                             std::size_t pad_samples);

struct ButterworthOptions {
  int order = 4;               // prototype order (band-pass has 2*order poles); 1..20
  // filtfilt odd-reflection padding, in periods of f_lo_hz (>= 0). Default 0: steady-state initial
  // conditions only, which gave the smallest edge error on band-limited noise (docs/dsp.md).
  double pad_periods = 0.0;
};
void validate(const ButterworthOptions& options);

// design_butterworth_bandpass + filtfilt with pad = ceil(pad_periods * fs / f_lo_hz) samples.
std::vector<double> butterworth_bandpass(std::span<const double> x, double sample_rate_hz,
                                         double f_lo_hz, double f_hi_hz,
                                         const ButterworthOptions& options = {});

}  // namespace vgdr::dsp
