// Analytic tests of the stateless contact kernels, material validation, time step and size laws.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "particles/contact_laws.h"
#include "particles/size_distribution.h"
#include "particles/timestep.h"

namespace vgdr::particles {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

TEST(LatchingSpring, LoadingFollowsK1) {
  const double K1 = 1000.0, K2 = 4000.0;
  NormalForce h;
  for (double a : {1e-6, 2e-6, 5e-6}) {
    h = latching_spring_force(a, h.max_overlap_m, K1, K2);
    EXPECT_DOUBLE_EQ(h.force_N, K1 * a);
    EXPECT_DOUBLE_EQ(h.max_overlap_m, a);
  }
}

TEST(LatchingSpring, UnloadingFollowsK2WithPermanentSet) {
  const double K1 = 1000.0, K2 = 4000.0, amax = 8e-6;
  const double alpha0 = amax * (1.0 - K1 / K2);  // 6e-6
  for (double a : {7.5e-6, 7e-6, 6.5e-6}) {
    const NormalForce f = latching_spring_force(a, amax, K1, K2);
    EXPECT_NEAR(f.force_N, K2 * (a - alpha0), 1e-15);
    EXPECT_DOUBLE_EQ(f.max_overlap_m, amax);
  }
  // Below the permanent set the spring carries no force (no tension), history kept.
  const NormalForce slack = latching_spring_force(5e-6, amax, K1, K2);
  EXPECT_EQ(slack.force_N, 0.0);
  EXPECT_DOUBLE_EQ(slack.max_overlap_m, amax);
  // At alpha_max the unloading line meets the loading line: continuous.
  EXPECT_NEAR(latching_spring_force(amax, amax, K1, K2).force_N, K1 * amax, 1e-15);
}

TEST(LatchingSpring, ReloadingFollowsK2ThenK1) {
  const double K1 = 1000.0, K2 = 4000.0, amax = 8e-6;
  const double alpha0 = amax * (1.0 - K1 / K2);
  // Reloading below alpha_max: still the K2 line.
  EXPECT_NEAR(latching_spring_force(7e-6, amax, K1, K2).force_N, K2 * (7e-6 - alpha0), 1e-15);
  // Beyond alpha_max: back on the K1 line, alpha_max grows.
  const NormalForce f = latching_spring_force(9e-6, amax, K1, K2);
  EXPECT_DOUBLE_EQ(f.force_N, K1 * 9e-6);
  EXPECT_DOUBLE_EQ(f.max_overlap_m, 9e-6);
}

TEST(LatchingSpring, SeparationResetsHistory) {
  const NormalForce f = latching_spring_force(-1e-7, 5e-6, 1000.0, 2000.0);
  EXPECT_EQ(f.force_N, 0.0);
  EXPECT_EQ(f.max_overlap_m, 0.0);
  EXPECT_EQ(latching_spring_force(0.0, 5e-6, 1000.0, 2000.0).max_overlap_m, 0.0);
}

TEST(LatchingSpring, FastFormMatchesReference) {
  const double K1 = 1234.0, K2 = 5678.0, setf = 1.0 - K1 / K2;
  for (double amax : {0.0, 3e-6, 9e-6})
    for (double a : {1e-6, 4e-6, 8e-6, 1.2e-5}) {
      const NormalForce r = latching_spring_force(a, amax, K1, K2);
      const NormalForce f = latching_spring_force_fast(a, amax, K1, K2, setf);
      EXPECT_EQ(r.force_N, f.force_N);
      EXPECT_EQ(r.max_overlap_m, f.max_overlap_m);
    }
}

TEST(Restitution, UnloadingStiffnessFromRestitution) {
  EXPECT_DOUBLE_EQ(unloading_stiffness(1000.0, 0.5), 4000.0);
  EXPECT_DOUBLE_EQ(unloading_stiffness(1000.0, 1.0), 1000.0);
  EXPECT_NEAR(restitution_from_stiffness(1000.0, unloading_stiffness(1000.0, 0.7)), 0.7, 1e-15);
  EXPECT_THROW(unloading_stiffness(1000.0, 0.0), std::invalid_argument);
  EXPECT_THROW(unloading_stiffness(-1.0, 0.5), std::invalid_argument);
}

TEST(TangentPlane, RotationPreservesMagnitudeAndIsTangent) {
  const Eigen::Vector3d T(0.3, -0.2, 0.1);
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, 0.2, 1.0).normalized();
  const Eigen::Vector3d r = rotate_onto_tangent_plane(T, n);
  EXPECT_NEAR(r.norm(), T.norm(), 1e-15);
  EXPECT_NEAR(r.dot(n), 0.0, 1e-15);
  EXPECT_EQ(rotate_onto_tangent_plane(Eigen::Vector3d::Zero(), n), Eigen::Vector3d::Zero());
}

// The rescale after the projection uses a series below kSeriesRescaleMaxTilt and sqrt(|T|^2/|P|^2)
// above; both must match the long-double value to a few ulp, on both sides of the switch.
TEST(TangentPlane, SeriesAndExactRescaleAgreeWithLongDoubleReference) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const double tilt_angle : {1e-9, 1e-6, 1e-4, 9.99e-4, 1.001e-3, 1e-2, 0.3, 1.2}) {
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Vector3d n0 = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      Eigen::Vector3d t = Eigen::Vector3d(u(rng), u(rng), u(rng)).cross(n0).normalized();
      // History in the old plane (normal n0); the new normal turned towards it by tilt_angle.
      const Eigen::Vector3d T = 0.37 * t;
      const Eigen::Vector3d n = (std::cos(tilt_angle) * n0 + std::sin(tilt_angle) * t).normalized();
      const Eigen::Vector3d r = rotate_onto_tangent_plane(T, n);
      const long double c = (long double)T.x() * n.x() + (long double)T.y() * n.y() + (long double)T.z() * n.z();
      long double p[3], p2 = 0.0L, m2 = 0.0L;
      for (int a = 0; a < 3; ++a) {
        p[a] = (long double)T[a] - c * n[a];
        p2 += p[a] * p[a];
        m2 += (long double)T[a] * T[a];
      }
      const long double scale = std::sqrt(m2 / p2);
      // A few ulp of |T|; at large tilts the projection cancels and rounding is amplified ~1/cos.
      const double tol = (tilt_angle < 0.1 ? 4e-16 : 2e-15) * 0.37;
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(r[a], static_cast<double>(p[a] * scale), tol) << "tilt angle " << tilt_angle;
      }
      EXPECT_NEAR(r.norm(), T.norm(), 1e-15);
      EXPECT_NEAR(r.dot(n), 0.0, 1e-15);
    }
  }
  // A history normal to the new plane is lost; zero stays zero.
  EXPECT_EQ(rotate_onto_tangent_plane(Eigen::Vector3d(0.0, 0.0, 2.0), Eigen::Vector3d::UnitZ()), Eigen::Vector3d::Zero());
}

TEST(IncrementalSlip, SticksBelowStaticLimitWithLinearSpring) {
  const FrictionParams p{500.0, 0.5, 0.4};
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  TangentialForce h;
  const Eigen::Vector3d ds(1e-6, 0.0, 0.0);
  for (int k = 1; k <= 10; ++k) {
    h = incremental_slip_force(h, n, ds, 1.0, p);  // limit mu_s F_N = 0.5 N; 10 steps: 5e-3 N
    EXPECT_FALSE(h.sliding);
    EXPECT_NEAR(h.force_N.x(), -500.0 * 1e-6 * k, 1e-15);  // T = -k_T s (opposes i's slip)
  }
}

TEST(IncrementalSlip, StartsSlidingAtStaticLimitThenCarriesDynamicForce) {
  const FrictionParams p{1000.0, 0.5, 0.3};
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const double FN = 2.0;  // static limit 1 N, dynamic 0.6 N
  TangentialForce h{Eigen::Vector3d(-0.99, 0.0, 0.0), false};
  h = incremental_slip_force(h, n, Eigen::Vector3d(2e-5, 0, 0), FN, p);  // trial -1.01 N > 1 N
  EXPECT_TRUE(h.sliding);
  EXPECT_NEAR(h.force_N.norm(), 0.3 * FN, 1e-15);
  EXPECT_LT(h.force_N.x(), 0.0);
  // Continued slip in the same direction: stays sliding at mu_d F_N.
  h = incremental_slip_force(h, n, Eigen::Vector3d(1e-6, 0, 0), FN, p);
  EXPECT_TRUE(h.sliding);
  EXPECT_NEAR(h.force_N.x(), -0.6, 1e-15);
  // Slip stops: trial force == mu_d F_N, not above -> re-sticks.
  h = incremental_slip_force(h, n, Eigen::Vector3d::Zero(), FN, p);
  EXPECT_FALSE(h.sliding);
  EXPECT_NEAR(h.force_N.x(), -0.6, 1e-15);
  // Reversal unloads the spring elastically.
  h = incremental_slip_force(h, n, Eigen::Vector3d(-1e-4, 0, 0), FN, p);
  EXPECT_FALSE(h.sliding);
  EXPECT_NEAR(h.force_N.x(), -0.5, 1e-12);
}

TEST(IncrementalSlip, RotatesHistoryWithTheContactPlane) {
  const FrictionParams p{1000.0, 10.0, 10.0};
  const double th = 0.1;
  const Eigen::Vector3d n(std::sin(th), 0.0, std::cos(th));  // plane tilted about y
  const TangentialForce h = incremental_slip_force({Eigen::Vector3d(0.2, 0.0, 0.0), false}, n,
                                                   Eigen::Vector3d::Zero(), 1.0, p);
  EXPECT_NEAR(h.force_N.norm(), 0.2, 1e-15);
  EXPECT_NEAR(h.force_N.dot(n), 0.0, 1e-15);
  EXPECT_NEAR(h.force_N.x(), 0.2 * std::cos(th), 1e-15);
}

TEST(SquareWell, ConstantInsideTheWellZeroOutside) {
  EXPECT_EQ(square_well_cohesion_force(1e-6, 0.0, 0.3), 0.3);
  EXPECT_EQ(square_well_cohesion_force(0.0, 0.0, 0.3), 0.0);    // range 0: contact only
  EXPECT_EQ(square_well_cohesion_force(-1e-4, 2e-4, 0.3), 0.3);  // gap inside the well
  EXPECT_EQ(square_well_cohesion_force(-3e-4, 2e-4, 0.3), 0.0);  // gap beyond the well
  EXPECT_EQ(pair_cohesion_mass(2.0, 3.0), 2.0);
  EXPECT_TRUE(in_square_well(-1e-4, 2e-4));
  EXPECT_FALSE(in_square_well(-2e-4, 2e-4));  // the well's edge is outside
}

// The assembled law of one contact type: K1 = 1000, K2 = 4000 N/m, k_T = 500 N/m, mu_s/mu_d as given,
// square well of width 1e-4 m and depth K |g| m = 2 N/kg * m.
ContactLaw test_law(double mu_s, double mu_d, bool cohesion) {
  ContactLaw law;
  law.K1_N_m = 1000.0;
  law.K2_N_m = 4000.0;
  law.set_factor = 1.0 - law.K1_N_m / law.K2_N_m;
  law.friction = FrictionParams{500.0, mu_s, mu_d};
  law.cohesion = cohesion;
  law.cohesion_range_m = 1e-4;
  law.well_depth_per_kg_N_kg = 2.0;
  return law;
}

ContactInput test_input(double overlap_m, const Eigen::Vector3d& v_rel, double mass_kg) {
  ContactInput in;
  in.overlap_m = overlap_m;
  in.normal = Eigen::Vector3d::UnitZ();
  in.relative_velocity_m_s = v_rel;
  in.slip_dt_s = 1e-3;
  in.cohesion_mass_kg = mass_kg;
  return in;
}

TEST(ContactForce, PairOverlapAssemblesSpringFrictionAndCohesion) {
  // Particle–particle: the cohesion mass is the lighter particle's (0.1 kg -> F_c = 0.2 N).
  const ContactLaw law = test_law(0.5, 0.4, true);
  const ContactInput in = test_input(1e-4, Eigen::Vector3d(1e-3, 0.0, 5.0), pair_cohesion_mass(0.1, 0.3));
  const ContactForce f = contact_force(law, in, ContactHistory{});
  EXPECT_TRUE(f.acts);
  EXPECT_TRUE(f.touching);
  EXPECT_TRUE(f.cohesive);
  // F_N = K1 alpha = 0.1 N; slip ds = 1e-6 m along x (the normal part of v_rel is ignored):
  // T = -k_T ds = -5e-4 N, below mu_s F_N = 0.05 N: sticking.
  EXPECT_FALSE(f.history.sliding);
  EXPECT_NEAR(f.force_N.z(), 0.1 - 0.2, 1e-15);
  EXPECT_NEAR(f.force_N.x(), -5e-4, 1e-15);
  EXPECT_EQ(f.force_N.y(), 0.0);
  EXPECT_NEAR(f.torque_per_lever_N.y(), 5e-4, 1e-15);  // T x n = (-5e-4, 0, 0) x z
  EXPECT_EQ(f.history.max_overlap_m, 1e-4);
  EXPECT_NEAR(f.history.tangential_force_N.x(), -5e-4, 1e-15);
  // The very sub-laws it assembles.
  const NormalForce nf = latching_spring_force(1e-4, 0.0, law.K1_N_m, law.K2_N_m);
  EXPECT_EQ(f.force_N.z(), nf.force_N - square_well_cohesion_force(1e-4, 1e-4, 0.2));
}

TEST(ContactForce, WallContactSlipsAtTheDynamicLimit) {
  // Particle–wall: the cohesion mass is the particle's own; large slip -> sliding at mu_d F_N.
  const ContactLaw law = test_law(0.5, 0.4, true);
  const ContactInput in = test_input(2e-4, Eigen::Vector3d(0.0, 1.0, 0.0), 0.05);
  const ContactForce f = contact_force(law, in, ContactHistory{});
  EXPECT_TRUE(f.touching);
  EXPECT_TRUE(f.history.sliding);
  // F_N = 0.2 N (elastic part only), T = mu_d F_N = 0.08 N against the slip (-y).
  EXPECT_NEAR(f.force_N.y(), -0.4 * 0.2, 1e-15);
  EXPECT_NEAR(f.force_N.z(), 0.2 - 2.0 * 0.05, 1e-15);
  EXPECT_NEAR(f.history.tangential_force_N.norm(), 0.08, 1e-15);
  // Same slip from a sliding history with a smaller reverse increment: the spring unloads, sticks.
  const ContactInput back = test_input(2e-4, Eigen::Vector3d(0.0, -1e-2, 0.0), 0.05);
  const ContactForce g = contact_force(law, back, f.history);
  EXPECT_FALSE(g.history.sliding);
  EXPECT_NEAR(g.force_N.y(), -0.08 + 500.0 * 1e-5, 1e-15);
  EXPECT_EQ(g.history.max_overlap_m, 2e-4);
}

TEST(ContactForce, StickThenSlipFollowsTheStaticLimit) {
  const ContactLaw law = test_law(0.5, 0.4, false);
  ContactHistory h;
  // F_N = 0.1 N, static limit 0.05 N; slip increments of 6e-7 m load the spring by 3e-4 N a step
  // (k_T = 500 N/m): it sticks for 166 steps and slips at the 167th.
  int first_slip = -1;
  for (int k = 1; k <= 200 && first_slip < 0; ++k) {
    const ContactForce f = contact_force(law, test_input(1e-4, Eigen::Vector3d(6e-4, 0.0, 0.0), 0.0), h);
    if (!f.history.sliding) {
      EXPECT_NEAR(f.force_N.x(), -3e-4 * k, 1e-12);
    }
    h = f.history;
    if (h.sliding) first_slip = k;
  }
  EXPECT_EQ(first_slip, 167);
  EXPECT_NEAR(h.tangential_force_N.x(), -0.4 * 0.1, 1e-15);
}

TEST(ContactForce, CohesionInsideTheWellOnlyWhenApart) {
  const ContactLaw law = test_law(0.5, 0.4, true);
  const ContactHistory loaded{Eigen::Vector3d(0.01, 0.0, 0.0), 3e-4, true};
  // Gap of 5e-5 m inside the 1e-4 m well: pulls with K |g| m = 0.2 N along -n, history reset.
  const ContactForce in_well = contact_force(law, test_input(-5e-5, Eigen::Vector3d::Zero(), 0.1), loaded);
  EXPECT_TRUE(in_well.acts);
  EXPECT_FALSE(in_well.touching);
  EXPECT_TRUE(in_well.cohesive);
  EXPECT_EQ(in_well.force_N, Eigen::Vector3d(0.0, 0.0, -0.2));
  EXPECT_EQ(in_well.torque_per_lever_N, Eigen::Vector3d::Zero());
  EXPECT_EQ(in_well.history.max_overlap_m, 0.0);
  EXPECT_EQ(in_well.history.tangential_force_N, Eigen::Vector3d::Zero());
  EXPECT_FALSE(in_well.history.sliding);
  // Beyond the well: no force at all.
  const ContactForce beyond = contact_force(law, test_input(-2e-4, Eigen::Vector3d::Zero(), 0.1), loaded);
  EXPECT_FALSE(beyond.acts);
  EXPECT_FALSE(beyond.cohesive);
  EXPECT_EQ(beyond.force_N, Eigen::Vector3d::Zero());
  // Without cohesion a gap inside the would-be well does nothing either.
  const ContactForce dry = contact_force(test_law(0.5, 0.4, false), test_input(-5e-5, Eigen::Vector3d::Zero(), 0.1), loaded);
  EXPECT_FALSE(dry.acts);
  EXPECT_EQ(dry.history.max_overlap_m, 0.0);
}

TEST(ContactForce, LatchingHistoryCarriesThePermanentSet) {
  // Load to 4e-4 m, unload to 3.5e-4 m: K2 line with alpha0 = 4e-4 (1 - 1/4) = 3e-4 m -> 0.2 N.
  const ContactLaw law = test_law(0.5, 0.4, false);
  const ContactForce loaded = contact_force(law, test_input(4e-4, Eigen::Vector3d::Zero(), 0.0), ContactHistory{});
  EXPECT_NEAR(loaded.force_N.z(), 0.4, 1e-15);
  const ContactForce unloaded = contact_force(law, test_input(3.5e-4, Eigen::Vector3d::Zero(), 0.0), loaded.history);
  EXPECT_NEAR(unloaded.force_N.z(), 4000.0 * (3.5e-4 - 3e-4), 1e-14);
  EXPECT_EQ(unloaded.history.max_overlap_m, 4e-4);
}

TEST(MaterialValidation, AcceptsDefaults) { EXPECT_NO_THROW(validate(Material{})); }

TEST(MaterialValidation, RejectsBadFieldsNamingThem) {
  auto expect_bad = [](Material m, const char* field, const char* value) {
    try {
      validate(m);
      ADD_FAILURE() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), AllOf(HasSubstr(std::string("material.") + field), HasSubstr(value)));
    }
  };
  Material m;
  m.K1_N_m = -5.0;
  expect_bad(m, "K1_N_m", "-5");
  m = Material{};
  m.restitution = 0.0;
  expect_bad(m, "restitution", "(0, 1]");
  m.restitution = 1.5;
  expect_bad(m, "restitution", "1.5");
  m = Material{};
  m.mu_s_pp = 0.3;
  m.mu_d_pp = 0.4;
  expect_bad(m, "mu_d_pp", "mu_s_pp");
  m = Material{};
  m.mu_s_pw = 0.2;
  m.mu_d_pw = 0.25;
  expect_bad(m, "mu_d_pw", "mu_s_pw");
  m = Material{};
  m.bond_number = -1.0;
  expect_bad(m, "bond_number", "-1");
  m = Material{};
  m.density_kg_m3 = 0.0;
  expect_bad(m, "density_kg_m3", ">");
  m = Material{};
  m.tangential_stiffness_ratio = 0.0;
  expect_bad(m, "tangential_stiffness_ratio", "(0, 1]");
}

TEST(Timestep, ContactDurationAndCriticalStep) {
  const double K1 = 2000.0, K2 = 8000.0, m = 1e-5;
  EXPECT_NEAR(contact_duration(K1, K2, m), 0.5 * std::numbers::pi * (std::sqrt(m / K1) + std::sqrt(m / K2)), 1e-18);
  EXPECT_NEAR(critical_timestep(K1, K2, m), std::numbers::pi * std::sqrt(0.5 * m / K2), 1e-18);
  EXPECT_LE(critical_timestep(K1, K2, m), contact_duration(K1, K2, 0.5 * m));
  EXPECT_THROW(critical_timestep(0.0, K2, m), std::invalid_argument);
  EXPECT_THROW(critical_timestep(K1, K2, -1.0), std::invalid_argument);
}

TEST(SizeDistribution, Monodisperse) {
  const auto r = sample_radii(SizeDistribution{}, 10, 1);
  for (double ri : r) EXPECT_EQ(ri, 1e-3);
}

TEST(SizeDistribution, UniformBoundsMeanAndDeterminism) {
  SizeDistribution d;
  d.kind = SizeDistributionKind::uniform;
  d.min_diameter_m = 1e-3;
  d.max_diameter_m = 3e-3;
  const auto r = sample_radii(d, 20000, 42);
  double mean = 0.0;
  for (double ri : r) {
    EXPECT_GE(2 * ri, 1e-3);
    EXPECT_LT(2 * ri, 3e-3);
    mean += 2 * ri / double(r.size());
  }
  // Mean of U(1, 3) mm is 2 mm; SD of the mean = (2/sqrt(12))/sqrt(20000) mm = 4.1e-6 m.
  EXPECT_NEAR(mean, 2e-3, 2e-5);
  EXPECT_EQ(r, sample_radii(d, 20000, 42));
  EXPECT_NE(r, sample_radii(d, 20000, 43));
}

TEST(SizeDistribution, LognormalMedianAndTruncation) {
  SizeDistribution d;
  d.kind = SizeDistributionKind::lognormal;
  d.diameter_m = 2e-3;
  d.geometric_std = 1.3;
  d.min_diameter_m = 1.5e-3;
  d.max_diameter_m = 3e-3;
  auto r = sample_radii(d, 20001, 7);
  for (double ri : r) {
    EXPECT_GE(2 * ri, 1.5e-3);
    EXPECT_LE(2 * ri, 3e-3);
  }
  // Truncation [0.75, 1.5] x median cuts ln sigma units -1.096 and +1.545: the truncated median
  // is exp(mu + sigma * z50) with z50 the median of the truncated normal.
  std::nth_element(r.begin(), r.begin() + 10000, r.end());
  const double s = std::log(1.3);
  const double za = std::log(0.75) / s, zb = std::log(1.5) / s;
  auto Phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  const double target = 0.5 * (Phi(za) + Phi(zb));
  double lo = za, hi = zb;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (Phi(mid) < target ? lo : hi) = mid;
  }
  EXPECT_NEAR(2 * r[10000], 2e-3 * std::exp(s * lo), 2e-5);
}

TEST(SizeDistribution, ValidationNamesFields) {
  SizeDistribution d;
  d.kind = SizeDistributionKind::uniform;
  d.min_diameter_m = 2e-3;
  d.max_diameter_m = 1e-3;
  EXPECT_THAT([&] { validate(d); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("size_distribution.max_diameter_m")));
  d = SizeDistribution{};
  d.diameter_m = -1.0;
  EXPECT_THAT([&] { validate(d); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("size_distribution.diameter_m")));
  d = SizeDistribution{};
  d.kind = SizeDistributionKind::lognormal;
  d.geometric_std = 1.0;
  EXPECT_THAT([&] { validate(d); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("size_distribution.geometric_std")));
}

}  // namespace
}  // namespace vgdr::particles
