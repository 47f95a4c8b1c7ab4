// The key below a plot (key_columns_that_fit, gnuplot_key_below_label): as many columns as gnuplot
// draws for the longest title, so that the bottom margin holds every row of the key.
#include <gtest/gtest.h>

#include <string>

#include "scenarios/report/plot.h"

namespace vgdr::scenarios {
namespace {

TEST(PlotKey, ColumnsFollowTheLongestTitleWithinOneAndTheMaximum) {
  // The calibration plot of 2026-12-25 had 34-character titles at 1,200 px: gnuplot drew 2 columns
  // where 4 were assumed, so its 13 entries took 7 rows in a margin of 4 and covered the x axis.
  EXPECT_EQ(key_columns_that_fit(1200, 34, 4), 2u);
  EXPECT_EQ(key_columns_that_fit(1200, 12, 4), 4u);   // short titles: the maximum
  EXPECT_EQ(key_columns_that_fit(1200, 500, 4), 1u);  // never none
  EXPECT_EQ(key_columns_that_fit(100, 1, 0), 1u);
  EXPECT_EQ(key_columns_that_fit(2400, 34, 4), 4u);   // a wider plot holds more
}

TEST(PlotKey, TheBottomMarginHoldsEveryRowOfTheKey) {
  // 4 lines for the axis and its label, then one per row
  EXPECT_EQ(gnuplot_key_below_label(13, 2),
            "set bmargin 11\nset key at screen 0.5, screen 0.01 center bottom horizontal maxcols 2");
  EXPECT_EQ(gnuplot_key_below_label(13, 4),
            "set bmargin 8\nset key at screen 0.5, screen 0.01 center bottom horizontal maxcols 4");
}

}  // namespace
}  // namespace vgdr::scenarios
