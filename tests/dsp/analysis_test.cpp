#include "dsp/analysis.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "synthetic.h"

namespace vgdr::dsp {
namespace {
using test::kFs_hz;
using test::kN;
using test::Tone;
using ::testing::AllOf;
using ::testing::Contains;
using ::testing::HasSubstr;

constexpr Tone kTones[] = {{0.2, 1.0, 0.3}, {2.0, 0.5, 1.1}, {20.0, 0.3, 0.0}, {180.0, 0.2, 2.0}};
constexpr double kDeadWeight_N = 40.0;  // drum + frame share on the load cell
constexpr double kBedWeight_N = 25.0;

Recording paper_recording(std::size_t n = kN) {
  Recording r;
  r.sample_rate_hz = kFs_hz;
  r.load = test::make_signal(kTones, kDeadWeight_N + kBedWeight_N, 0.05, 11, n);
  r.speed_rpm = 15;
  r.source = "synthetic";
  return r;
}

bool any_warning_has(const AnalysisResult& r, const std::string& part) {
  for (const auto& w : r.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

TEST(Analyze, EndToEndOnThePaperSignal) {
  AnalysisOptions o;
  o.bed_weight_N = kBedWeight_N;
  o.n_peaks = 4;
  FftPlanCache cache;
  const AnalysisResult r = analyze(paper_recording(), o, cache);
  EXPECT_EQ(r.n_samples, kN);
  EXPECT_DOUBLE_EQ(r.duration_s, 100.0);
  EXPECT_EQ(r.signal_unit, "N");
  EXPECT_DOUBLE_EQ(r.band_lo_hz, 0.1);
  EXPECT_DOUBLE_EQ(r.band_hi_hz, 5.0);
  EXPECT_NEAR(r.raw_mean, 65.0, 1e-3);
  const double sd = std::sqrt(0.5 + 0.125);
  EXPECT_NEAR(r.sd, sd, 5e-4 * sd);
  EXPECT_NEAR(r.variance, r.sd * r.sd, 1e-15);
  EXPECT_NEAR(r.mean, 0.0, 1e-12);
  EXPECT_EQ(r.rsd_reference, RsdReference::bed_weight);
  EXPECT_DOUBLE_EQ(r.rsd_reference_value, kBedWeight_N);
  EXPECT_NEAR(r.rsd_percent, 100.0 * r.sd / kBedWeight_N, 1e-12);
  ASSERT_EQ(r.filtered.size(), kN);
  EXPECT_EQ(r.spectrum.psd.size(), kN / 2 + 1);
  ASSERT_EQ(r.peaks.size(), 4u);
  EXPECT_NEAR(r.peaks[0].frequency_hz, 0.2, 0.01);
  EXPECT_NEAR(r.peaks[2].frequency_hz, 20.0, 0.01);
  EXPECT_NEAR(r.peaks[3].frequency_hz, 180.0, 0.01);
  ASSERT_GE(r.peaks_in_band.size(), 2u);
  EXPECT_NEAR(r.peaks_in_band[1].frequency_hz, 2.0, 0.01);
  for (const Peak& p : r.peaks_in_band) {
    EXPECT_GE(p.frequency_hz, 0.1);
    EXPECT_LE(p.frequency_hz, 5.0);
  }
  EXPECT_GT(r.avalanches.events.size(), 0u);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  EXPECT_EQ(cache.plans_created(), 1u);  // one length, one plan, used twice
}

TEST(Analyze, RsdIsIndependentOfDensityAndDeadWeight) {
  AnalysisOptions o;
  o.bed_weight_N = kBedWeight_N;
  const AnalysisResult plain = analyze(paper_recording(), o);
  o.density_kg_m3 = 450.0;
  Recording heavier = paper_recording();
  for (double& v : heavier.load) v += 100.0;  // more counterweight
  const AnalysisResult vol = analyze(heavier, o);
  EXPECT_EQ(vol.signal_unit, "m3");
  EXPECT_NEAR(vol.sd, plain.sd / (450.0 * kStandardGravity_m_s2), 1e-9 * vol.sd);
  EXPECT_NEAR(vol.rsd_percent, plain.rsd_percent, 1e-9 * plain.rsd_percent);
}

// The RSD's record-length standard error (batch means over 10 s blocks of the 0.1 Hz band edge).
// Band-limited white noise of bandwidth B over T seconds has about 2 B T independent samples, so its
// SD has relative SE 1 / (2 sqrt(B T)); tones with whole periods in every block add no sampling error.
TEST(Analyze, RsdStandardErrorFromBatchMeans) {
  AnalysisOptions o;
  o.bed_weight_N = kBedWeight_N;
  const AnalysisResult tones = analyze(paper_recording(), o);
  EXPECT_EQ(tones.rsd_se_blocks, 10u);
  ASSERT_TRUE(tones.rsd_se_percent.has_value());
  EXPECT_LT(*tones.rsd_se_percent, 1e-3 * tones.rsd_percent);
  ASSERT_EQ(tones.rsd_block_percent.size(), 10u);  // stationary: every block has the record's RSD
  for (const double b : tones.rsd_block_percent) EXPECT_NEAR(b, tones.rsd_percent, 1e-3 * tones.rsd_percent);

  Recording noise;
  noise.sample_rate_hz = kFs_hz;
  noise.load = test::make_signal({}, kDeadWeight_N + kBedWeight_N, 1.0, 5);  // 100 s of white noise
  const AnalysisResult r = analyze(noise, o);
  ASSERT_TRUE(r.rsd_se_percent.has_value());
  const double bandwidth_hz = o.band_hi_hz - o.band_lo_hz;
  const double expected = r.rsd_percent / (2.0 * std::sqrt(bandwidth_hz * r.duration_s));
  EXPECT_NEAR(*r.rsd_se_percent / expected, 1.0, 0.5);  // 10 blocks: the estimate itself is +-25 %

  // 15 s hold one 10 s block: no estimate.
  const AnalysisResult short_record = analyze(paper_recording(30000), o);
  EXPECT_FALSE(short_record.rsd_se_percent.has_value());
  EXPECT_EQ(short_record.rsd_se_blocks, 0u);
  EXPECT_TRUE(short_record.rsd_block_percent.empty());
}

// A start-up transient: 30 s of white noise whose first 10 s are 4x louder. The per-block RSDs show
// it in record order (the whole-record RSD and its SE only say that the blocks disagree).
TEST(Analyze, BlockRsdsShowAStartUpTransient) {
  AnalysisOptions o;
  o.bed_weight_N = kBedWeight_N;
  Recording rec;
  rec.sample_rate_hz = kFs_hz;
  rec.load = test::make_signal({}, 0.0, 1.0, 9, 60000);
  for (std::size_t j = 0; j < 20000; ++j) rec.load[j] *= 4.0;
  for (double& v : rec.load) v += kDeadWeight_N + kBedWeight_N;
  const AnalysisResult r = analyze(rec, o);
  ASSERT_EQ(r.rsd_block_percent.size(), 3u);
  EXPECT_NEAR(r.rsd_block_percent[0] / r.rsd_block_percent[1], 4.0, 0.4);
  // The brick-wall filter is circular: the loud start leaks into the record's end through its long
  // (1 / 0.1 Hz) impulse response, so the last block reads about 1.3x the middle one, not 1.
  EXPECT_LT(r.rsd_block_percent[2], 0.4 * r.rsd_block_percent[0]);
  ASSERT_TRUE(r.rsd_se_percent.has_value());
  EXPECT_GT(*r.rsd_se_percent, 0.3 * r.rsd_percent);
}

TEST(Analyze, FallsBackToRawMeanWithAWarning) {
  const AnalysisResult r = analyze(paper_recording(), {});
  EXPECT_EQ(r.rsd_reference, RsdReference::raw_mean);
  EXPECT_NEAR(r.rsd_reference_value, 65.0, 1e-3);
  EXPECT_NEAR(r.rsd_percent, 100 * r.sd / r.raw_mean, 1e-12);
  EXPECT_TRUE(any_warning_has(r, "no bed weight given"));
}

TEST(Analyze, ButterworthAgreesWithBrickwall) {
  AnalysisOptions o;
  o.bed_weight_N = kBedWeight_N;
  const AnalysisResult fft = analyze(paper_recording(), o);
  o.filter = FilterKind::butterworth;
  const AnalysisResult bw = analyze(paper_recording(), o);
  EXPECT_EQ(bw.filter, FilterKind::butterworth);
  EXPECT_NEAR(bw.sd, fft.sd, 0.02 * fft.sd);  // see bandpass_test: transition bands and edges
}

TEST(Analyze, WarnsAboutShortRecordBandAboveNyquistAndClipping) {
  Recording r = paper_recording(40000);  // 20 s < 10 periods of 0.1 Hz
  for (std::size_t i = 1000; i < 1100; ++i) r.load[i] = 70.0;  // saturated run at the maximum
  AnalysisOptions o;
  o.bed_weight_N = kBedWeight_N;
  o.band_hi_hz = 1500.0;
  const AnalysisResult a = analyze(r, o);
  EXPECT_DOUBLE_EQ(a.band_hi_hz, 1000.0);
  EXPECT_TRUE(any_warning_has(a, "shorter than 10 periods"));
  EXPECT_TRUE(any_warning_has(a, "above the Nyquist frequency 1000 Hz; band clipped"));
  EXPECT_TRUE(any_warning_has(a, "possible saturation/clipping: 1 run(s)"));
  EXPECT_TRUE(any_warning_has(a, "at the maximum 70 (longest 100 samples at t = 0.5 s)"));
  o.filter = FilterKind::butterworth;
  EXPECT_THAT([&] { analyze(r, o); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("band_hi_hz = 1500")));
}

TEST(Analyze, ARecordOfExactlyOnePeriodPassesWhateverTheRateRoundingOfItsTimeColumn) {
  // 20,000 samples at 2 kHz are 10 s, one period of 0.1 Hz; a rate read back 1 ulp high makes the
  // duration 9.999999999999998 s, which must not count as shorter than the period.
  Recording r = paper_recording(20000);
  r.sample_rate_hz = std::nextafter(2000.0, 3000.0);
  ASSERT_LT(double(r.load.size()) / r.sample_rate_hz, 10.0);
  AnalysisOptions o;
  o.bed_weight_N = kBedWeight_N;
  const AnalysisResult a = analyze(r, o);
  EXPECT_GT(a.rsd_percent, 0.0);
  EXPECT_TRUE(any_warning_has(a, "shorter than 10 periods"));
  r.load.resize(19990);  // 5 ms short of the period: still refused
  EXPECT_THAT([&] { analyze(r, o); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("shorter than one period (10 s) of band_lo_hz")));
}

TEST(Analyze, RejectsRecordsThatCannotSupportTheBand) {
  Recording r = paper_recording(10000);  // 5 s < one period of 0.1 Hz
  EXPECT_THAT([&] { analyze(r, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("shorter than one period (10 s) of band_lo_hz")));
  Recording slow;
  slow.sample_rate_hz = 0.1;
  slow.load.assign(100, 1.0);
  EXPECT_THAT([&] { analyze(slow, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("band_lo_hz = 0.1 Hz is not below the Nyquist")));
  Recording counts = paper_recording();
  counts.unit = LoadUnit::counts;
  EXPECT_THAT([&] { analyze(counts, {}); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("counts_calibration")));
}

struct BadOption {
  const char* name;
  void (*apply)(AnalysisOptions&);
  const char* message;
};
class AnalysisOptionsValidation : public ::testing::TestWithParam<BadOption> {};
TEST_P(AnalysisOptionsValidation, NamesTheOption) {
  AnalysisOptions o;
  GetParam().apply(o);
  EXPECT_THAT([&] { validate(o); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr(GetParam().message)));
}
INSTANTIATE_TEST_SUITE_P(
    Each, AnalysisOptionsValidation,
    ::testing::Values(
        BadOption{"lo_zero", [](AnalysisOptions& o) { o.band_lo_hz = 0; }, "band_lo_hz = 0 must be finite and > 0"},
        BadOption{"hi_below_lo", [](AnalysisOptions& o) { o.band_hi_hz = 0.05; }, "band_hi_hz = 0.05 must be finite and > band_lo_hz = 0.1"},
        BadOption{"order", [](AnalysisOptions& o) { o.butterworth.order = 30; }, "butterworth.order = 30"},
        BadOption{"pad", [](AnalysisOptions& o) { o.butterworth.pad_periods = -1; }, "butterworth.pad_periods"},
        BadOption{"density", [](AnalysisOptions& o) { o.density_kg_m3 = -5; }, "density_kg_m3 = -5"},
        BadOption{"bed", [](AnalysisOptions& o) { o.bed_weight_N = 0; }, "bed_weight_N = 0"},
        BadOption{"welch", [](AnalysisOptions& o) { o.welch.segment_samples = 1; }, "welch.segment_samples = 1"},
        BadOption{"peaks", [](AnalysisOptions& o) { o.n_peaks = 0; }, "n_peaks = 0"},
        BadOption{"aval", [](AnalysisOptions& o) { o.avalanche.threshold_sd_factor = -1; }, "avalanche.threshold_sd_factor"},
        BadOption{"clip", [](AnalysisOptions& o) { o.clip_run_min_samples = 1; }, "clip_run_min_samples = 1"},
        BadOption{"counts", [](AnalysisOptions& o) { o.counts_calibration = CountsCalibration{0, 0}; }, "counts_calibration.newtons_per_count"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Analyze, WelchSpectrumOption) {
  AnalysisOptions o;
  o.bed_weight_N = kBedWeight_N;
  o.spectrum_method = SpectrumMethod::welch;
  o.welch.segment_samples = 40000;  // 0.05 Hz bins
  const AnalysisResult r = analyze(paper_recording(), o);
  EXPECT_EQ(r.spectrum.psd.size(), 20001u);
  EXPECT_DOUBLE_EQ(r.spectrum.resolution_hz, 0.05);
  ASSERT_FALSE(r.peaks.empty());
  EXPECT_NEAR(r.peaks[0].frequency_hz, 0.2, 0.05);
}

// A raw signal of mean 0 without a bed weight has no RSD reference: an error, not a NaN RSD.
TEST(Analyze, ZeroRawMeanWithoutBedWeightIsAnErrorNotNan) {
  Recording r = paper_recording();
  for (std::size_t i = 0; i < r.load.size(); ++i) r.load[i] = (i % 2 ? 1.0 : -1.0);
  EXPECT_THAT([&] { analyze(r, AnalysisOptions{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("synthetic: the RSD reference, the mean of the raw signal, is 0 N"),
                        HasSubstr("--bed-mass-kg"))));
}

// Samples too large to analyse (the FFT's sums overflow) are an error naming the source and the
// first result that is not finite, never a NaN result.
TEST(Analyze, SamplesTooLargeToAnalyseAreAnErrorNotNan) {
  Recording r = paper_recording();
  r.load[1000] = 1e308;
  AnalysisOptions o;
  o.bed_weight_N = kBedWeight_N;
  EXPECT_THAT([&] { analyze(r, o); },
              ::testing::ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("synthetic: "), HasSubstr("is not finite"))));
  AnalysisResult ok = analyze(paper_recording(), o);
  EXPECT_NO_THROW(require_finite(ok));
  ok.avalanches.rate_hz = std::nan("");
  EXPECT_THAT([&] { require_finite(ok); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("avalanches = nan is not finite")));
}

}  // namespace
}  // namespace vgdr::dsp
