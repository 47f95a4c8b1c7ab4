#include "dsp/avalanche.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dsp/bandpass.h"
#include "synthetic.h"

namespace vgdr::dsp {
namespace {
using test::kFs_hz;
using test::kN;

// Sawtooth of period T: linear rise by `height` over 0.9 T, linear drop over 0.1 T. Phase 0.5 T at
// t = 0, so the record starts and ends mid-rise and holds exactly 100 s / T complete drops.
std::vector<double> sawtooth(double period_s, double height, double noise_sd = 0.0, std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x(kN);
  for (std::size_t j = 0; j < kN; ++j) {
    const double phase = std::fmod(j / kFs_hz / period_s + 0.5, 1.0);
    x[j] = (phase < 0.9 ? phase / 0.9 : (1.0 - phase) / 0.1) * height;
    if (noise_sd > 0) x[j] += noise_sd * noise(rng);
  }
  return x;
}

TEST(Avalanches, SawtoothGivesOneEventPerPeriod) {
  const double T = 0.5, H = 2.0;
  const auto x = sawtooth(T, H);
  const AvalancheStats st = detect_avalanches(x, kFs_hz, 0.0);
  ASSERT_EQ(st.events.size(), 200u);
  EXPECT_NEAR(st.mean_interval_s, T, 1.0 / kFs_hz);
  EXPECT_LT(st.sd_interval_s, 1.0 / kFs_hz);
  EXPECT_NEAR(st.mean_amplitude, H, 0.01 * H);  // sampling of the corners
  EXPECT_NEAR(st.rate_hz, 2.0, 1e-12);
  // First drop: maximum at t = 0.9 T - 0.5 T = 0.2 s, minimum at 0.25 s.
  EXPECT_NEAR(st.events[0].onset_time_s, 0.2, 1.0 / kFs_hz);
  EXPECT_NEAR(st.events[0].end_time_s, 0.25, 1.0 / kFs_hz);
  // Threshold 0.5 SD, SD of a sawtooth of height H is H / sqrt(12).
  EXPECT_NEAR(st.threshold, 0.5 * H / std::sqrt(12.0), 1e-3 * H);
  std::size_t total = 0;
  for (auto c : st.histogram_counts) total += c;
  EXPECT_EQ(total, 200u);
  EXPECT_EQ(st.histogram_edges.size(), 21u);
}

TEST(Avalanches, HysteresisIgnoresNoiseBelowThreshold) {
  // White noise SD 0.02 (sample-to-sample differences SD 0.028) against threshold 0.29: no
  // spurious events.
  const auto x = sawtooth(0.4, 2.0, 0.02, 3);
  const AvalancheStats st = detect_avalanches(x, kFs_hz, 10.0);
  EXPECT_EQ(st.events.size(), 250u);
  EXPECT_NEAR(st.mean_interval_s, 0.4, 0.005);
  EXPECT_NEAR(st.events[0].onset_time_s, 10.0 + 0.4 * 0.4, 0.02);
}

TEST(Avalanches, SurvivesTheGdrBandPass) {
  // After the 0.1-5 Hz brick-wall filter only harmonics 1 and 2 of a 2 Hz sawtooth remain, yet
  // each period still holds one drop.
  const auto x = sawtooth(0.5, 1.0);
  FftPlanCache cache;
  const auto y = brickwall_bandpass(x, kFs_hz, 0.1, 5.0, cache);
  const AvalancheStats st = detect_avalanches(y, kFs_hz, 0.0);
  EXPECT_NEAR(static_cast<double>(st.events.size()), 200.0, 1.0);
  EXPECT_NEAR(st.mean_interval_s, 0.5, 1e-3);
}

TEST(Avalanches, RisesPolarityDetectsInvertedSignal) {
  auto x = sawtooth(1.0, 1.0);
  for (double& v : x) v = -v;
  AvalancheOptions o;
  o.polarity = AvalanchePolarity::rises;
  const AvalancheStats st = detect_avalanches(x, kFs_hz, 0.0, o);
  EXPECT_EQ(st.events.size(), 100u);
  EXPECT_GT(st.mean_amplitude, 0.99);
}

TEST(Avalanches, AbsoluteThresholdCountsOnlyDropsAboveIt) {
  // Continuous rise-and-drop cycles of 1 s whose height alternates 2, 0.5, 2, ... (phase 0.5 at
  // t = 0, so 100 complete drops lie in the record): a fixed h = 1 counts only the 50 big drops,
  // whatever the signal's SD; h = 0.25 counts all 100.
  std::vector<double> x(kN);
  for (std::size_t j = 0; j < kN; ++j) {
    const double u = j / kFs_hz + 0.5;
    const auto cycle = static_cast<long>(std::floor(u));
    const double phase = u - static_cast<double>(cycle);
    const double height = cycle % 2 == 0 ? 2.0 : 0.5;
    x[j] = (phase < 0.9 ? phase / 0.9 : (1.0 - phase) / 0.1) * height;
  }
  AvalancheOptions o;
  o.threshold_absolute = 1.0;
  const AvalancheStats st = detect_avalanches(x, kFs_hz, 0.0, o);
  EXPECT_EQ(st.threshold, 1.0);
  EXPECT_EQ(st.events.size(), 50u);
  EXPECT_NEAR(st.mean_amplitude, 2.0, 0.01);
  o.threshold_absolute = 0.25;
  EXPECT_EQ(detect_avalanches(x, kFs_hz, 0.0, o).events.size(), 100u);
}

TEST(Avalanches, ConstantSignalHasNoEventsAndBadOptionsThrow) {
  const std::vector<double> x(1000, 3.0);
  const AvalancheStats st = detect_avalanches(x, kFs_hz, 0.0);
  EXPECT_TRUE(st.events.empty());
  EXPECT_EQ(st.mean_interval_s, 0.0);
  AvalancheOptions bad;
  bad.threshold_sd_factor = 0;
  EXPECT_THROW(detect_avalanches(x, kFs_hz, 0.0, bad), std::invalid_argument);
  AvalancheOptions negative;
  negative.threshold_absolute = -1.0;
  EXPECT_THROW(detect_avalanches(x, kFs_hz, 0.0, negative), std::invalid_argument);
}

}  // namespace
}  // namespace vgdr::dsp
