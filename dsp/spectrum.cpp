#include "dsp/spectrum.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>

#include "dsp/normalize.h"

namespace vgdr::dsp {
namespace {

void check_signal(std::span<const double> x, double fs, const char* who) {
  if (x.size() < 2)
    throw std::invalid_argument(std::string(who) + ": need at least 2 samples, got " +
                                std::to_string(x.size()));
  if (!std::isfinite(fs) || fs <= 0)
    throw std::invalid_argument(std::string(who) + ": sample_rate_hz must be finite and > 0");
}

// Adds c_k |X_k|^2 * scale to psd[k] for the spectrum in `fft`.
void accumulate_one_sided(Fft& fft, double scale, std::vector<double>& psd) {
  const std::size_t n = fft.size();
  const auto X = fft.spectrum();
  for (std::size_t k = 0; k < X.size(); ++k) {
    const bool single = (k == 0) || (n % 2 == 0 && k == n / 2);
    psd[k] += (single ? 1.0 : 2.0) * std::norm(X[k]) * scale;
  }
}

Spectrum make_axis(std::size_t n, double fs) {
  Spectrum s;
  s.resolution_hz = fs / static_cast<double>(n);
  s.frequency_hz.resize(n / 2 + 1);
  s.psd.assign(n / 2 + 1, 0.0);
  for (std::size_t k = 0; k < s.frequency_hz.size(); ++k)
    s.frequency_hz[k] = static_cast<double>(k) * s.resolution_hz;
  return s;
}

}  // namespace

Spectrum periodogram(std::span<const double> x, double fs, FftPlanCache& cache) {
  check_signal(x, fs, "periodogram");
  const std::size_t n = x.size();
  auto fft = cache.acquire(n);
  const double m = mean(x);
  auto in = fft->real();
  for (std::size_t i = 0; i < n; ++i) in[i] = x[i] - m;
  fft->forward();
  Spectrum s = make_axis(n, fs);
  accumulate_one_sided(*fft, 1.0 / (fs * static_cast<double>(n)), s.psd);
  return s;
}

void validate(const WelchOptions& o) {
  if (o.segment_samples < 2)
    throw std::invalid_argument("welch.segment_samples = " + std::to_string(o.segment_samples) +
                                " must be >= 2");
}

Spectrum welch(std::span<const double> x, double fs, const WelchOptions& options, FftPlanCache& cache) {
  check_signal(x, fs, "welch");
  validate(options);
  const std::size_t L = std::min(options.segment_samples, x.size());
  const std::size_t step = std::max<std::size_t>(1, L / 2);
  std::vector<double> w(L);
  double w2 = 0.0;
  for (std::size_t j = 0; j < L; ++j) {
    w[j] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(j) / static_cast<double>(L));
    w2 += w[j] * w[j];
  }
  auto fft = cache.acquire(L);
  Spectrum s = make_axis(L, fs);
  std::size_t segments = 0;
  const double scale = 1.0 / (fs * w2);
  for (std::size_t start = 0; start + L <= x.size(); start += step, ++segments) {
    const auto seg = x.subspan(start, L);
    const double m = mean(seg);
    auto in = fft->real();
    for (std::size_t j = 0; j < L; ++j) in[j] = (seg[j] - m) * w[j];
    fft->forward();
    accumulate_one_sided(*fft, scale, s.psd);
  }
  for (double& p : s.psd) p /= static_cast<double>(segments);
  return s;
}

void validate(const PeakOptions& o) {
  if (!(o.f_min_hz >= 0) || std::isnan(o.f_max_hz) || !(o.f_max_hz >= o.f_min_hz))
    throw std::invalid_argument("peaks: need 0 <= f_min_hz <= f_max_hz, got f_min_hz = " +
                                std::to_string(o.f_min_hz) + ", f_max_hz = " + std::to_string(o.f_max_hz));
}

std::vector<Peak> find_peaks(const Spectrum& spec, const PeakOptions& options) {
  validate(options);
  if (spec.psd.size() != spec.frequency_hz.size())
    throw std::invalid_argument("find_peaks: psd and frequency_hz differ in length");
  const auto& psd = spec.psd;
  std::vector<std::uint32_t> candidates;  // bins of local maxima in range
  for (std::size_t k = 1; k + 1 < psd.size(); ++k) {
    if (psd[k] > psd[k - 1] && psd[k] >= psd[k + 1]) {
      const double f = spec.frequency_hz[k];
      if (f >= options.f_min_hz && f <= options.f_max_hz) candidates.push_back(static_cast<std::uint32_t>(k));
    }
  }
  // Max-heap by power (ties: lower bin first): O(candidates + chosen * log(candidates)), as a noisy
  // 200000-sample periodogram has ~30000 local maxima of which only a few are wanted.
  auto weaker = [&](std::uint32_t a, std::uint32_t b) { return psd[a] < psd[b] || (psd[a] == psd[b] && a > b); };
  std::make_heap(candidates.begin(), candidates.end(), weaker);
  std::vector<Peak> chosen;
  while (!candidates.empty() && chosen.size() < options.max_peaks) {
    std::pop_heap(candidates.begin(), candidates.end(), weaker);
    const std::size_t k = candidates.back();
    candidates.pop_back();
    const bool clear = std::all_of(chosen.begin(), chosen.end(), [&](const Peak& p) {
      const std::size_t d = p.bin > k ? p.bin - k : k - p.bin;
      return d >= options.min_separation_bins;
    });
    if (clear) chosen.push_back({spec.frequency_hz[k], psd[k], k});
  }
  return chosen;
}

void validate(const ExpectedLine& line) {
  if (!std::isfinite(line.frequency_hz) || line.frequency_hz <= 0)
    throw std::invalid_argument("expected line '" + line.name + "': frequency_hz = " +
                                std::to_string(line.frequency_hz) + " must be finite and > 0");
  if (!(line.relative_window > 0 && line.relative_window < 1))
    throw std::invalid_argument("expected line '" + line.name + "': relative_window = " +
                                std::to_string(line.relative_window) + " must be in (0, 1)");
}

std::vector<LineMatch> match_expected_lines(const Spectrum& spec, std::span<const ExpectedLine> lines) {
  if (!(spec.resolution_hz > 0))
    throw std::invalid_argument("match_expected_lines: spectrum resolution_hz must be > 0");
  constexpr double kMinHalfWidthBins = 1.0;  // an off-bin tone peaks within half a bin
  std::vector<LineMatch> out;
  out.reserve(lines.size());
  for (const ExpectedLine& line : lines) {
    validate(line);
    const double half_hz = std::max(line.relative_window * line.frequency_hz, kMinHalfWidthBins * spec.resolution_hz);
    LineMatch m{line, std::max(0.0, line.frequency_hz - half_hz), line.frequency_hz + half_hz, std::nullopt};
    PeakOptions po;
    po.max_peaks = 1;
    po.f_min_hz = m.search_lo_hz;
    po.f_max_hz = m.search_hi_hz;
    if (const auto found = find_peaks(spec, po); !found.empty()) m.peak = found.front();
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace vgdr::dsp
