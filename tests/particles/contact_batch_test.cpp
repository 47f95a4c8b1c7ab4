// The batched contact law (particles/contact_batch.h) against contact_force: on random particle pairs
// covering every branch of the law (apart / in the cohesion well / touching, loading and unloading,
// sticking and sliding, a stored force that is zero, nearly in the plane, tilted or normal to the new
// plane), each batch contact's force, torque lever, history and flags equal, bit for bit, what the
// pair loop computes for that contact with contact_force. And the gather that fills a batch from the
// particle arrays and the list's histories.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>
#include <vector>

#include "particles/contact_batch.h"
#include "particles/contact_laws.h"

namespace vgdr::particles {
namespace {

// One random pair, in the pair loop's terms.
struct Pair {
  Eigen::Vector3d d, vij, wi, wj, history_force;
  double ri, rj, cohesion_mass, history_max;
  bool history_sliding;
};

// The pair loop's evaluation of one contact, as written before the batch existed.
struct Reference {
  ContactForce cf;
  double ai, aj, overlap;
};
Reference reference(const ContactLaw& law, double dt, const Pair& p) {
  const double dist = std::sqrt(p.d.squaredNorm());
  ContactInput in;
  in.overlap_m = (p.ri + p.rj) - dist;
  in.normal = p.d * (1.0 / dist);
  in.slip_dt_s = dt;
  in.cohesion_mass_kg = p.cohesion_mass;
  double ai = 0.0, aj = 0.0;
  if (in.overlap_m > 0.0) {
    ai = p.ri - 0.5 * in.overlap_m;
    aj = p.rj - 0.5 * in.overlap_m;
    in.relative_velocity_m_s = p.vij - (ai * p.wi + aj * p.wj).cross(in.normal);
  }
  return {contact_force(law, in, ContactHistory{p.history_force, p.history_max, p.history_sliding}), ai, aj,
          in.overlap_m};
}

Pair random_pair(std::mt19937_64& rng, double range_m) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  Pair p;
  p.ri = 1e-3 * (0.8 + 0.4 * unit(rng));
  p.rj = 1e-3 * (0.8 + 0.4 * unit(rng));
  const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
  // Separation: overlapping by up to 2 % of a diameter, or apart inside (or just outside) the well.
  const double gap = unit(rng) < 0.7 ? -0.04e-3 * unit(rng) : (range_m + 1e-6) * unit(rng);
  p.d = dir * (p.ri + p.rj + gap);
  p.vij = 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  p.wi = 50.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  p.wj = 50.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  p.cohesion_mass = 1e-5 * (0.5 + unit(rng));
  const double kind = unit(rng);
  const Eigen::Vector3d tangent = dir.cross(Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
  // Stored forces up to 0.05 N against F_N <= K1 x 0.04 mm = 0.08 N: both sticking and sliding.
  const double scale = 0.05 * unit(rng);
  if (kind < 0.15) p.history_force = Eigen::Vector3d::Zero();                       // new contact
  else if (kind < 0.55) p.history_force = scale * (tangent + 1e-5 * u(rng) * dir);  // series rescale
  else if (kind < 0.9) p.history_force = scale * (tangent + 0.3 * u(rng) * dir);    // exact rescale
  else p.history_force = scale * dir;                                                // normal: lost
  p.history_max = unit(rng) < 0.5 ? 0.0 : 0.03e-3 * unit(rng);  // loading or unloading
  p.history_sliding = unit(rng) < 0.3;
  return p;
}

bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

void expect_batch_equals_reference(const ContactLaw& law, double range_m, std::uint64_t seed) {
  const double dt = 1e-5;
  std::mt19937_64 rng(seed);
  std::size_t slid = 0, stuck = 0, apart = 0, acting_apart = 0;
  for (int round = 0; round < 40; ++round) {
    ContactBatch b;
    std::vector<Pair> pairs;
    b.count = ContactBatch::kCapacity - static_cast<std::size_t>(round % 7);  // full and partly full batches
    for (std::size_t e = 0; e < b.count; ++e) {
      const Pair p = random_pair(rng, range_m);
      pairs.push_back(p);
      b.dx[e] = p.d.x(); b.dy[e] = p.d.y(); b.dz[e] = p.d.z(); b.r2[e] = p.d.squaredNorm();
      b.ri[e] = p.ri; b.rj[e] = p.rj;
      b.vx[e] = p.vij.x(); b.vy[e] = p.vij.y(); b.vz[e] = p.vij.z();
      b.wix[e] = p.wi.x(); b.wiy[e] = p.wi.y(); b.wiz[e] = p.wi.z();
      b.wjx[e] = p.wj.x(); b.wjy[e] = p.wj.y(); b.wjz[e] = p.wj.z();
      b.cohesion_mass[e] = p.cohesion_mass;
      b.htx[e] = p.history_force.x(); b.hty[e] = p.history_force.y(); b.htz[e] = p.history_force.z();
      b.hmax[e] = p.history_max;
      b.hsliding[e] = p.history_sliding ? 1.0 : 0.0;
    }
    evaluate_contact_batch(law, dt, b);
    for (std::size_t e = 0; e < b.count; ++e) {
      const Reference r = reference(law, dt, pairs[e]);
      const ContactForce& cf = r.cf;
      const double got[] = {b.fx[e], b.fy[e], b.fz[e], b.tux[e], b.tuy[e], b.tuz[e], b.htx[e], b.hty[e],
                            b.htz[e], b.hmax[e], b.ai[e], b.aj[e], b.overlap[e]};
      const double want[] = {cf.force_N.x(), cf.force_N.y(), cf.force_N.z(), cf.torque_per_lever_N.x(),
                             cf.torque_per_lever_N.y(), cf.torque_per_lever_N.z(), cf.history.tangential_force_N.x(),
                             cf.history.tangential_force_N.y(), cf.history.tangential_force_N.z(),
                             cf.history.max_overlap_m, r.ai, r.aj, r.overlap};
      for (std::size_t q = 0; q < std::size(got); ++q) {
        ASSERT_TRUE(same(got[q], want[q])) << "round " << round << " contact " << e << " field " << q << ": "
                                           << got[q] << " vs " << want[q];
      }
      ASSERT_EQ(b.hsliding[e] != 0.0, cf.history.sliding) << "round " << round << " contact " << e;
      ASSERT_EQ(b.acts[e] != 0.0, cf.acts);
      ASSERT_EQ(b.touching[e] != 0.0, cf.touching);
      ASSERT_EQ(b.cohesive[e] != 0.0, cf.cohesive);
      slid += cf.touching && cf.history.sliding ? 1u : 0u;
      stuck += cf.touching && !cf.history.sliding ? 1u : 0u;
      apart += cf.touching ? 0u : 1u;
      acting_apart += !cf.touching && cf.acts ? 1u : 0u;
    }
  }
  // The random pairs reach every outcome of the law.
  EXPECT_GT(slid, 20u);
  EXPECT_GT(stuck, 20u);
  EXPECT_GT(apart, 20u);
  if (law.cohesion && range_m > 0.0) {
    EXPECT_GT(acting_apart, 20u);
  }
}

ContactLaw test_law(bool cohesion, double range_m) {
  ContactLaw law;
  law.K1_N_m = 2000.0;
  law.K2_N_m = 2000.0 / (0.6 * 0.6);
  law.set_factor = 1.0 - law.K1_N_m / law.K2_N_m;
  law.friction = FrictionParams{2000.0 * 2.0 / 7.0, 0.5, 0.4};
  law.cohesion = cohesion;
  law.cohesion_range_m = range_m;
  law.well_depth_per_kg_N_kg = 60.0 * 9.80665;
  return law;
}

TEST(ContactBatch, EqualsContactForceBitForBitWithoutCohesion) {
  expect_batch_equals_reference(test_law(false, 0.0), 0.0, 1);
}

TEST(ContactBatch, EqualsContactForceBitForBitWithCohesionInContact) {
  expect_batch_equals_reference(test_law(true, 0.0), 0.0, 2);
}

TEST(ContactBatch, EqualsContactForceBitForBitWithACohesionRange) {
  expect_batch_equals_reference(test_law(true, 0.1e-3), 0.1e-3, 3);
}

// gather_contact_batch copies, for each contact e, the values of its particles i[e], j[e] and list
// entry k[e]: v_i - v_j, w_i, w_j, the smaller mass (cohesive) or 0, the history and the sliding flag;
// it leaves the geometry and every other contact alone.
TEST(ContactBatch, GatherCopiesEachContactsParticleAndListEntryValues) {
  const std::size_t particles = 7, entries = 9;
  std::vector<double> v[7];  // vx vy vz wx wy wz mass
  for (int a = 0; a < 7; ++a)
    for (std::size_t p = 0; p < particles; ++p) v[a].push_back(100.0 * a + static_cast<double>(p) + 0.25);
  std::vector<PairListHistory> hist;
  std::vector<std::uint8_t> sliding;
  for (std::size_t k = 0; k < entries; ++k) {
    const double q = static_cast<double>(k);
    hist.push_back(PairListHistory{-q, 10.0 + q, 20.0 + q, 1e-6 * q});
    sliding.push_back(static_cast<std::uint8_t>(k % 3 == 0 ? 1 : 0));
  }
  const std::uint32_t i[] = {0, 0, 3, 6, 2}, j[] = {1, 5, 4, 2, 6}, k[] = {8, 0, 3, 5, 1};
  for (const bool cohesive : {false, true}) {
    ContactBatch b;
    b.count = 5;
    b.dx[0] = 1.5;  // the caller's geometry stays
    b.vx[5] = 42.0;  // so does everything beyond count
    const PairGatherSource src{v[0].data(), v[1].data(), v[2].data(), v[3].data(), v[4].data(), v[5].data(),
                               v[6].data(), hist.data(), sliding.data(), cohesive};
    gather_contact_batch(src, i, j, k, b);
    for (std::size_t e = 0; e < 5; ++e) {
      EXPECT_EQ(b.vx[e], v[0][i[e]] - v[0][j[e]]);
      EXPECT_EQ(b.vy[e], v[1][i[e]] - v[1][j[e]]);
      EXPECT_EQ(b.vz[e], v[2][i[e]] - v[2][j[e]]);
      EXPECT_EQ(b.wix[e], v[3][i[e]]);
      EXPECT_EQ(b.wiy[e], v[4][i[e]]);
      EXPECT_EQ(b.wiz[e], v[5][i[e]]);
      EXPECT_EQ(b.wjx[e], v[3][j[e]]);
      EXPECT_EQ(b.wjy[e], v[4][j[e]]);
      EXPECT_EQ(b.wjz[e], v[5][j[e]]);
      EXPECT_EQ(b.cohesion_mass[e], cohesive ? std::min(v[6][i[e]], v[6][j[e]]) : 0.0);
      EXPECT_EQ(b.htx[e], hist[k[e]].tx);
      EXPECT_EQ(b.hty[e], hist[k[e]].ty);
      EXPECT_EQ(b.htz[e], hist[k[e]].tz);
      EXPECT_EQ(b.hmax[e], hist[k[e]].max_overlap_m);
      EXPECT_EQ(b.hsliding[e], sliding[k[e]] != 0 ? 1.0 : 0.0);
    }
    EXPECT_EQ(b.dx[0], 1.5);
    EXPECT_EQ(b.vx[5], 42.0);
  }
}

}  // namespace
}  // namespace vgdr::particles
