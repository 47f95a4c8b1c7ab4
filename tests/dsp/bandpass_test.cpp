#include "dsp/bandpass.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dsp/normalize.h"
#include "dsp/statistics.h"
#include "synthetic.h"

namespace vgdr::dsp {
namespace {
using test::kFs_hz;
using test::kN;
using test::Tone;
using ::testing::HasSubstr;

// The paper's test situation: avalanche-band tones at 0.2 and 2 Hz, the load-cell resonance near
// 20 Hz, vibration at 180 Hz, white noise and a large dead-weight offset.
constexpr Tone kTones[] = {{0.2, 1.0, 0.3}, {2.0, 0.5, 1.1}, {20.0, 0.3, 0.0}, {180.0, 0.2, 2.0}};
constexpr double kNoiseSd = 0.05;
constexpr double kDc = 25.0;

std::vector<double> paper_signal() { return test::make_signal(kTones, kDc, kNoiseSd, 2006); }

TEST(BrickwallBins, EdgeBinsAreKept) {
  // 200000 samples at 2000 Hz: 0.01 Hz bins, 0.1 Hz = bin 10, 5 Hz = bin 500 exactly.
  const BinRange r = brickwall_bins(kN, kFs_hz, 0.1, 5.0);
  EXPECT_EQ(r.first, 10u);
  EXPECT_EQ(r.last, 500u);
  EXPECT_EQ(r.count(), 491u);
  const BinRange between = brickwall_bins(kN, kFs_hz, 0.105, 4.995);
  EXPECT_EQ(between.first, 11u);
  EXPECT_EQ(between.last, 499u);
  const BinRange top = brickwall_bins(kN, kFs_hz, 900.0, 5000.0);  // clipped at Nyquist
  EXPECT_EQ(top.last, kN / 2);
}

TEST(BrickwallBins, EmptyBandAndBadEdgesAreRejected) {
  try {
    brickwall_bins(1000, 2000.0, 0.1, 0.5);  // 2 Hz bins: nothing in [0.1, 0.5]
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("contains no FFT bin"));
    EXPECT_THAT(e.what(), HasSubstr("bin spacing 2 Hz"));
  }
  EXPECT_THROW(brickwall_bins(kN, kFs_hz, 5.0, 0.1), std::invalid_argument);
  EXPECT_THROW(brickwall_bins(kN, kFs_hz, -1.0, 0.1), std::invalid_argument);
}

// In-band tones keep their amplitude (0.5 %), out-of-band tones lose > 60 dB, and the filtered SD
// equals the analytic sqrt(sum A^2/2 + in-band noise variance), the noise part being
// sigma^2 * 2 * (kept bins) / N in expectation.
TEST(BrickwallBandpass, KeepsBandRemovesRestAndHasAnalyticSd) {
  const auto x = paper_signal();
  FftPlanCache cache;
  const auto y = brickwall_bandpass(x, kFs_hz, 0.1, 5.0, cache);
  ASSERT_EQ(y.size(), x.size());
  for (const Tone& t : kTones) {
    const double a = test::tone_amplitude(y, t.frequency_hz);
    if (t.frequency_hz <= 5.0) {
      EXPECT_NEAR(a, t.amplitude, 0.005 * t.amplitude) << t.frequency_hz << " Hz";
    } else {
      EXPECT_LT(20 * std::log10(a / t.amplitude), -60.0) << t.frequency_hz << " Hz";
    }
  }
  const double noise_var = kNoiseSd * kNoiseSd * 2.0 * 491 / kN;
  const double expected_sd = std::sqrt(1.0 * 1.0 / 2 + 0.5 * 0.5 / 2 + noise_var);
  // Tolerance: the realised noise in the 491 kept bins and its cross term with the tones,
  // ~2 sigma / (A sqrt(N)) ~ 2e-4 relative; 5e-4 allows 2.5x that.
  EXPECT_NEAR(standard_deviation(y), expected_sd, 5e-4 * expected_sd);
  EXPECT_NEAR(mean(y), 0.0, 1e-12);  // DC bin removed
}

TEST(BrickwallBandpass, PlansAreReusedAcrossCalls) {
  const auto x = paper_signal();
  FftPlanCache cache;
  for (int i = 0; i < 3; ++i) brickwall_bandpass(x, kFs_hz, 0.1, 5.0, cache);
  EXPECT_EQ(cache.plans_created(), 1u);
}

// Digital design == analog Butterworth band-pass at the pre-warped frequency:
// |H|^2 = 1 / (1 + ((W^2 - W0^2) / (W B))^(2n)), W = 2 fs tan(pi f / fs).
class ButterworthDesign : public ::testing::TestWithParam<int> {};
TEST_P(ButterworthDesign, MagnitudeMatchesAnalyticPrototype) {
  const int order = GetParam();
  const double lo = 0.1, hi = 5.0;
  const auto sos = design_butterworth_bandpass(order, lo, hi, kFs_hz);
  ASSERT_EQ(sos.size(), static_cast<std::size_t>(order));
  auto warp = [](double f) { return 2 * kFs_hz * std::tan(std::numbers::pi * f / kFs_hz); };
  const double w0sq = warp(lo) * warp(hi), bw = warp(hi) - warp(lo);
  for (double f : {0.01, 0.05, 0.1, 0.2, 0.7, 2.0, 5.0, 8.0, 20.0, 180.0, 900.0}) {
    const double w = warp(f);
    const double expected = 1.0 / (1.0 + std::pow((w * w - w0sq) / (w * bw), 2 * order));
    const double got = std::norm(frequency_response(sos, f, kFs_hz));
    EXPECT_NEAR(got, expected, 1e-8 + 1e-7 * expected) << "order " << order << ", f " << f;
  }
  // -3 dB exactly at the band edges.
  EXPECT_NEAR(std::norm(frequency_response(sos, lo, kFs_hz)), 0.5, 1e-7);
  EXPECT_NEAR(std::norm(frequency_response(sos, hi, kFs_hz)), 0.5, 1e-7);
}
INSTANTIATE_TEST_SUITE_P(Orders, ButterworthDesign, ::testing::Values(1, 2, 3, 4, 6, 8));

TEST(ButterworthDesign, RejectsBadParametersByName) {
  try {
    design_butterworth_bandpass(0, 0.1, 5, kFs_hz);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("butterworth.order = 0"));
  }
  try {
    design_butterworth_bandpass(4, 0.1, 1000, kFs_hz);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("Nyquist"));
  }
  EXPECT_THROW(design_butterworth_bandpass(4, 0.0, 5, kFs_hz), std::invalid_argument);
}

TEST(SosFilter, ImpulseResponseOfOneSectionIsItsDifferenceEquation) {
  const SecondOrderSection s{0.5, 0.2, -0.1, -0.3, 0.2};
  const std::vector<double> x = {1, 0, 0, 0};
  const auto y = sos_filter(std::span<const SecondOrderSection>(&s, 1), x);
  // y0 = b0; y1 = b1 - a1 y0; y2 = b2 - a1 y1 - a2 y0; y3 = -a1 y2 - a2 y1
  const double y0 = 0.5, y1 = 0.2 + 0.3 * y0, y2 = -0.1 + 0.3 * y1 - 0.2 * y0, y3 = 0.3 * y2 - 0.2 * y1;
  EXPECT_NEAR(y[0], y0, 1e-15);
  EXPECT_NEAR(y[1], y1, 1e-15);
  EXPECT_NEAR(y[2], y2, 1e-15);
  EXPECT_NEAR(y[3], y3, 1e-15);
}

// Zero phase: each tone comes out scaled by |H(f)|^2 and NOT shifted (compare the filtered signal
// with the analytically scaled tones sample by sample, in the interior 35-65 s where edge
// transients, decaying with tau = 1/(2 pi 0.1 Hz sin(pi/8)) = 4.2 s, are below 1e-4).
TEST(ButterworthBandpass, ZeroPhaseWithSquaredMagnitude) {
  const Tone tones[] = {{0.7, 1.0, 0.4}, {3.0, 0.5, 1.0}, {20.0, 0.3, 0.0}};
  const auto x = test::make_signal(tones, kDc, 0.0, 1);
  ButterworthOptions opt;
  const auto y = butterworth_bandpass(x, kFs_hz, 0.1, 5.0, opt);
  const auto sos = design_butterworth_bandpass(opt.order, 0.1, 5.0, kFs_hz);
  std::vector<Tone> expected_tones;
  for (const Tone& t : tones)
    expected_tones.push_back({t.frequency_hz, t.amplitude * std::norm(frequency_response(sos, t.frequency_hz, kFs_hz)),
                              t.phase_rad});
  const auto expected = test::make_signal(expected_tones, 0.0, 0.0, 1);
  double max_err_interior = 0.0;
  for (std::size_t j = 70000; j < 130000; ++j) max_err_interior = std::max(max_err_interior, std::abs(y[j] - expected[j]));
  EXPECT_LT(max_err_interior, 1e-4);  // of a 1.0 amplitude: phase error < 1e-4 rad
}

// Edge handling: with steady-state initial conditions the DC offset (25x the largest tone) causes
// no transient; the edge error stays below the largest tone amplitude (1.0), whereas filtering from
// rest leaves a transient of the order of the offset. Odd-reflection padding also keeps it bounded.
TEST(ButterworthBandpass, EdgesCarryNoDcTransient) {
  const Tone tones[] = {{0.7, 1.0, 0.4}, {3.0, 0.5, 1.0}};
  const auto x = test::make_signal(tones, kDc, 0.0, 1);
  const auto sos = design_butterworth_bandpass(4, 0.1, 5.0, kFs_hz);
  std::vector<Tone> expected_tones;
  for (const Tone& t : tones)
    expected_tones.push_back({t.frequency_hz, t.amplitude * std::norm(frequency_response(sos, t.frequency_hz, kFs_hz)),
                              t.phase_rad});
  const auto expected = test::make_signal(expected_tones, 0.0, 0.0, 1);
  auto max_err = [&](const std::vector<double>& y) {
    double m = 0;
    for (std::size_t j = 0; j < y.size(); ++j) m = std::max(m, std::abs(y[j] - expected[j]));
    return m;
  };
  EXPECT_LT(max_err(filtfilt(sos, x, 0)), 1.0);
  EXPECT_LT(max_err(filtfilt(sos, x, 60000)), 1.0);
  auto from_rest = sos_filter(sos, x);
  std::reverse(from_rest.begin(), from_rest.end());
  from_rest = sos_filter(sos, from_rest);
  std::reverse(from_rest.begin(), from_rest.end());
  EXPECT_GT(max_err(from_rest), 5.0);
}

// Brick-wall vs Butterworth on the paper signal. They differ where the Butterworth is not an ideal
// band-pass: (1) the transition bands: the 0.2 Hz tone sits in the low transition band of an
// order-4 filter, |H|^2 = 0.9976 there (power |H|^4), -0.2 % on the SD, plus transition-band noise
// (~1e-5); (2) the record edges: Butterworth transients over the first/last few tau = 4.2 s, about
// -1 % on a 100 s record. Tolerance 2 %. Away from the edges (20-80 s) the Butterworth SD matches
// the analytic sqrt(sum A^2/2 |H(f)|^4) to 1e-3.
TEST(ButterworthBandpass, AgreesWithBrickwallOnInBandSd) {
  const auto x = paper_signal();
  FftPlanCache cache;
  const double sd_fft = standard_deviation(brickwall_bandpass(x, kFs_hz, 0.1, 5.0, cache));
  const auto y = butterworth_bandpass(x, kFs_hz, 0.1, 5.0, {});
  EXPECT_NEAR(standard_deviation(y), sd_fft, 0.02 * sd_fft);
  const auto sos = design_butterworth_bandpass(4, 0.1, 5.0, kFs_hz);
  double var = 0;
  for (const Tone& t : kTones)
    var += t.amplitude * t.amplitude / 2 * std::pow(std::norm(frequency_response(sos, t.frequency_hz, kFs_hz)), 2);
  const std::span<const double> interior(y.data() + 40000, 120000);
  EXPECT_NEAR(standard_deviation(interior), std::sqrt(var), 1e-3 * std::sqrt(var));
}

TEST(Filtfilt, PaddingIsClippedForShortSignals) {
  const auto sos = design_butterworth_bandpass(2, 10, 100, kFs_hz);
  const std::vector<double> x = {1, 2, 3, 2, 1};
  const auto y = filtfilt(sos, x, 1000);
  EXPECT_EQ(y.size(), x.size());
  for (double v : y) EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(filtfilt(sos, std::vector<double>{}, 10).empty());
}

}  // namespace
}  // namespace vgdr::dsp
