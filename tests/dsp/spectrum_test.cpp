#include "dsp/spectrum.h"

#include <gtest/gtest.h>

#include <cmath>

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
}

}  // namespace
}  // namespace vgdr::dsp
