// The empty-cylinder signature of the paper (Fig. 5c): peaks near the drum-locked wobble
// frequency (2x rotation), near the ~20 Hz frame mode and near 180 Hz, and almost nothing in
// 1-5 Hz. Computed on the rig-only output with a plain DFT (no vgdr_dsp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <vector>

#include "rig/laws.h"
#include "rig/rig_model.h"

namespace vgdr::rig {
namespace {

constexpr double kPi = std::numbers::pi;

// Goertzel-style single-frequency DFT amplitude 2 |X(f)| / N of a real record.
double amplitude_at(const std::vector<double>& x, double fs, double f) {
  const double w = 2.0 * kPi * f / fs;
  const double coeff = 2.0 * std::cos(w);
  double s1 = 0.0;
  double s2 = 0.0;
  for (double v : x) {
    const double s0 = v + coeff * s1 - s2;
    s2 = s1;
    s1 = s0;
  }
  const double re = s1 - s2 * std::cos(w);
  const double im = s2 * std::sin(w);
  return 2.0 * std::hypot(re, im) / static_cast<double>(x.size());
}

TEST(EmptyCylinder, SpectrumShowsWobbleModeAndVibrationPeaksOnly) {
  const RigParams p;  // defaults: imperfection, 180 Hz base vibration, floor noise, ADC noise
  const double rpm = 15.0;
  const double duration = 20.0;
  const std::vector<RigSample> s = run_rig(p, rpm, duration, 2024);
  ASSERT_EQ(s.size(), 40000u);
  const double fs = p.adc.sample_rate_hz;
  std::vector<double> x;
  double mean = 0.0;
  for (const RigSample& r : s) mean += r.load_adc_N;
  mean /= static_cast<double>(s.size());
  for (const RigSample& r : s) x.push_back(r.load_adc_N - mean);
  const double df = 1.0 / duration;

  auto band_rms = [&](double f0, double f1) {
    double acc = 0.0;
    int n = 0;
    for (double f = f0; f <= f1 + 1e-9; f += df) {
      const double a = amplitude_at(x, fs, f);
      acc += a * a;
      ++n;
    }
    return std::sqrt(acc / n);
  };
  auto band_peak = [&](double f0, double f1, double* where) {
    double best = 0.0;
    for (double f = f0; f <= f1 + 1e-9; f += df) {
      const double a = amplitude_at(x, fs, f);
      if (a > best) {
        best = a;
        *where = f;
      }
    }
    return best;
  };

  const double wobble_hz = wobble_frequency_hz(p.imperfection, rpm);  // 0.5 Hz
  double f_wobble = 0.0, f_mode = 0.0, f_vib = 0.0;
  const double a_wobble = band_peak(0.1, 0.9, &f_wobble);
  const double a_mode = band_peak(15.0, 25.0, &f_mode);
  const double a_vib = band_peak(170.0, 190.0, &f_vib);
  const double floor_1_5 = band_rms(1.0, 5.0);
  const double a_mode_band = band_rms(19.0, 21.0);
  std::printf("wobble %.3g N at %.2f Hz, mode %.3g N at %.2f Hz (rms 19-21 Hz %.3g), "
              "vibration %.3g N at %.2f Hz, 1-5 Hz rms %.3g N\n",
              a_wobble, f_wobble, a_mode, f_mode, a_mode_band, a_vib, f_vib, floor_1_5);

  EXPECT_NEAR(f_wobble, wobble_hz, 1.5 * df);
  EXPECT_NEAR(f_mode, 20.0, 1.0);
  EXPECT_NEAR(f_vib, 180.0, 1.5 * df);
  // Imperfection amplitude: m_u r_u |g e_x + w_u^2 (d x e)_y| / L with w_u = 2 phi' and d the
  // drum centre from the pivot -> m_u r_u sqrt((g + w_u^2 d_z)^2 + (w_u^2 d_x)^2) / L.
  const double L = p.load_cell.contact_position_m.x() - p.frame.pivot_position_m.x();
  const double wu = 2 * kPi * wobble_hz;
  const Eigen::Vector2d d = -p.frame.pivot_position_m;
  const double expected = p.imperfection.unbalance_kg_m *
                          std::hypot(p.gravity_m_s2 + wu * wu * d.y(), wu * wu * d.x()) / L;
  EXPECT_NEAR(a_wobble, expected, 0.03 * expected);
  // Peaks stand far above the 1-5 Hz band, which holds (almost) nothing.
  EXPECT_GT(a_wobble, 100.0 * floor_1_5);
  EXPECT_GT(a_mode_band, 5.0 * floor_1_5);
  EXPECT_GT(a_vib, 10.0 * floor_1_5);
}

}  // namespace
}  // namespace vgdr::rig
