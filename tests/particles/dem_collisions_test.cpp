// Binary collisions (restitution and duration of the latching spring), sphere-plane impact, momentum
// conservation. Analytic references: e = sqrt(K1/K2), t_c = pi/2 sqrt(m*/K1) + pi/2 sqrt(m*/K2).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "particles/dem.h"
#include "particles/size_distribution.h"
#include "particles/timestep.h"
#include "tests/particles/dem_test_support.h"

namespace vgdr::particles {
namespace {


using testing::Plane;
using testing::PlaneWalls;

constexpr double kRadius = 1e-3, kDensity = 2500.0, kK1 = 1e4, kSpeed = 0.5;

struct CollisionResult {
  double restitution;
  double duration_s;
};

// Runs until the bodies separate; returns the measured restitution and the time the contact force
// was non-zero. `wall`: sphere on the plane z = 0 (m* = m); else two equal spheres (m* = m/2).
CollisionResult collide(double e, bool wall, double mu) {
  Material mat;
  mat.K1_N_m = kK1;
  mat.restitution = e;
  mat.mu_s_pp = mat.mu_s_pw = mu;
  mat.mu_d_pp = mat.mu_d_pw = mu;
  const double m = sphere_mass(kRadius, kDensity);
  const double mstar = wall ? m : 0.5 * m;
  const double tc = contact_duration(kK1, unloading_stiffness(kK1, e), mstar);
  DemParams prm;
  prm.gravity_m_s2 = Eigen::Vector3d::Zero();
  prm.timestep_s = tc / 2000.0;
  prm.domain_lo_m = Eigen::Vector3d(-0.01, -0.01, -0.01);
  prm.domain_hi_m = Eigen::Vector3d(0.01, 0.01, 0.01);
  ParticleState ps;
  Eigen::Vector3d rel_before;
  if (wall) {
    ps.add({0, 0, kRadius + 1e-6}, kRadius, kDensity, {0, 0, -kSpeed});
  } else {
    ps.add({-kRadius - 0.5e-6, 0, 0}, kRadius, kDensity, {kSpeed, 0, 0});
    ps.add({kRadius + 0.5e-6, 0, 0}, kRadius, kDensity, {-kSpeed, 0, 0});
  }
  DemEngine eng(mat, prm, ps);
  PlaneWalls floor({Plane{}});
  NoWalls none;
  WallContactSource& src = wall ? static_cast<WallContactSource&>(floor) : none;
  auto rel_velocity = [&] {
    const auto& p = eng.particles();
    if (wall) return p.velocity(0);
    // arrays may be reordered: use ids
    const std::size_t a = p.id[0] == 0 ? 0 : 1, b = 1 - a;
    return Eigen::Vector3d(p.velocity(a) - p.velocity(b));
  };
  rel_before = rel_velocity();
  std::size_t force_steps = 0;
  bool started = false;
  for (int s = 0; s < 20000; ++s) {
    eng.step(src);
    const bool active = eng.particles().fx[0] != 0.0 || eng.particles().fz[0] != 0.0;
    if (active) {
      started = true;
      ++force_steps;
    } else if (started) {
      break;
    }
  }
  EXPECT_TRUE(started);
  const Eigen::Vector3d rel_after = rel_velocity();
  const Eigen::Vector3d axis = wall ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  return {-rel_after.dot(axis) / rel_before.dot(axis), double(force_steps) * prm.timestep_s};
}

struct RestitutionCase {
  double e;
  bool wall;
};

class LatchingRestitution : public ::testing::TestWithParam<RestitutionCase> {};

TEST_P(LatchingRestitution, MatchesSqrtK1OverK2AndContactDuration) {
  const auto [e, wall] = GetParam();
  const CollisionResult r = collide(e, wall, 0.0);
  EXPECT_NEAR(r.restitution, e, 0.005 * e) << (wall ? "sphere-plane" : "sphere-sphere");
  const double m = sphere_mass(kRadius, kDensity);
  const double tc = contact_duration(kK1, unloading_stiffness(kK1, e), wall ? m : 0.5 * m);
  EXPECT_NEAR(r.duration_s, tc, 0.002 * tc);  // 2000 steps per contact: +-1 step = 0.05 %
}

INSTANTIATE_TEST_SUITE_P(Restitution, LatchingRestitution,
                         ::testing::Values(RestitutionCase{0.3, false}, RestitutionCase{0.6, false},
                                           RestitutionCase{0.9, false}, RestitutionCase{0.3, true},
                                           RestitutionCase{0.6, true}, RestitutionCase{0.9, true}),
                         [](const auto& info) {
                           return std::string(info.param.wall ? "Wall" : "Pair") + "_e" +
                                  std::to_string(int(std::lround(info.param.e * 10)));
                         });

TEST(LatchingRestitution, FrictionDoesNotChangeHeadOnRestitution) {
  EXPECT_NEAR(collide(0.6, false, 0.5).restitution, 0.6, 0.003);
}

// Oblique frictional collisions of several spheres in free space: linear and angular momentum
// (about the origin, orbital + spin) are conserved to round-off.
TEST(MomentumConservation, ObliqueFrictionalCollisions) {
  Material mat;
  mat.K1_N_m = kK1;
  mat.restitution = 0.7;
  mat.mu_s_pp = 0.6;
  mat.mu_d_pp = 0.5;
  DemParams prm;
  prm.gravity_m_s2 = Eigen::Vector3d::Zero();
  prm.timestep_s = 2e-7;
  prm.domain_lo_m = Eigen::Vector3d::Constant(-0.05);
  prm.domain_hi_m = Eigen::Vector3d::Constant(0.05);
  ParticleState ps;
  Rng rng(5);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const double r = kRadius * rng.uniform(0.8, 1.2);
      // One draw per statement, in the order GCC evaluated the former one-call form (a call's
      // arguments are unsequenced; Clang took them in the other order).
      const double wx = rng.uniform(-50, 50), wy = rng.uniform(-50, 50), wz = rng.uniform(-50, 50);
      const double vx = rng.uniform(-0.3, 0.3), vy = rng.uniform(-0.3, 0.3), vz = rng.uniform(-0.3, 0.3);
      const double jx = rng.uniform(-2e-4, 2e-4), jz = rng.uniform(-3e-4, 3e-4);
      ps.add({i * 2.3e-3 + jx, j * 2.3e-3, jz}, r, kDensity, {vx, vy, vz}, {wx, wy, wz});
    }
  DemEngine eng(mat, prm, ps);
  auto momenta = [&](Eigen::Vector3d& P, Eigen::Vector3d& L) {
    const auto& p = eng.particles();
    P.setZero();
    L.setZero();
    for (std::size_t i = 0; i < p.size(); ++i) {
      P += p.mass[i] * p.velocity(i);
      L += p.mass[i] * p.position(i).cross(p.velocity(i)) + p.angular_velocity(i) / p.inv_inertia[i];
    }
  };
  Eigen::Vector3d P0, L0, P1, L1;
  momenta(P0, L0);
  NoWalls none;
  std::size_t contacts_seen = 0;
  for (int s = 0; s < 20000; ++s) {
    eng.step(none);
    contacts_seen += eng.contact_diagnostics().pair_contacts;
  }
  momenta(P1, L1);
  EXPECT_GT(contacts_seen, 1000u);
  const double m = sphere_mass(kRadius, kDensity);
  EXPECT_LT((P1 - P0).norm(), 1e-14 * m * 16);
  EXPECT_LT((L1 - L0).norm(), 1e-13 * m * 16 * 0.01);
}

}  // namespace
}  // namespace vgdr::particles
