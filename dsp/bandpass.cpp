#include "dsp/format.h"
#include "dsp/bandpass.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vgdr::dsp {
namespace {


using cd = std::complex<double>;

}  // namespace

BinRange brickwall_bins(std::size_t n, double fs, double f_lo, double f_hi) {
  if (!(f_lo >= 0) || !(f_hi > f_lo) || !std::isfinite(f_lo))
    throw std::invalid_argument("band: need 0 <= band_lo_hz < band_hi_hz, got band_lo_hz = " + format_number(f_lo) +
                                ", band_hi_hz = " + format_number(f_hi));
  if (n < 2 || !(fs > 0)) throw std::invalid_argument("brickwall_bins: need n >= 2 and fs > 0");
  const double df = fs / static_cast<double>(n);
  const std::size_t top = n / 2;
  const double lo_bin = std::ceil(f_lo / df - 1e-9);
  const double hi_bin = std::isfinite(f_hi) ? std::floor(f_hi / df + 1e-9) : static_cast<double>(top);
  BinRange r;
  r.first = static_cast<std::size_t>(std::max(0.0, lo_bin));
  r.last = static_cast<std::size_t>(std::min(static_cast<double>(top), hi_bin));
  if (lo_bin > static_cast<double>(top) || r.last < r.first)
    throw std::invalid_argument("band [" + format_number(f_lo) + ", " + format_number(f_hi) + "] Hz contains no FFT bin of a " +
                                std::to_string(n) + "-sample record at " + format_number(fs) +
                                " Hz (bin spacing " + format_number(df) + " Hz, Nyquist " + format_number(fs / 2) + " Hz)");
  return r;
}

std::vector<double> brickwall_bandpass(std::span<const double> x, double fs, double f_lo, double f_hi,
                                       FftPlanCache& cache) {
  const std::size_t n = x.size();
  const BinRange keep = brickwall_bins(n, fs, f_lo, f_hi);
  auto fft = cache.acquire(n);
  std::copy(x.begin(), x.end(), fft->real().begin());
  fft->forward();
  auto X = fft->spectrum();
  std::fill(X.begin(), X.begin() + static_cast<std::ptrdiff_t>(keep.first), cd(0.0, 0.0));
  std::fill(X.begin() + static_cast<std::ptrdiff_t>(keep.last + 1), X.end(), cd(0.0, 0.0));
  fft->inverse();
  std::vector<double> out(n);
  const double scale = 1.0 / static_cast<double>(n);
  const auto y = fft->real();
  for (std::size_t i = 0; i < n; ++i) out[i] = y[i] * scale;
  return out;
}

std::vector<SecondOrderSection> design_butterworth_bandpass(int order, double f_lo, double f_hi, double fs) {
  if (order < 1 || order > 20)
    throw std::invalid_argument("butterworth.order = " + std::to_string(order) + " must be in [1, 20]");
  if (!(fs > 0) || !std::isfinite(fs))
    throw std::invalid_argument("sample_rate_hz = " + format_number(fs) + " must be finite and > 0");
  if (!(f_lo > 0) || !(f_hi > f_lo) || !(f_hi < fs / 2))
    throw std::invalid_argument("butterworth band: need 0 < band_lo_hz < band_hi_hz < Nyquist (" + format_number(fs / 2) +
                                " Hz), got band_lo_hz = " + format_number(f_lo) + ", band_hi_hz = " + format_number(f_hi));
  const double pi = std::numbers::pi;
  const double w_lo = 2 * fs * std::tan(pi * f_lo / fs);
  const double w_hi = 2 * fs * std::tan(pi * f_hi / fs);
  const double w0sq = w_lo * w_hi;
  const double bw = w_hi - w_lo;
  const double omega0 = 2 * std::atan(std::sqrt(w0sq) / (2 * fs));  // digital centre [rad/sample]
  auto bilinear = [&](cd s) { return (2 * fs + s) / (2 * fs - s); };
  std::vector<SecondOrderSection> sections;
  auto add = [&](cd z1, cd z2) {
    SecondOrderSection sec;
    sec.b0 = 1;
    sec.b1 = 0;
    sec.b2 = -1;
    sec.a1 = -(z1 + z2).real();
    sec.a2 = (z1 * z2).real();
    const cd h = frequency_response(std::span<const SecondOrderSection>(&sec, 1), omega0 * fs / (2 * pi), fs);
    const double g = 1.0 / std::abs(h);
    sec.b0 *= g;
    sec.b2 *= g;
    sections.push_back(sec);
  };
  for (int k = 1; k <= order; ++k) {
    const cd p = std::polar(1.0, pi * (2.0 * k + order - 1) / (2.0 * order));
    if (p.imag() < -1e-12) continue;  // handled with its conjugate
    const cd disc = std::sqrt(p * p * bw * bw - 4.0 * w0sq);
    const cd s1 = (p * bw + disc) / 2.0;
    const cd s2 = (p * bw - disc) / 2.0;
    if (std::abs(p.imag()) <= 1e-12) {
      add(bilinear(s1), bilinear(s2));  // real prototype pole: s1, s2 real or a conjugate pair
    } else {
      add(bilinear(s1), std::conj(bilinear(s1)));
      add(bilinear(s2), std::conj(bilinear(s2)));
    }
  }
  return sections;
}

std::complex<double> frequency_response(std::span<const SecondOrderSection> sections, double f_hz, double fs) {
  const cd zinv = std::polar(1.0, -2 * std::numbers::pi * f_hz / fs);
  cd h(1.0, 0.0);
  for (const auto& s : sections)
    h *= (s.b0 + zinv * (s.b1 + zinv * s.b2)) / (1.0 + zinv * (s.a1 + zinv * s.a2));
  return h;
}

namespace {

// Filters x in place through the cascade; state per section (z1, z2) initialised to the steady
// state for a constant input `u0` (u0 = 0: from rest).
void run_cascade(std::span<const SecondOrderSection> sections, std::span<double> x, double u0) {
  double u = u0;
  for (const auto& s : sections) {
    const double denom = 1.0 + s.a1 + s.a2;
    const double g = denom != 0.0 ? (s.b0 + s.b1 + s.b2) / denom : 0.0;
    const double y_ss = g * u;
    double z1 = y_ss - s.b0 * u;
    double z2 = s.b2 * u - s.a2 * y_ss;
    for (double& v : x) {
      const double in = v;
      const double y = s.b0 * in + z1;
      z1 = s.b1 * in - s.a1 * y + z2;
      z2 = s.b2 * in - s.a2 * y;
      v = y;
    }
    u = y_ss;
  }
}

}  // namespace

std::vector<double> sos_filter(std::span<const SecondOrderSection> sections, std::span<const double> x) {
  std::vector<double> y(x.begin(), x.end());
  run_cascade(sections, y, 0.0);
  return y;
}

std::vector<double> filtfilt(std::span<const SecondOrderSection> sections, std::span<const double> x,
                             std::size_t pad) {
  const std::size_t n = x.size();
  if (n == 0) return {};
  pad = std::min(pad, n - 1);
  std::vector<double> ext(n + 2 * pad);
  for (std::size_t i = 1; i <= pad; ++i) {
    ext[pad - i] = 2 * x[0] - x[i];
    ext[pad + n - 1 + i] = 2 * x[n - 1] - x[n - 1 - i];
  }
  std::copy(x.begin(), x.end(), ext.begin() + static_cast<std::ptrdiff_t>(pad));
  run_cascade(sections, ext, ext.front());
  std::reverse(ext.begin(), ext.end());
  run_cascade(sections, ext, ext.front());
  std::reverse(ext.begin(), ext.end());
  return std::vector<double>(ext.begin() + static_cast<std::ptrdiff_t>(pad),
                             ext.begin() + static_cast<std::ptrdiff_t>(pad + n));
}

void validate(const ButterworthOptions& o) {
  if (o.order < 1 || o.order > 20)
    throw std::invalid_argument("butterworth.order = " + std::to_string(o.order) + " must be in [1, 20]");
  if (!std::isfinite(o.pad_periods) || o.pad_periods < 0)
    throw std::invalid_argument("butterworth.pad_periods = " + format_number(o.pad_periods) + " must be >= 0");
}

std::vector<double> butterworth_bandpass(std::span<const double> x, double fs, double f_lo, double f_hi,
                                         const ButterworthOptions& options) {
  validate(options);
  const auto sections = design_butterworth_bandpass(options.order, f_lo, f_hi, fs);
  const auto pad = static_cast<std::size_t>(std::ceil(options.pad_periods * fs / f_lo));
  return filtfilt(sections, x, pad);
}

}  // namespace vgdr::dsp
