// Bed geometry of coupling/bed_metrics.h: the centroid of a settled bed's circular segment.
#include "coupling/bed_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace vgdr::coupling {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(CircularSegmentCentroid, HandCheckedSegments) {
  // Half full: the semicircle's centroid at 4 R / (3 pi) = 0.019098593 m for R = 45 mm.
  EXPECT_NEAR(circular_segment_centroid_depth_m(0.045, 0.5), 4 * 0.045 / (3 * kPi), 1e-12);
  // Central angle pi / 2: area fraction (pi/2 - 1) / 2 pi = 0.0908451, centroid at
  // 4 R sin^3(pi/4) / (3 (pi/2 - 1)) = sqrt(2) R / (3 (pi/2 - 1)) = 0.825871 R.
  const double f_quarter = (kPi / 2 - 1) / (2 * kPi);
  EXPECT_NEAR(circular_segment_centroid_depth_m(2.0, f_quarter), 2.0 * std::sqrt(2.0) / (3 * (kPi / 2 - 1)), 1e-12);
  EXPECT_NEAR(circular_segment_centroid_depth_m(1.0, f_quarter), 0.825871, 1e-6);
  // Central angle 3 pi / 2: area fraction 0.9091549, centroid at sqrt(2) R / (3 (3 pi/2 + 1)) = 0.0825232 R.
  const double f_three_quarters = (3 * kPi / 2 + 1) / (2 * kPi);
  EXPECT_NEAR(circular_segment_centroid_depth_m(1.0, f_three_quarters), 0.0825232, 1e-7);
}

TEST(CircularSegmentCentroid, LimitsAndSymmetry) {
  // Nearly empty: a thin segment near the bottom, depth -> R; nearly full: the centroid -> the axis.
  EXPECT_NEAR(circular_segment_centroid_depth_m(1.0, 1e-6), 1.0, 1e-3);
  EXPECT_NEAR(circular_segment_centroid_depth_m(1.0, 1.0 - 1e-9), 0.0, 1e-6);
  // Fill f and 1 - f: area-weighted centroids cancel about the axis (f d(f) = (1 - f) d(1 - f)).
  EXPECT_NEAR(0.4 * circular_segment_centroid_depth_m(1.0, 0.4), 0.6 * circular_segment_centroid_depth_m(1.0, 0.6),
              1e-12);
  // Proportional to the radius.
  EXPECT_NEAR(circular_segment_centroid_depth_m(0.1, 0.3), 0.1 * circular_segment_centroid_depth_m(1.0, 0.3), 1e-15);
}

TEST(CircularSegmentCentroid, RefusesOutOfRangeInput) {
  EXPECT_THROW(circular_segment_centroid_depth_m(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(circular_segment_centroid_depth_m(1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(circular_segment_centroid_depth_m(0.0, 0.5), std::invalid_argument);
  EXPECT_THROW(circular_segment_centroid_depth_m(1.0, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace vgdr::coupling
