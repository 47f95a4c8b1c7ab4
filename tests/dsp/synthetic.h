// Synthetic test signals for the dsp tests: tones, seeded white noise, a DC offset.
#pragma once
#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>
#include <random>
#include <span>
#include <vector>

namespace vgdr::dsp::test {

struct Tone {
  double frequency_hz;
  double amplitude;
  double phase_rad = 0.0;
};

inline constexpr double kFs_hz = 2000.0;      // the paper's sample rate
inline constexpr std::size_t kN = 200000;     // 100 s

// sum_i A_i sin(2 pi f_i t + phi_i) + dc + N(0, noise_sd^2) white noise (seeded).
inline std::vector<double> make_signal(std::span<const Tone> tones, double dc, double noise_sd,
                                       std::uint64_t seed, std::size_t n = kN, double fs = kFs_hz) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sd > 0 ? noise_sd : 1.0);
  std::vector<double> x(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double t = static_cast<double>(j) / fs;
    double v = dc;
    for (const Tone& tone : tones)
      v += tone.amplitude * std::sin(2 * std::numbers::pi * tone.frequency_hz * t + tone.phase_rad);
    if (noise_sd > 0) v += noise(rng);
    x[j] = v;
  }
  return x;
}

// Amplitude of the component at f_hz: (2/N) |sum_j x_j exp(-2 pi i f t_j)| (exact for a tone with an
// integer number of cycles in the record).
inline double tone_amplitude(std::span<const double> x, double f_hz, double fs = kFs_hz) {
  std::complex<double> acc(0.0, 0.0);
  for (std::size_t j = 0; j < x.size(); ++j)
    acc += x[j] * std::polar(1.0, -2 * std::numbers::pi * f_hz * static_cast<double>(j) / fs);
  return 2.0 * std::abs(acc) / static_cast<double>(x.size());
}

}  // namespace vgdr::dsp::test
