// The text lines of a log-x plot's labels (label_lines_log_x): labels whose texts would overlap go on
// different lines, each on the lowest free one; labels apart stay on the usual line.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "scenarios/report/plot.h"

namespace vgdr::scenarios {
namespace {

// The spectrum plot of the tiny test run: 4 decades over ~147 characters of graph.
constexpr double kDecadesPerChar = 4.0 / 147.0;

PlotLabel label(double x_hz, const std::string& text, bool right_aligned = false) {
  return PlotLabel{x_hz, 1.0, text, right_aligned};
}

TEST(LabelLinesLogX, FacingTextsThatOverlapGoOnDifferentLines) {
  // The tiny run's spectrum: "vibration 180 Hz" runs right from 180 Hz, "commutator ripple 480 Hz" ends
  // at 480 Hz (right-aligned near the right edge): the texts overlap by ~0.9 decades, so the one whose
  // text starts further left (the ripple's) keeps line 0 and the vibration's goes one line up.
  const std::vector<PlotLabel> l = {label(20.8, "frame mode 20.8 Hz"), label(180.0, "vibration 180 Hz"),
                                    label(480.0, "commutator ripple 480 Hz", true), label(1.67, "1.67 Hz")};
  EXPECT_EQ(label_lines_log_x(l, kDecadesPerChar), (std::vector<int>{0, 1, 0, 0}));
}

TEST(LabelLinesLogX, LabelsApartStayOnTheUsualLine) {
  // 1.67 Hz ("1.67 Hz": 8 characters = 0.22 decades) and 20.8 Hz are 1.1 decades apart.
  const std::vector<PlotLabel> l = {label(1.67, "1.67 Hz"), label(20.8, "frame mode 20.8 Hz")};
  EXPECT_EQ(label_lines_log_x(l, kDecadesPerChar), (std::vector<int>{0, 0}));
  // Exactly touching texts do not overlap: "ab" spans 3 characters of 1/3 decade, [0, 1] in log10 x,
  // and the next starts at 10 Hz, where it ends.
  const std::vector<PlotLabel> touching = {label(1.0, "ab"), label(10.0, "cd")};
  EXPECT_EQ(label_lines_log_x(touching, 1.0 / 3.0), (std::vector<int>{0, 0}));
}

TEST(LabelLinesLogX, ACrowdStacksOnTheLowestFreeLines) {
  // Three texts at the same point all overlap: lines 0, 1, 2 in the order of the input (equal left
  // ends); a fourth far to the right reuses line 0.
  const std::vector<PlotLabel> l = {label(10.0, "a"), label(10.0, "b"), label(10.0, "c"), label(1e3, "d")};
  EXPECT_EQ(label_lines_log_x(l, kDecadesPerChar), (std::vector<int>{0, 1, 2, 0}));
  // Once a line's text has ended a later text goes back to the lowest line that is free again.
  const std::vector<PlotLabel> m = {label(1.0, "long long text"), label(1.5, "x"), label(30.0, "y")};
  EXPECT_EQ(label_lines_log_x(m, kDecadesPerChar), (std::vector<int>{0, 1, 0}));
}

TEST(LabelLinesLogX, PointsALogAxisCannotShowStayOnLineZero) {
  const std::vector<PlotLabel> l = {label(0.0, "zero"), label(-1.0, "negative"), label(NAN, "nan"),
                                    label(10.0, "ten")};
  EXPECT_EQ(label_lines_log_x(l, kDecadesPerChar), (std::vector<int>{0, 0, 0, 0}));
}

}  // namespace
}  // namespace vgdr::scenarios
