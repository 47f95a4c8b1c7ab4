// Beverloo, Rose-Tanaka and the Jenike conical mass-flow boundary: analytic values and limits.
#include "particles/hopper/discharge_laws.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace vgdr::particles::hopper {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(HopperBeverloo, AnalyticValuesAndRoseTanaka) {
  // W = 0.58 * 1500 * sqrt(9.81) * (0.02 - 1.5*0.002)^2.5
  EXPECT_NEAR(beverloo_rate_kg_s(1500.0, 0.02, 0.002, 9.81), 0.58 * 1500.0 * std::sqrt(9.81) * std::pow(0.017, 2.5), 1e-12);
  EXPECT_EQ(beverloo_rate_kg_s(1500.0, 0.002, 0.002, 9.81), 0.0);  // D <= k d
  EXPECT_EQ(rose_tanaka_factor(60.0, 45.0), 1.0);             // theta >= 90 - phi_d: flat-bottom rate
  // theta = 30, phi_d = 45: (tan 30 * 1)^-0.35 = 3^(0.175)
  EXPECT_NEAR(rose_tanaka_factor(30.0, 45.0), std::pow(3.0, 0.175), 1e-12);
}

TEST(HopperJenike, ConicalBoundaryFormulaValuesAndLimits) {
  // delta = 30 deg: (1 - 1/2) / (2 * 1/2) = 1/2, acos = 60 deg -> theta_c = 60 - phi_w exactly.
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(30.0, 10.0), 50.0, 1e-12);
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(30.0, 0.0), 60.0, 1e-12);
  // delta = asin(1/3): the acos argument is 1 -> theta_c = 90 - phi_w.
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(std::asin(1.0 / 3.0) / kDeg, 20.0), 70.0, 1e-6);
  // Hand-evaluated: delta = 40, phi_w = 20: sin 40 = 0.642788, arg = 0.277862, acos = 73.8674 deg,
  // theta_c = 90 - 36.9337 - 20 = 33.066; delta = 50, phi_w = 20: 29.392.
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(40.0, 20.0), 33.066, 1e-3);
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(50.0, 20.0), 29.392, 1e-3);
  // As delta -> 90 the argument -> 0, acos -> 90 deg: theta_c -> 45 - phi_w.
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(89.999, 5.0), 40.0, 1e-3);
  // Rougher walls make the boundary steeper (smaller theta_c), one degree per degree of phi_w.
  EXPECT_NEAR(jenike_conical_mass_flow_half_angle_deg(45.0, 15.0) - jenike_conical_mass_flow_half_angle_deg(45.0, 25.0),
              10.0, 1e-12);
  EXPECT_THROW(jenike_conical_mass_flow_half_angle_deg(15.0, 10.0), std::invalid_argument);  // arg > 1
  EXPECT_THROW(jenike_conical_mass_flow_half_angle_deg(40.0, -1.0), std::invalid_argument);
  EXPECT_THROW(jenike_conical_mass_flow_half_angle_deg(40.0, 90.0), std::invalid_argument);
}

TEST(HopperJenike, ExpectationUsesTheSlidingWallFrictionAndTheHalfAngle) {
  JenikeExpectation j = jenike_expectation(15.0, false, 30.0, 0.1);  // a 75 deg cone
  EXPECT_NEAR(j.wall_friction_angle_deg, std::atan(0.1) / kDeg, 1e-12);
  EXPECT_NEAR(j.mass_flow_half_angle_deg, 60.0 - std::atan(0.1) / kDeg, 1e-12);
  EXPECT_NEAR(j.half_angle_from_vertical_deg, 15.0, 1e-12);
  EXPECT_TRUE(j.mass_flow);
  j = jenike_expectation(55.0, false, 30.0, 0.8);  // a 35 deg cone; phi_w = 38.66 deg -> theta_c = 21.3 deg
  EXPECT_NEAR(j.mass_flow_half_angle_deg, 60.0 - std::atan(0.8) / kDeg, 1e-12);
  EXPECT_FALSE(j.mass_flow);
  j = jenike_expectation(90.0, true, 30.0, 0.0);  // a flat bottom
  EXPECT_NEAR(j.half_angle_from_vertical_deg, 90.0, 1e-12);
  EXPECT_FALSE(j.mass_flow);
}

}  // namespace
}  // namespace vgdr::particles::hopper
