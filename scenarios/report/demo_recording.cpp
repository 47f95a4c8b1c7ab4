#include "scenarios/report/demo_recording.h"

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "scenarios/schema/schema.h"

namespace vgdr::scenarios {

namespace {
void require_positive(double v, const char* name) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string(name) + " = " + format_number(v) + " must be > 0 and finite");
  }
}
}  // namespace

DemoRecording make_demo_recording(const DemoRecordingParams& p) {
  require_positive(p.sample_rate_hz, "sample_rate_hz");
  require_positive(p.duration_s, "duration_s");
  require_positive(p.speed_rpm, "speed_rpm");
  require_positive(p.avalanche_mean_interval_s, "avalanche_mean_interval_s");
  require_positive(p.mode_frequency_hz, "mode_frequency_hz");
  require_positive(p.mode_damping_ratio, "mode_damping_ratio");
  if (p.mode_frequency_hz >= p.sample_rate_hz / 4.0) {
    throw std::invalid_argument("mode_frequency_hz must be below sample_rate_hz / 4");
  }
  const auto n = static_cast<std::size_t>(std::llround(p.duration_s * p.sample_rate_hz));
  const double dt = 1.0 / p.sample_rate_hz;
  std::mt19937_64 rng(p.seed);
  std::gamma_distribution<double> interval(4.0, p.avalanche_mean_interval_s / 4.0);
  std::exponential_distribution<double> drop(1.0 / std::max(p.avalanche_mean_drop_N, 1e-300));
  std::normal_distribution<double> noise(0.0, 1.0);

  DemoRecording rec;
  rec.time_s.resize(n);
  rec.load_N.resize(n);
  rec.avalanche_load_N.resize(n);

  // Sawtooth: between avalanches the bed's centre of mass is carried up the drum wall (load rises
  // linearly by the size of the next drop), then falls at the avalanche.
  double t_last = 0.0, t_next = interval(rng), size = drop(rng);
  // Mode: y'' + 2 zeta w y' + w^2 y = w^2 u, integrated with 8 semi-implicit substeps per sample.
  const double w = 2.0 * std::numbers::pi * p.mode_frequency_hz;
  const int sub = 8;
  const double h = dt / sub;
  double y = 0.0, v = 0.0;
  const double w_drum = p.speed_rpm * 2.0 * std::numbers::pi / 60.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    while (t >= t_next) {
      t_last = t_next;
      t_next = t_last + interval(rng);
      size = drop(rng);
    }
    const double u = size * (t - t_last) / (t_next - t_last) - 0.5 * p.avalanche_mean_drop_N;
    rec.avalanche_load_N[i] = u;
    for (int k = 0; k < sub; ++k) {
      v += h * (w * w * (u - y) - 2.0 * p.mode_damping_ratio * w * v);
      y += h * v;
    }
    rec.time_s[i] = t;
    rec.load_N[i] = p.dead_load_N + y +
                    p.wobble_amplitude_N * std::sin(p.wobble_harmonic * w_drum * t) +
                    p.vibration_amplitude_N * std::sin(2.0 * std::numbers::pi * p.vibration_frequency_hz * t) +
                    p.noise_sd_N * noise(rng);
  }
  return rec;
}

}  // namespace vgdr::scenarios
