// Friction and cohesion against analytic mechanics: sphere on an inclined plane (stick, slide,
// roll), Coulomb limit including the cohesive force, pull-off under a ceiling and of a hanging pair.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "particles/dem.h"
#include "tests/particles/dem_test_support.h"

namespace vgdr::particles {
namespace {

using testing::Plane;
using testing::PlaneWalls;

constexpr double kR = 1e-3, kRho = 2500.0, kG = kStandardGravity_m_s2;

struct InclineRun {
  double accel_m_s2;      // downhill acceleration over the hold phase, from the velocity change
  double displacement_m;  // downhill displacement during the hold phase
  double max_overlap;     // peak overlap / diameter
};

// Tilting table: plane z = 0, gravity tilted so that "downhill" is +x. The tilt is ramped from 0 to
// theta over ramp_s (quasi-static: the undamped tangential spring would otherwise overshoot to twice
// its static load), then held for hold_s. `sudden`: start at theta.
InclineRun incline(double theta_deg, double mu_s, double mu_d, bool lock_rotation, double bond = 0.0,
                   bool sudden = false) {
  Material mat;
  mat.K1_N_m = 1e4;
  mat.restitution = 0.5;
  mat.mu_s_pw = mu_s;
  mat.mu_d_pw = mu_d;
  mat.bond_number = bond;
  const double th = theta_deg * std::numbers::pi / 180.0;
  auto gravity = [](double angle) { return Eigen::Vector3d(kG * std::sin(angle), 0.0, -kG * std::cos(angle)); };
  DemParams prm;
  prm.gravity_m_s2 = gravity(sudden ? th : 0.0);
  prm.timestep_s = 2e-6;
  prm.domain_lo_m = Eigen::Vector3d(-0.02, -0.02, -0.02);
  prm.domain_hi_m = Eigen::Vector3d(0.02, 0.02, 0.02);
  ParticleState ps;
  const double m = sphere_mass(kR, kRho);
  const double alpha_eq = m * kG * ((sudden ? std::cos(th) : 1.0) + bond) / mat.K1_N_m;
  ps.add({0, 0, kR - alpha_eq}, kR, kRho);
  if (lock_rotation) ps.inv_inertia[0] = 0.0;
  DemEngine eng(mat, prm, ps);
  PlaneWalls floor({Plane{}});
  const std::size_t ramp = sudden ? 0 : 10000, hold = 10000;  // 0.02 s each
  for (std::size_t s = 1; s <= ramp; ++s) {
    eng.set_gravity(gravity(th * double(s) / double(ramp)));
    eng.step(floor);
  }
  const double x0 = eng.particles().x[0], v0 = eng.particles().vx[0], t0 = eng.time_s();
  eng.run(hold, floor);
  const double x1 = eng.particles().x[0], v1 = eng.particles().vx[0], t1 = eng.time_s();
  return {(v1 - v0) / (t1 - t0), x1 - x0, eng.peak_overlap_over_diameter()};
}

TEST(Incline, StaysBelowStaticFrictionAngle) {
  // tan(16 deg) = 0.287 < mu_s = 0.3: the block (rotation locked) stays; the tangential spring
  // deflection is ~ m g sin(theta) / k_T = 1e-8 m in total.
  const InclineRun r = incline(16.0, 0.3, 0.2, true);
  EXPECT_LT(std::abs(r.displacement_m), 1e-9);
  EXPECT_LT(r.max_overlap, 1e-5);  // overlaps stay tiny compared with the diameter
}

TEST(Incline, SlidesWithDynamicFrictionAboveStaticAngle) {
  // tan(18 deg) = 0.325 > 0.3: a = g (sin - mu_d cos), once it slips during the ramp.
  const InclineRun r = incline(18.0, 0.3, 0.2, true);
  EXPECT_GT(r.displacement_m, 1e-4);
  const double th = 18.0 * std::numbers::pi / 180.0;
  const double a = kG * (std::sin(th) - 0.2 * std::cos(th));
  EXPECT_NEAR(r.accel_m_s2, a, 0.005 * a);
}

TEST(Incline, FreeSphereRollsWithFiveSeventhsGSinTheta) {
  // High friction: rolling without slipping, a = 5/7 g sin(theta) (needs mu_s > 2/7 tan(theta) with
  // margin for the undamped tangential-spring oscillation, whose peak force is 4/7 m g sin(theta)).
  const InclineRun r = incline(20.0, 1.0, 0.9, false, 0.0, true);
  const double a = 5.0 / 7.0 * kG * std::sin(20.0 * std::numbers::pi / 180.0);
  EXPECT_NEAR(r.accel_m_s2, a, 0.005 * a);
}

TEST(Incline, CoulombLimitIncludesTheCohesiveForce) {
  // F_N = cohesive force + weight component = m g (cos + K). With K = 1, mu_s = 0.3:
  // 30 deg: m g sin = 0.5 m g < 0.3 (0.866 + 1) m g = 0.56 m g -> stays (it would slide without K);
  // 40 deg: 0.643 > 0.3 (0.766 + 1) = 0.53 -> slides with a = g (sin - mu_d (cos + K)).
  EXPECT_LT(std::abs(incline(30.0, 0.3, 0.2, true, 1.0).displacement_m), 1e-9);
  EXPECT_GT(incline(30.0, 0.3, 0.2, true, 0.0).displacement_m, 1e-3);
  const double th = 40.0 * std::numbers::pi / 180.0;
  const double a = kG * (std::sin(th) - 0.2 * (std::cos(th) + 1.0));
  EXPECT_NEAR(incline(40.0, 0.3, 0.2, true, 1.0).accel_m_s2, a, 0.005 * a);
}

// Sphere touching a ceiling z = 0 (normal -z) under gravity: the wall bond K m g holds it iff K > 1.
double ceiling_drop(double bond) {
  Material mat;
  mat.K1_N_m = 1e4;
  mat.restitution = 0.5;
  mat.bond_number = bond;
  DemParams prm;
  prm.timestep_s = 2e-6;
  prm.domain_lo_m = Eigen::Vector3d::Constant(-0.02);
  prm.domain_hi_m = Eigen::Vector3d::Constant(0.02);
  ParticleState ps;
  ps.add({0, 0, -kR + 1e-9}, kR, kRho);
  DemEngine eng(mat, prm, ps);
  Plane ceiling;
  ceiling.normal = -Eigen::Vector3d::UnitZ();
  PlaneWalls walls({ceiling});
  eng.run(10000, walls);  // 0.02 s
  return -kR - eng.particles().z[0];  // how far it dropped
}

TEST(PullOff, SphereUnderCeilingHeldBelowBondReleasedAbove) {
  const double m = sphere_mass(kR, kRho);
  // Held: pull (its weight) below K m g; rests at the equilibrium overlap (K - 1) m g / K1.
  const double held = ceiling_drop(1.05);
  EXPECT_LT(std::abs(held + 0.05 * m * kG / 1e4), 2e-9);
  // Released: pull above K m g; once out of contact it falls freely: ~ g t^2 / 2 = 1.96 mm.
  EXPECT_GT(ceiling_drop(0.95), 1e-3);
}

// Sphere B hanging below sphere A; A rests on a floor that acts on A only. The pair bond
// K min(m_A, m_B) g = K m_B g holds B iff K > 1.
double hanging_gap(double bond) {
  Material mat;
  mat.K1_N_m = 1e4;
  mat.restitution = 0.5;
  mat.bond_number = bond;
  DemParams prm;
  prm.timestep_s = 2e-6;
  prm.domain_lo_m = Eigen::Vector3d::Constant(-0.02);
  prm.domain_hi_m = Eigen::Vector3d::Constant(0.02);
  ParticleState ps;
  // Start at the static equilibrium of the held case (loading branch F = K1 alpha).
  const double mA = sphere_mass(kR, 4.0 * kRho), mB = sphere_mass(kR, kRho);
  const double alpha_floor = (mA + mB + bond * mA) * kG / mat.K1_N_m;  // A's wall bond presses it down too
  const double alpha_pair = std::max(bond - 1.0, 0.0) * mB * kG / mat.K1_N_m + 1e-12;
  ps.add({0, 0, kR - alpha_floor}, kR, 4.0 * kRho);                     // A (heavier: the bond uses m_B)
  ps.add({0, 0, -kR - alpha_floor + alpha_pair}, kR, kRho);  // B, hanging below A
  DemEngine eng(mat, prm, ps);
  Plane floor;
  floor.only_particle_id = 0;
  PlaneWalls walls({floor});
  eng.run(10000, walls);
  const auto& p = eng.particles();
  return (p.position(0) - p.position(1)).norm() - 2.0 * kR;
}

TEST(PullOff, HangingPairHeldBelowBondReleasedAbove) {
  const double m = sphere_mass(kR, kRho);
  EXPECT_NEAR(hanging_gap(1.05), -0.05 * m * kG / 1e4, 2e-9);
  EXPECT_GT(hanging_gap(0.95), 1e-3);
}

}  // namespace
}  // namespace vgdr::particles
