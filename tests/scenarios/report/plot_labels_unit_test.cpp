// The placement of a log-x plot's labels (place_labels_log_x): a text that would run past the axis's
// high end ends at its point instead, and texts that would overlap go on different lines, each on the
// lowest free one; labels apart stay on the usual line.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "scenarios/report/plot.h"

namespace vgdr::scenarios {
namespace {

// A spectrum plot of 1,200 px over 4 decades, 0.1-1000 Hz (the tiny test run's): ~147 characters;
// the labels' heights not compared.
constexpr LabelScales kTiny{1e3, 4.0 / 147.0, 0.0};

LabelScales scales(double x_hi, double x_decades_per_char, double y_decades_per_line = 0.0) {
  return LabelScales{x_hi, x_decades_per_char, y_decades_per_line};
}

std::vector<bool> right_aligned(const std::vector<LabelPlacement>& p) {
  std::vector<bool> out;
  for (const auto& q : p) out.push_back(q.right_aligned);
  return out;
}

std::vector<int> lines(const std::vector<LabelPlacement>& p) {
  std::vector<int> out;
  for (const auto& q : p) out.push_back(q.line);
  return out;
}

TEST(PlaceLabelsLogX, ATextThatWouldRunPastTheAxisEndsAtItsPoint) {
  // "commutator ripple 480 Hz" (24 characters, 0.68 decades) from 480 Hz would end at 2,300 Hz, past
  // 1 kHz; "vibration 180 Hz" (0.46 decades) ends at 520 Hz, inside.
  const std::vector<PlotLabel> l = {{480.0, 1.0, "commutator ripple 480 Hz"}, {180.0, 1.0, "vibration 180 Hz"}};
  EXPECT_EQ(right_aligned(place_labels_log_x(l, kTiny)), (std::vector<bool>{true, false}));
  // Exactly at the end is inside: "ab" spans 3 characters of 1/3 decade, 1 to 10 Hz on a 10 Hz axis.
  const std::vector<PlotLabel> at_end = {{1.0, 1.0, "ab"}};
  EXPECT_FALSE(place_labels_log_x(at_end, scales(10.0, 1.0 / 3.0))[0].right_aligned);
  EXPECT_TRUE(place_labels_log_x(at_end, scales(9.99, 1.0 / 3.0))[0].right_aligned);
}

TEST(PlaceLabelsLogX, FacingTextsThatOverlapGoOnDifferentLines) {
  // The tiny run's spectrum: "vibration 180 Hz" runs right from 180 Hz and "commutator ripple 480 Hz"
  // ends at 480 Hz: the texts overlap by ~0.9 decades, so the one whose text starts further left (the
  // ripple's) keeps line 0 and the vibration's goes one line up.
  const std::vector<PlotLabel> l = {{20.8, 1.0, "frame mode 20.8 Hz"}, {180.0, 1.0, "vibration 180 Hz"},
                                    {480.0, 1.0, "commutator ripple 480 Hz"}, {1.67, 1.0, "1.67 Hz"}};
  const std::vector<LabelPlacement> p = place_labels_log_x(l, kTiny);
  EXPECT_EQ(right_aligned(p), (std::vector<bool>{false, false, true, false}));
  EXPECT_EQ(lines(p), (std::vector<int>{0, 1, 0, 0}));
}

TEST(PlaceLabelsLogX, LabelsApartStayOnTheUsualLine) {
  // 1.67 Hz ("1.67 Hz": 8 characters = 0.22 decades) and 20.8 Hz are 1.1 decades apart.
  const std::vector<PlotLabel> l = {{1.67, 1.0, "1.67 Hz"}, {20.8, 1.0, "frame mode 20.8 Hz"}};
  EXPECT_EQ(lines(place_labels_log_x(l, kTiny)), (std::vector<int>{0, 0}));
  // Exactly touching texts do not overlap: "ab" spans [0, 1] in log10 x, the next starts at 10 Hz.
  const std::vector<PlotLabel> touching = {{1.0, 1.0, "ab"}, {10.0, 1.0, "cd"}};
  EXPECT_EQ(lines(place_labels_log_x(touching, scales(1e3, 1.0 / 3.0))), (std::vector<int>{0, 0}));
}

TEST(PlaceLabelsLogX, ACrowdStacksOnTheLowestFreeLines) {
  // Three texts at the same point all overlap: lines 0, 1, 2 in the order of the input (equal left
  // ends); a fourth far to the right reuses line 0.
  const std::vector<PlotLabel> l = {{10.0, 1.0, "a"}, {10.0, 1.0, "b"}, {10.0, 1.0, "c"}, {300.0, 1.0, "d"}};
  EXPECT_EQ(lines(place_labels_log_x(l, kTiny)), (std::vector<int>{0, 1, 2, 0}));
  // Once a line's text has ended a later text goes back to the lowest line that is free again.
  const std::vector<PlotLabel> m = {{1.0, 1.0, "long long text"}, {1.5, 1.0, "x"}, {30.0, 1.0, "y"}};
  EXPECT_EQ(lines(place_labels_log_x(m, kTiny)), (std::vector<int>{0, 1, 0}));
}

TEST(PlaceLabelsLogX, OnALogYAxisTextsALineApartInHeightDoNotClash) {
  // Two texts at the same x, one decade of y = one text line: 2 decades apart they keep line 0;
  // half a decade apart the second goes up until it is a full line from the first (1.2 lines up).
  const LabelScales s = scales(1e3, kTiny.x_decades_per_char, 1.0);
  const std::vector<PlotLabel> apart = {{10.0, 1.0, "first"}, {10.0, 100.0, "second"}};
  EXPECT_EQ(lines(place_labels_log_x(apart, s)), (std::vector<int>{0, 0}));
  const std::vector<PlotLabel> near = {{10.0, 1.0, "first"}, {10.0, std::sqrt(10.0), "second"}};
  EXPECT_EQ(lines(place_labels_log_x(near, s)), (std::vector<int>{0, 1}));
  // A text 0.5 lines under another goes up past it: line 1 would put it 0.7 lines above (too close),
  // line 2 puts it 1.9 lines above.
  const std::vector<PlotLabel> below = {{10.0, std::sqrt(10.0), "first"}, {10.0, 1.0, "second"}};
  EXPECT_EQ(lines(place_labels_log_x(below, s)), (std::vector<int>{0, 2}));
  // The tiny run's 180 Hz and 480 Hz lines are 0.07 decades apart in power: on its plot (6 decades
  // of y, 549 px, lines of 14 px: 0.153 decades per line) they still clash.
  const std::vector<PlotLabel> tiny = {{180.0, 6.16e-8, "vibration 180 Hz"},
                                       {480.0, 5.27e-8, "commutator ripple 480 Hz"}};
  EXPECT_EQ(lines(place_labels_log_x(tiny, scales(1e3, kTiny.x_decades_per_char, 0.153))), (std::vector<int>{1, 0}));
  // A label with no height on a log-y axis is placed by default and not avoided.
  const std::vector<PlotLabel> no_height = {{10.0, 0.0, "zero"}, {10.0, 1.0, "one"}};
  EXPECT_EQ(lines(place_labels_log_x(no_height, s)), (std::vector<int>{0, 0}));
}

TEST(PlaceLabelsLogX, PointsALogAxisCannotShowGetTheDefaultPlacement) {
  const std::vector<PlotLabel> l = {{0.0, 1.0, "zero"}, {-1.0, 1.0, "negative"}, {NAN, 1.0, "nan"},
                                    {10.0, 1.0, "ten"}};
  const std::vector<LabelPlacement> p = place_labels_log_x(l, kTiny);
  EXPECT_EQ(lines(p), (std::vector<int>{0, 0, 0, 0}));
  EXPECT_EQ(right_aligned(p), (std::vector<bool>{false, false, false, false}));
}

}  // namespace
}  // namespace vgdr::scenarios
