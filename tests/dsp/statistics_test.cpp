#include "dsp/statistics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "dsp/normalize.h"
#include "synthetic.h"

namespace vgdr::dsp {
namespace {
using ::testing::HasSubstr;

TEST(Statistics, PopulationVarianceAndSd) {
  const std::vector<double> x = {2, 4, 4, 4, 5, 5, 7, 9};  // mean 5, population variance 4
  EXPECT_DOUBLE_EQ(mean(x), 5.0);
  EXPECT_DOUBLE_EQ(variance(x), 4.0);
  EXPECT_DOUBLE_EQ(standard_deviation(x), 2.0);
  EXPECT_THROW(variance(std::vector<double>{}), std::invalid_argument);
}

TEST(Statistics, VarianceIsExactUnderLargeOffset) {
  std::vector<double> x(200000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 1e4 + (i % 2 ? 1e-3 : -1e-3);
  EXPECT_NEAR(variance(x), 1e-6, 1e-12);
}

// Hand-computed: block 1 alternates +-1 (v = 1), block 2 +-3 (v = 9), the overall mean is 0; mean
// variance 5, SD(v) = sqrt(32), SE(variance) = sqrt(32 / 2) = 4, relative SE of the SD = 4 / (2 * 5).
TEST(BatchMeansSd, HandComputedTwoBlocks) {
  const std::vector<double> x = {1, -1, 1, -1, 3, -3, 3, -3, 100};  // the 9th sample is a partial block
  const BatchMeansSd b = batch_means_sd(x, 4);
  EXPECT_EQ(b.blocks, 2u);
  EXPECT_DOUBLE_EQ(b.sd, std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(b.relative_se, 0.4);
  ASSERT_EQ(b.block_sd.size(), 2u);
  EXPECT_DOUBLE_EQ(b.block_sd[0], 1.0);
  EXPECT_DOUBLE_EQ(b.block_sd[1], 3.0);
}

// Gaussian white noise: the sample variance of N samples has SE sqrt(2 / N) sigma^2, so the SD's
// relative SE is 1 / sqrt(2 N); 200 blocks estimate it to about +-5 %.
TEST(BatchMeansSd, WhiteNoiseMatchesTheGaussianResult) {
  const std::vector<double> x = test::make_signal({}, 0.0, 2.0, /*seed=*/7);  // 200,000 samples
  const BatchMeansSd b = batch_means_sd(x, 1000);
  EXPECT_EQ(b.blocks, 200u);
  EXPECT_NEAR(b.sd, 2.0, 0.02);
  const double expected = 1.0 / std::sqrt(2.0 * static_cast<double>(x.size()));
  EXPECT_NEAR(b.relative_se / expected, 1.0, 0.2);
}

// A tone with a whole number of periods in each block is deterministic: every block has the same
// variance and the SD has no sampling error.
TEST(BatchMeansSd, WholePeriodsOfAToneHaveNoSamplingError) {
  const test::Tone tone{0.1, 3.0};
  const std::vector<double> x = test::make_signal({&tone, 1}, 0.0, 0.0, 1);  // 100 s at 2000 Hz
  const BatchMeansSd b = batch_means_sd(x, 20000);                           // 10 s = one period
  EXPECT_EQ(b.blocks, 10u);
  EXPECT_NEAR(b.sd, 3.0 / std::sqrt(2.0), 1e-9);
  EXPECT_LT(b.relative_se, 1e-9);
  const std::vector<double> zeros(10, 0.0);
  EXPECT_EQ(batch_means_sd(zeros, 5).relative_se, 0.0);
}

TEST(BatchMeansSd, RejectsFewerThanTwoBlocks) {
  const std::vector<double> x(10, 1.0);
  EXPECT_THAT([&] { batch_means_sd(x, 6); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("need >= 2")));
  EXPECT_THROW(batch_means_sd(x, 0), std::invalid_argument);
}

TEST(Normalize, RemoveMeanAndDensityNormalisation) {
  const std::vector<double> x = {1, 2, 3, 6};
  const auto y = remove_mean(x);
  EXPECT_DOUBLE_EQ(y[0], -2.0);
  EXPECT_DOUBLE_EQ(y[3], 3.0);
  // 9.80665 N of powder at 500 kg/m^3 -> 1 kg -> 2e-3 m^3.
  const std::vector<double> w = {9.80665, 2 * 9.80665};
  const auto v = weight_to_volume_m3(w, 500.0);
  EXPECT_NEAR(v[0], 2e-3, 1e-18);
  EXPECT_NEAR(v[1], 4e-3, 1e-18);
  try {
    weight_to_volume_m3(w, -1.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("density_kg_m3"));
  }
}

TEST(Rsd, IsSdOverReferenceInPercent) {
  EXPECT_DOUBLE_EQ(rsd_percent(0.5, 20.0), 2.5);
  EXPECT_THROW(rsd_percent(0.5, 0.0), std::invalid_argument);
}

TEST(FlowIndex, MeanOfTheFourSpeeds) {
  const std::vector<SpeedRsd> m = {{20, 4.0}, {5, 1.0}, {15, 3.0}, {10, 2.0}, {30, 9.0}};
  const FlowIndex fi = flow_index(m);
  EXPECT_DOUBLE_EQ(fi.value, 2.5);
  ASSERT_EQ(fi.used.size(), 4u);
  EXPECT_DOUBLE_EQ(fi.used[0].speed_rpm, 5.0);
  EXPECT_DOUBLE_EQ(fi.used[3].speed_rpm, 20.0);
  ASSERT_EQ(fi.ignored_speeds.size(), 1u);
  EXPECT_DOUBLE_EQ(fi.ignored_speeds[0], 30.0);
}

// Four independent records: SE of their mean = sqrt(0.3^2 + 0.4^2 + 1.2^2 + 0) / 4 = 1.3 / 4.
TEST(FlowIndex, RecordStandardErrorCombinesTheFourSpeeds) {
  std::vector<SpeedRsd> m = {{5, 1.0, 0.3}, {10, 2.0, 0.4}, {15, 3.0, 1.2}, {20, 4.0, 0.0}, {30, 9.0, 5.0}};
  const FlowIndex fi = flow_index(m);
  ASSERT_TRUE(fi.record_se_percent.has_value());
  EXPECT_DOUBLE_EQ(*fi.record_se_percent, 1.3 / 4.0);
  m[1].rsd_se_percent.reset();  // one speed without an SE: none for the flow index
  EXPECT_FALSE(flow_index(m).record_se_percent.has_value());
}

// sqrt(0.3^2 + 0.4^2) / 2 = 0.25; one absent or non-finite SE, or none at all, gives none.
TEST(StandardErrorOfMean, RootSumSquareOverCount) {
  const std::vector<std::optional<double>> two = {0.3, 0.4};
  EXPECT_DOUBLE_EQ(*standard_error_of_mean(two), 0.25);
  const std::vector<std::optional<double>> gap = {0.3, std::nullopt};
  EXPECT_FALSE(standard_error_of_mean(gap).has_value());
  const std::vector<std::optional<double>> nan = {0.3, std::nan("")};
  EXPECT_FALSE(standard_error_of_mean(nan).has_value());
  EXPECT_FALSE(standard_error_of_mean({}).has_value());
}

TEST(FlowIndex, ReportsMissingSpeeds) {
  const std::vector<SpeedRsd> m = {{5, 1.0}, {15.01, 3.0}};
  try {
    flow_index(m);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing RSD for 10, 20 rpm"));
  }
  const std::vector<SpeedRsd> dup = {{5, 1.0}, {5, 1.1}, {10, 1}, {15, 1}, {20, 1}};
  try {
    flow_index(dup);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("5 rpm given more than once"));
  }
}

TEST(LinearFit, ExactLineAndHandComputedScatter) {
  const std::vector<double> x{0, 15, 30, 45};
  const std::vector<double> y{1, 4, 7, 10};  // y = 0.2 x + 1
  const LinearFit f = linear_fit(x, y);
  EXPECT_NEAR(f.slope, 0.2, 1e-14);
  EXPECT_NEAR(f.intercept, 1.0, 1e-13);
  EXPECT_NEAR(f.r_squared, 1.0, 1e-14);
  // x = 0,1,2, y = 0,2,1: slope 0.5, intercept 0.5, residuals -0.5, 1, -0.5 -> SS_res 1.5, SS_tot 2.
  const LinearFit g = linear_fit(std::vector<double>{0, 1, 2}, std::vector<double>{0, 2, 1});
  EXPECT_NEAR(g.slope, 0.5, 1e-14);
  EXPECT_NEAR(g.intercept, 0.5, 1e-14);
  EXPECT_NEAR(g.r_squared, 0.25, 1e-14);
  EXPECT_THROW(linear_fit(std::vector<double>{1, 1}, std::vector<double>{0, 1}), std::invalid_argument);
  EXPECT_THROW(linear_fit(std::vector<double>{1}, std::vector<double>{0}), std::invalid_argument);
}

// Finite samples whose squares (and sums) overflow: the scaled sums keep the mean and SD finite and
// right; the variance is inf only because the true one (1e616 / 2) exceeds the largest double.
TEST(Statistics, ScaledSumsKeepTheMeanAndSdOfHugeFiniteSamplesFinite) {
  const std::vector<double> x = {1e308, -1e308, 1e308, -1e308};
  EXPECT_EQ(mean(x), 0.0);
  EXPECT_DOUBLE_EQ(standard_deviation(x), 1e308);
  EXPECT_TRUE(std::isinf(variance(x)));
  const std::vector<double> same = {1.5e308, 1.5e308, 1.5e308};
  EXPECT_DOUBLE_EQ(mean(same), 1.5e308);
  EXPECT_EQ(standard_deviation(same), 0.0);
  const ScaledSum s = scaled_sum_of_squared_deviations(x);
  EXPECT_DOUBLE_EQ(s.scale, 1e308);
  EXPECT_DOUBLE_EQ(s.sum, 4.0);
}

// Where the plain sum is finite the scaled form is the plain one, bit for bit (results unchanged).
TEST(Statistics, ScaledSumIsThePlainSumWhenItIsFinite) {
  const std::vector<double> x = {0.1, 0.7, -2.3, 5.9, 1e-3};
  const double m = mean(x);
  double plain = 0.0;
  for (double v : x) plain += (v - m) * (v - m);
  const ScaledSum s = scaled_sum_of_squared_deviations(x);
  EXPECT_EQ(s.scale, 1.0);
  EXPECT_EQ(s.sum, plain);
  EXPECT_EQ(variance(x), plain / 5.0);
  EXPECT_EQ(standard_deviation(x), std::sqrt(plain / 5.0));
}

}  // namespace
}  // namespace vgdr::dsp
