#include "dsp/spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dsp/statistics.h"
#include "synthetic.h"

namespace vgdr::dsp {
namespace {
using test::kFs_hz;
using test::kN;
using test::Tone;

double mean_of(const std::vector<double>& v, std::size_t from, std::size_t to) {
  double s = 0;
  for (std::size_t k = from; k < to; ++k) s += v[k];
  return s / static_cast<double>(to - from);
}
double rel_sd_of(const std::vector<double>& v, std::size_t from, std::size_t to) {
  const double m = mean_of(v, from, to);
  double s = 0;
  for (std::size_t k = from; k < to; ++k) s += (v[k] - m) * (v[k] - m);
  return std::sqrt(s / static_cast<double>(to - from)) / m;
}

// Parseval: sum(PSD) * df equals the population variance of the mean-removed signal.
class PeriodogramParseval : public ::testing::TestWithParam<std::size_t> {};
TEST_P(PeriodogramParseval, SumTimesResolutionEqualsVariance) {
  const std::size_t n = GetParam();
  const Tone tones[] = {{0.2, 1.0}, {2.0, 0.5}, {20.0, 0.3}, {180.0, 0.2}};
  const auto x = test::make_signal(tones, 7.5, 0.1, 42, n);
  FftPlanCache cache;
  const Spectrum s = periodogram(x, kFs_hz, cache);
  ASSERT_EQ(s.psd.size(), n / 2 + 1);
  EXPECT_DOUBLE_EQ(s.resolution_hz, kFs_hz / n);
  EXPECT_DOUBLE_EQ(s.frequency_hz.back(), (n / 2) * kFs_hz / n);
  double sum = 0;
  for (double p : s.psd) sum += p;
  EXPECT_NEAR(sum * s.resolution_hz, variance(x), 1e-9 * variance(x));
  EXPECT_NEAR(s.psd[0], 0.0, 1e-12);  // mean removed
}
INSTANTIATE_TEST_SUITE_P(EvenAndOddLengths, PeriodogramParseval, ::testing::Values(kN, 199999u, 1024u, 3u));

// White noise of variance s2 has one-sided PSD s2 / (fs/2). A periodogram bin is s2/(fs/2) times an
// exponential variable (relative SD 1), so the mean over ~1e5 bins has relative SE ~0.3 %: 2 % is
// > 6 standard errors.
TEST(Periodogram, WhiteNoiseLevelIsVarianceOverHalfTheSampleRate) {
  const double sd = 0.7;
  const auto x = test::make_signal({}, 0.0, sd, 1234);
  FftPlanCache cache;
  const Spectrum s = periodogram(x, kFs_hz, cache);
  const double expected = sd * sd / (kFs_hz / 2);
  EXPECT_NEAR(mean_of(s.psd, 1, s.psd.size() - 1), expected, 0.02 * expected);
  EXPECT_NEAR(rel_sd_of(s.psd, 1, s.psd.size() - 1), 1.0, 0.03);  // chi^2_2 / 2 scatter
}

// Welch with L = 4096: 96 half-overlapping Hann segments. Level as above (2 %); per-bin relative
// scatter ~ 1/sqrt(K_eff) with K_eff ~ 96/1.06 for 50 %-overlapped Hann, i.e. ~0.105 (allow 0.08-0.14).
TEST(Welch, WhiteNoiseLevelAndReducedScatter) {
  const double sd = 0.7;
  const auto x = test::make_signal({}, 3.0, sd, 99);
  FftPlanCache cache;
  WelchOptions w;
  w.segment_samples = 4096;
  const Spectrum s = welch(x, kFs_hz, w, cache);
  ASSERT_EQ(s.psd.size(), 2049u);
  EXPECT_DOUBLE_EQ(s.resolution_hz, kFs_hz / 4096);
  const double expected = sd * sd / (kFs_hz / 2);
  EXPECT_NEAR(mean_of(s.psd, 1, s.psd.size() - 1), expected, 0.02 * expected);
  const double scatter = rel_sd_of(s.psd, 1, s.psd.size() - 1);
  EXPECT_GT(scatter, 0.08);
  EXPECT_LT(scatter, 0.14);
}

// A tone of amplitude A in Welch with a Hann window: the peak bin holds A^2/2 / ENBW_Hz where
// ENBW = 1.5 fs / L when the tone sits on a bin.
TEST(Welch, OnBinToneHasHannPeakLevel) {
  const Tone tones[] = {{125.0, 2.0}};  // bin 256 of L = 4096 at 2000 Hz
  const auto x = test::make_signal(tones, 0.0, 0.0, 1);
  FftPlanCache cache;
  const Spectrum s = welch(x, kFs_hz, WelchOptions{4096}, cache);
  const double enbw = 1.5 * kFs_hz / 4096;
  EXPECT_NEAR(s.psd[256], 2.0 * 2.0 / 2 / enbw, 1e-9 * s.psd[256]);
}

TEST(FindPeaks, Finds20And180HzPeaksWithinOneBin) {
  const Tone tones[] = {{0.2, 1.0}, {2.0, 0.5}, {20.003, 0.3}, {180.0, 0.2}};  // 20.003: off-bin
  const auto x = test::make_signal(tones, 10.0, 0.1, 7);
  FftPlanCache cache;
  const Spectrum s = periodogram(x, kFs_hz, cache);
  PeakOptions p;
  p.max_peaks = 2;
  p.f_min_hz = 10.0;
  p.f_max_hz = 1000.0;
  const auto peaks = find_peaks(s, p);
  ASSERT_EQ(peaks.size(), 2u);
  EXPECT_NEAR(peaks[0].frequency_hz, 20.003, s.resolution_hz);  // stronger first
  EXPECT_NEAR(peaks[1].frequency_hz, 180.0, s.resolution_hz);
  EXPECT_DOUBLE_EQ(peaks[1].power, s.psd[peaks[1].bin]);

  PeakOptions all;
  all.max_peaks = 4;
  const auto four = find_peaks(s, all);
  ASSERT_EQ(four.size(), 4u);
  EXPECT_NEAR(four[0].frequency_hz, 0.2, s.resolution_hz);
  EXPECT_NEAR(four[1].frequency_hz, 2.0, s.resolution_hz);
}

TEST(FindPeaks, MinimumSeparationSuppressesShoulders) {
  Spectrum s;
  s.resolution_hz = 1.0;
  s.psd = {0, 1, 5, 1, 4, 1, 0, 3, 0, 0};
  for (std::size_t k = 0; k < s.psd.size(); ++k) s.frequency_hz.push_back(static_cast<double>(k));
  PeakOptions p;
  p.min_separation_bins = 3;
  const auto peaks = find_peaks(s, p);
  ASSERT_EQ(peaks.size(), 2u);  // bin 4 is within 3 bins of bin 2
  EXPECT_EQ(peaks[0].bin, 2u);
  EXPECT_EQ(peaks[1].bin, 7u);
  p.min_separation_bins = 1;
  EXPECT_EQ(find_peaks(s, p).size(), 3u);
  p.f_min_hz = 5;
  EXPECT_EQ(find_peaks(s, p).size(), 1u);
}

// A 20 s record like the paper-scale load cell: white noise through a resonator at 20 Hz (a broad
// frame-mode hump, Q ~ 3), a weak 180 Hz vibration line and a 1/3 Hz wobble. The 180 Hz line is weaker
// than dozens of noise maxima on the hump, so a power ranking misses it; a window search finds it.
TEST(MatchExpectedLines, FindsANarrowLineThatAPowerRankingMisses) {
  constexpr std::size_t n = 40000;  // 20 s at 2000 Hz
  const Tone tones[] = {{180.0, 0.02}, {1.0 / 3.0, 0.5}};
  const auto excitation = test::make_signal({}, 0.0, 1.0, 11, n);
  const auto lines_only = test::make_signal(tones, 0.0, 0.0, 0, n);
  const double r = 0.985, w = 2 * std::numbers::pi * 20.0 / kFs_hz;
  std::vector<double> x(n, 0.0);
  for (std::size_t j = 2; j < n; ++j) x[j] = 2 * r * std::cos(w) * x[j - 1] - r * r * x[j - 2] + excitation[j];
  for (std::size_t j = 0; j < n; ++j) x[j] = 0.01 * x[j] + lines_only[j];
  FftPlanCache cache;
  const Spectrum s = periodogram(x, kFs_hz, cache);

  PeakOptions above_band;
  above_band.max_peaks = 20;
  above_band.f_min_hz = 5.0;
  for (const Peak& p : find_peaks(s, above_band)) EXPECT_LT(p.frequency_hz, 60.0) << "the hump holds the top 20";

  const ExpectedLine expected[] = {{"frame mode", 20.0, 0.25}, {"vibration", 180.0, 0.02},
                                   {"wobble", 1.0 / 3.0, 0.1}, {"beyond Nyquist", 1500.0, 0.1}};
  const auto m = match_expected_lines(s, expected);
  ASSERT_EQ(m.size(), 4u);
  ASSERT_TRUE(m[0].peak.has_value());
  EXPECT_NEAR(m[0].peak->frequency_hz, 20.0, 5.0);  // the hump's highest bin, within the 25 % window
  EXPECT_DOUBLE_EQ(m[0].search_lo_hz, 15.0);
  EXPECT_DOUBLE_EQ(m[0].search_hi_hz, 25.0);
  ASSERT_TRUE(m[1].peak.has_value());
  EXPECT_NEAR(m[1].peak->frequency_hz, 180.0, s.resolution_hz / 2);
  ASSERT_TRUE(m[2].peak.has_value());
  EXPECT_NEAR(m[2].peak->frequency_hz, 1.0 / 3.0, s.resolution_hz);
  // The wobble window (+-0.033 Hz) is narrower than a bin (0.05 Hz): it is widened to +-1 bin.
  EXPECT_NEAR(m[2].search_hi_hz - m[2].search_lo_hz, 2 * s.resolution_hz, 1e-12);
  EXPECT_EQ(m[3].line.name, "beyond Nyquist");
  EXPECT_FALSE(m[3].peak.has_value());  // no bin in 1350-1650 Hz: not found, not invented
}

TEST(SpectrumErrors, RejectBadInput) {
  FftPlanCache cache;
  const std::vector<double> one = {1.0};
  EXPECT_THROW(periodogram(one, kFs_hz, cache), std::invalid_argument);
  const std::vector<double> two = {1.0, 2.0};
  EXPECT_THROW(periodogram(two, 0.0, cache), std::invalid_argument);
  EXPECT_THROW(welch(two, kFs_hz, WelchOptions{1}, cache), std::invalid_argument);
  Spectrum s;
  PeakOptions p;
  p.f_min_hz = 5;
  p.f_max_hz = 1;
  EXPECT_THROW(find_peaks(s, p), std::invalid_argument);
  const Spectrum bins = periodogram(std::vector<double>{1.0, 2.0, 0.5, 3.0}, kFs_hz, cache);
  for (const ExpectedLine& bad : {ExpectedLine{"zero", 0.0, 0.1}, ExpectedLine{"nan", std::nan(""), 0.1},
                                 ExpectedLine{"window 0", 20.0, 0.0}, ExpectedLine{"window 1", 20.0, 1.0}}) {
    const ExpectedLine one[] = {bad};
    EXPECT_THROW(match_expected_lines(bins, one), std::invalid_argument) << bad.name;
  }
  EXPECT_THROW(match_expected_lines(s, std::span<const ExpectedLine>{}), std::invalid_argument);  // no resolution
}

}  // namespace
}  // namespace vgdr::dsp
