// The readable ticks of a logarithmic plot axis (rsd_vs_K.png's K axis): 1, 2, 5 x 10^k over the
// range, finer where that is too sparse, none for a range too wide or not positive.
#include <gtest/gtest.h>

#include "scenarios/report/plot.h"

namespace vgdr::scenarios {
namespace {

void expect_ticks(double lo, double hi, const std::vector<double>& expected) {
  const std::vector<double> t = log_axis_ticks(lo, hi);
  ASSERT_EQ(t.size(), expected.size()) << lo << ".." << hi;
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i], expected[i], 1e-12 * expected[i]) << i;
}

TEST(LogAxisTicks, OneTwoFiveTimesPowersOfTenInsideTheRange) {
  expect_ticks(1.0, 30.0, {1, 2, 5, 10, 20});  // calibrate's default --k-range
  expect_ticks(1.0, 12.0, {1, 2, 5, 10});
  expect_ticks(0.05, 3.0, {0.05, 0.1, 0.2, 0.5, 1, 2});
  // Too few 1-2-5 ticks: every integer mantissa.
  expect_ticks(2.5, 9.0, {3, 4, 5, 6, 7, 8, 9});
}

TEST(LogAxisTicks, NoneForAWideOrInvalidRange) {
  EXPECT_TRUE(log_axis_ticks(1e-3, 10.0).empty());  // 4 decades > kMaxDecadesOfLogTicks
  EXPECT_FALSE(log_axis_ticks(1e-3, 10.0, 4.0).empty());
  EXPECT_TRUE(log_axis_ticks(0.0, 10.0).empty());
  EXPECT_TRUE(log_axis_ticks(5.0, 5.0).empty());
  EXPECT_TRUE(log_axis_ticks(5.0, 1.0).empty());
}

}  // namespace
}  // namespace vgdr::scenarios
