// Engine behaviour: K = 0 bit-identity, determinism, checkpoint/restart, neighbour-list completeness,
// history carried across rebuilds, energy conservation, periodic y, wall loads, diagnostics, errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "particles/dem.h"
#include "particles/neighbor_list.h"
#include "particles/size_distribution.h"
#include "tests/particles/dem_test_support.h"

namespace vgdr::particles {
namespace {

using ::testing::HasSubstr;
using testing::Plane;
using testing::PlaneWalls;

constexpr double kR = 1e-3, kRho = 2500.0;

// Closed box [-h, h]^3 of planes with inward normals.
PlaneWalls box(double h) {
  std::vector<Plane> planes;
  for (int a = 0; a < 3; ++a)
    for (int s : {-1, 1}) {
      Plane p;
      p.point_m = Eigen::Vector3d::Zero();
      p.point_m[a] = s * h;
      p.normal = Eigen::Vector3d::Zero();
      p.normal[a] = -s;
      planes.push_back(p);
    }
  return PlaneWalls(planes);
}

// n^3 polydisperse spheres on a jittered lattice in a box of half-width h, random velocities.
ParticleState lattice(int n, double spacing, std::uint64_t seed, double speed = 0.2) {
  Rng rng(seed);
  ParticleState ps;
  const double off = -0.5 * spacing * (n - 1);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        // One draw per statement, in the order GCC evaluated the former one-call form (a call's
        // arguments are unsequenced; Clang took them in the other order and made another bed).
        const double jz = rng.uniform(-1e-4, 1e-4), jy = rng.uniform(-1e-4, 1e-4), jx = rng.uniform(-1e-4, 1e-4);
        const double vx = rng.uniform(-speed, speed), vy = rng.uniform(-speed, speed), vz = rng.uniform(-speed, speed);
        const double r = kR * rng.uniform(0.9, 1.0);
        ps.add({off + i * spacing + jx, off + j * spacing + jy, off + k * spacing + jz}, r, kRho, {vx, vy, vz});
      }
  return ps;
}

Material frictional_cohesive(double bond, double range) {
  Material m;
  m.K1_N_m = 1e4;
  m.restitution = 0.6;
  m.mu_s_pp = 0.5;
  m.mu_d_pp = 0.4;
  m.mu_s_pw = 0.4;
  m.mu_d_pw = 0.3;
  m.bond_number = bond;
  m.cohesion_range_m = range;
  return m;
}

DemParams box_params(double h, int threads) {
  DemParams p;
  p.timestep_s = 2e-6;
  p.domain_lo_m = Eigen::Vector3d::Constant(-h - 1e-3);
  p.domain_hi_m = Eigen::Vector3d::Constant(h + 1e-3);
  p.num_threads = threads;
  return p;
}

TEST(DemEngine, ZeroBondNumberIsBitIdenticalToTheNonCohesivePath) {
  const double h = 6e-3;
  PlaneWalls walls_a = box(h), walls_b = box(h);
  DemParams pa = box_params(h, 1), pb = pa;
  pb.force_cohesive_kernel = true;
  const Material m = frictional_cohesive(0.0, 0.3 * kR * 0.9);
  DemEngine a(m, pa, lattice(5, 2.2e-3, 11)), b(m, pb, lattice(5, 2.2e-3, 11));
  std::size_t contacts = 0;
  for (int block = 0; block < 30; ++block) {
    a.run(100, walls_a);
    b.run(100, walls_b);
    contacts += a.contact_diagnostics().pair_contacts + a.contact_diagnostics().wall_contacts;
  }
  EXPECT_GT(contacts, 30u);
  EXPECT_EQ(a.state_hash(), b.state_hash());
  EXPECT_EQ(a.particles().x, b.particles().x);
  EXPECT_EQ(a.particles().wz, b.particles().wz);
}

TEST(DemEngine, DeterministicForAFixedThreadCount) {
  const double h = 6e-3;
  for (int threads : {1, 2}) {
    PlaneWalls w1 = box(h), w2 = box(h);
    DemEngine a(frictional_cohesive(20.0, 1e-4), box_params(h, threads), lattice(5, 2.2e-3, 3));
    DemEngine b(frictional_cohesive(20.0, 1e-4), box_params(h, threads), lattice(5, 2.2e-3, 3));
    a.run(2000, w1);
    b.run(2000, w2);
    EXPECT_EQ(a.state_hash(), b.state_hash()) << threads << " threads";
  }
  // 1 vs 2 chunks differ only by summation order: the trajectories agree closely over a short run.
  PlaneWalls w1 = box(h), w2 = box(h);
  DemEngine a(frictional_cohesive(20.0, 1e-4), box_params(h, 1), lattice(5, 2.2e-3, 3));
  DemEngine b(frictional_cohesive(20.0, 1e-4), box_params(h, 2), lattice(5, 2.2e-3, 3));
  a.run(300, w1);
  b.run(300, w2);
  ASSERT_EQ(a.particles().id, b.particles().id);
  for (std::size_t i = 0; i < a.particles().size(); ++i)
    EXPECT_NEAR(a.particles().x[i], b.particles().x[i], 1e-12);
}

TEST(DemEngine, DeterministicWithRealThreads) {
  // 1331 particles >= 512 per chunk: the two chunks really run on two OpenMP threads.
  const double h = 13e-3;
  PlaneWalls w1 = box(h), w2 = box(h);
  DemEngine a(frictional_cohesive(20.0, 1e-4), box_params(h, 2), lattice(11, 2.05e-3, 3, 1.5));
  DemEngine b(frictional_cohesive(20.0, 1e-4), box_params(h, 2), lattice(11, 2.05e-3, 3, 1.5));
  ASSERT_EQ(a.threads_in_use(), 2);
  std::size_t contacts = 0;
  for (int s = 0; s < 40; ++s) {  // few steps: on a loaded machine each OpenMP fork/join can wait
    a.step(w1);
    b.step(w2);
    contacts += a.contact_diagnostics().pair_contacts + a.contact_diagnostics().wall_contacts;
  }
  EXPECT_GT(contacts, 100u);
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

TEST(DemEngine, RemovingParticlesKeepsSurvivingContacts) {
  const double h = 6e-3;
  PlaneWalls walls = box(h);
  DemEngine eng(frictional_cohesive(20.0, 0.0), box_params(h, 1), lattice(5, 2.2e-3, 3));
  eng.run(1500, walls);
  std::vector<std::uint8_t> keep(eng.particles().size());
  for (std::size_t i = 0; i < keep.size(); ++i) keep[i] = eng.particles().z[i] < 0.0 ? 1 : 0;
  const std::size_t kept = static_cast<std::size_t>(std::count(keep.begin(), keep.end(), 1));
  eng.remove_particles(keep);
  ASSERT_EQ(eng.particles().size(), kept);
  for (std::size_t i = 0; i < kept; ++i) EXPECT_LT(eng.particles().z[i], 0.0);
  eng.run(500, walls);
  EXPECT_EQ(eng.particles().size(), kept);
  EXPECT_LT(eng.peak_overlap_over_diameter(), 0.05);
}

TEST(DemEngine, CheckpointRestartContinuesBitIdentically) {
  const double h = 6e-3;
  PlaneWalls w1 = box(h);
  DemEngine a(frictional_cohesive(30.0, 1e-4), box_params(h, 2), lattice(5, 2.2e-3, 8));
  a.run(700, w1);
  std::stringstream buf;
  a.save(buf);
  a.run(700, w1);
  PlaneWalls w2 = box(h);
  DemEngine b = DemEngine::load(buf);
  EXPECT_EQ(b.step_count(), 700u);
  b.run(700, w2);
  EXPECT_EQ(a.state_hash(), b.state_hash());
  EXPECT_EQ(a.particles().z, b.particles().z);
  EXPECT_EQ(a.neighbor_list_builds(), b.neighbor_list_builds());
}

// wall_touches() lists exactly the overlapping wall contacts of the last step (not the gap contacts of
// the cohesion range), in (particle, wall) order, and a loaded engine lists the same ones.
TEST(DemEngine, WallTouchesAreTheOverlappingWallContactsAndSurviveACheckpoint) {
  const double h = 6e-3;
  PlaneWalls walls = box(h);
  // The 5^3 lattice falls onto the floor; its outer columns hover about 0.6 mm from the side walls,
  // inside the 0.8 mm cohesion range.
  DemEngine a(frictional_cohesive(30.0, 8e-4), box_params(h, 1), lattice(5, 2.2e-3, 5, 0.05));
  a.run(40000, walls);  // 80 ms
  std::vector<WallContact> contacts;
  walls.find_contacts(a.particles(), a.material().cohesion_range_m, contacts);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> expected;
  std::size_t gaps = 0;
  for (const auto& c : contacts) {
    if (c.overlap_m > 0.0) expected.emplace_back(c.particle, c.wall);
    else ++gaps;
  }
  std::sort(expected.begin(), expected.end());
  const std::vector<WallTouch> touches = a.wall_touches();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> got;
  for (const auto& t : touches) got.emplace_back(t.particle, t.wall);
  ASSERT_GT(expected.size(), 4u);  // the bed rests on the floor
  EXPECT_GT(gaps, 0u);              // and some particles hover inside the cohesion range
  EXPECT_EQ(got, expected);
  EXPECT_TRUE(std::is_sorted(got.begin(), got.end()));
  std::stringstream buf;
  a.save(buf);
  const DemEngine b = DemEngine::load(buf);
  const std::vector<WallTouch> loaded = b.wall_touches();
  ASSERT_EQ(loaded.size(), touches.size());
  for (std::size_t k = 0; k < touches.size(); ++k) {
    EXPECT_EQ(loaded[k].particle, touches[k].particle);
    EXPECT_EQ(loaded[k].wall, touches[k].wall);
    EXPECT_EQ(loaded[k].sliding, touches[k].sliding);
  }
}

// A bed moved rigidly together with its walls (a small tilt about y and a shift, like the rig's start
// pose; gravity off so that the moved system is exactly the turned one) continues as the turned image
// of the unmoved bed: same contacts, same overlaps, turned velocities and wall loads.
TEST(DemEngine, MovingRigidlyWithTheWallsContinuesAsTheTurnedImage) {
  const double h = 6e-3;
  DemParams prm = box_params(h, 1);
  prm.gravity_m_s2 = Eigen::Vector3d::Zero();
  prm.domain_lo_m -= Eigen::Vector3d::Constant(1e-3);
  prm.domain_hi_m += Eigen::Vector3d::Constant(1e-3);
  PlaneWalls wa = box(h);
  DemEngine a(frictional_cohesive(20.0, 1e-4), prm, lattice(5, 1.95e-3, 11, 0.5));
  a.run(3000, wa);  // contacts with histories, some at the walls
  DemEngine b = a;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2e-3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t(8e-5, 0.0, -3e-5);
  PlaneWalls wb = box(h);
  for (Plane& pl : wb.planes()) {
    pl.point_m = R * pl.point_m + t;
    pl.normal = R * pl.normal;
  }
  b.move_rigidly(R, t);
  ASSERT_GT(a.contact_diagnostics().pair_contacts, 4u);
  EXPECT_EQ(b.wall_touches().size(), a.wall_touches().size());
  a.run(1500, wa);
  b.run(1500, wb);
  const auto& pa = a.particles();
  const auto& pb = b.particles();
  ASSERT_EQ(pa.size(), pb.size());
  std::vector<std::size_t> b_of_id(pb.size());
  for (std::size_t k = 0; k < pb.size(); ++k) b_of_id[pb.id[k]] = k;
  double dx = 0.0, dv = 0.0;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const std::size_t k = b_of_id[pa.id[i]];
    dx = std::max(dx, (R * pa.position(i) + t - pb.position(k)).norm());
    dv = std::max(dv, (R * pa.velocity(i) - pb.velocity(k)).norm());
  }
  EXPECT_LT(dx, 1e-12);  // m, after 3 ms more of colliding, rubbing, cohesive grains
  EXPECT_LT(dv, 1e-9);   // m/s (speeds ~0.1 m/s)
  EXPECT_NEAR(b.peak_overlap_over_diameter(), a.peak_overlap_over_diameter(), 1e-9);
  EXPECT_EQ(b.contact_diagnostics().pair_contacts, a.contact_diagnostics().pair_contacts);
  EXPECT_EQ(b.contact_diagnostics().wall_contacts, a.contact_diagnostics().wall_contacts);
  // The wall loads summed over all 6 ms (those before the move carried along by it).
  ASSERT_EQ(a.accumulated_wall_loads().size(), b.accumulated_wall_loads().size());
  double largest_N = 0.0;
  for (const WallLoad& l : a.accumulated_wall_loads()) largest_N = std::max(largest_N, l.force_N.norm());
  ASSERT_GT(largest_N, 0.0) << "the grains hit the walls";
  for (std::size_t w = 0; w < a.accumulated_wall_loads().size(); ++w) {
    const WallLoad& la = a.accumulated_wall_loads()[w];
    const WallLoad& lb = b.accumulated_wall_loads()[w];
    EXPECT_LT((R * la.force_N - lb.force_N).norm(), 1e-9 * (1.0 + la.force_N.norm())) << "wall " << w;
    const Eigen::Vector3d m_moved = R * la.moment_origin_N_m + t.cross(R * la.force_N);
    EXPECT_LT((m_moved - lb.moment_origin_N_m).norm(), 1e-9 * (1.0 + la.moment_origin_N_m.norm())) << "wall " << w;
  }
}

TEST(DemEngine, MoveRigidlyRefusesABadMotionAndAnEscapeAndThenChangesNothing) {
  const double h = 6e-3;
  PlaneWalls walls = box(h);
  DemEngine eng(frictional_cohesive(0.0, 0.0), box_params(h, 1), lattice(3, 2.2e-3, 4));
  eng.run(100, walls);
  const std::uint64_t before = eng.state_hash();
  Eigen::Matrix3d sheared = Eigen::Matrix3d::Identity();
  sheared(0, 2) = 1e-3;
  EXPECT_THAT([&] { eng.move_rigidly(sheared, Eigen::Vector3d::Zero()); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("orthonormal")));
  EXPECT_THAT([&] { eng.move_rigidly(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, 1.0)); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("would leave the domain")));
  EXPECT_EQ(eng.state_hash(), before);
  DemParams periodic = box_params(h, 1);
  periodic.periodic_y = true;
  DemEngine slice(frictional_cohesive(0.0, 0.0), periodic, lattice(3, 2.2e-3, 4));
  const Eigen::Matrix3d about_x = Eigen::AngleAxisd(1e-3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_THAT([&] { slice.move_rigidly(about_x, Eigen::Vector3d::Zero()); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("periodic slice")));
  EXPECT_NO_THROW(slice.move_rigidly(Eigen::AngleAxisd(1e-3, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                                     Eigen::Vector3d(1e-5, 0.0, 0.0)));
}

TEST(DemEngine, LoadRejectsForeignData) {
  std::stringstream junk("not a checkpoint at all");
  EXPECT_THROW(DemEngine::load(junk), std::runtime_error);
  const double h = 6e-3;
  DemEngine a(frictional_cohesive(0.0, 0.0), box_params(h, 1), lattice(2, 2.2e-3, 8));
  std::stringstream buf;
  a.save(buf);
  std::string s = buf.str();
  s.resize(s.size() / 2);
  std::stringstream cut(s);
  EXPECT_THAT([&] { DemEngine::load(cut); }, ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("truncated")));
}

TEST(DemEngine, NeighbourListFindsEveryOverlappingPair) {
  const double h = 6e-3;
  PlaneWalls walls = box(h);
  Material m = frictional_cohesive(10.0, 2e-4);
  DemEngine eng(m, box_params(h, 2), lattice(6, 1.95e-3, 21, 0.5));
  for (int s = 0; s < 400; ++s) {
    eng.step(walls);
    if (s % 50 != 49) continue;
    const auto& p = eng.particles();
    std::size_t overlapping = 0, in_well = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const double d = (p.position(i) - p.position(j)).norm();
        overlapping += d < p.radius[i] + p.radius[j];
        in_well += d < p.radius[i] + p.radius[j] + m.cohesion_range_m;
      }
    EXPECT_EQ(eng.contact_diagnostics().pair_contacts, overlapping);
    EXPECT_EQ(eng.contact_diagnostics().cohesive_pair_contacts, in_well);
    EXPECT_GT(overlapping, 20u);
  }
  EXPECT_GT(eng.neighbor_list_builds(), 2u);
}

TEST(DemEngine, NeighbourListDoesNotDependOnTheThreadsThatBuildIt) {
  // A jittered lattice of 1331 spheres, periodic in y and not: the rows built in 2 or 3 parts on
  // OpenMP threads are the list built on one, entry for entry.
  const ParticleState p = lattice(11, 2.05e-3, 7, 1.5);
  for (bool periodic : {false, true}) {
    CellGrid grid;
    grid.configure(Eigen::Vector3d::Constant(-13e-3), Eigen::Vector3d::Constant(13e-3), 2.6e-3, periodic);
    HalfNeighborList one;
    build_half_list(p, grid, 0.5e-3, one, 1);
    ASSERT_GT(one.pair_count(), 2 * p.size());
    for (int threads : {2, 3}) {
      HalfNeighborList many;
      build_half_list(p, grid, 0.5e-3, many, threads);
      EXPECT_EQ(many.offsets, one.offsets) << threads << " threads, periodic " << periodic;
      EXPECT_EQ(many.neighbors, one.neighbors) << threads << " threads, periodic " << periodic;
    }
  }
}

// A cohesive sliding-and-sticking pair on a frictionless floor: histories must survive rebuilds.
// A tiny skin rebuilds (and re-sorts) every few steps; a big skin never does; same physics.
TEST(DemEngine, ContactHistoryCarriedAcrossRebuilds) {
  auto run = [](double skin, std::size_t& builds) {
    Material m = frictional_cohesive(5.0, 0.0);
    m.mu_s_pw = m.mu_d_pw = 0.0;
    DemParams prm = box_params(0.02, 1);
    prm.skin_m = skin;  // big skin: cell 7 mm, no rebuild while the pair moves < 2.5 mm
    const double mass = sphere_mass(kR, kRho);
    const double a_floor = (1.0 + 5.0) * mass * kStandardGravity_m_s2 / m.K1_N_m;
    const double a_pair = 5.0 * mass * kStandardGravity_m_s2 / m.K1_N_m;
    ParticleState ps;
    ps.add({-kR + 0.5 * a_pair, 0, kR - a_floor}, kR, kRho, {0, 0.05, 0});
    ps.add({kR - 0.5 * a_pair, 0, kR - a_floor}, kR, kRho, {0, -0.05, 0});
    DemEngine eng(m, prm, ps);
    PlaneWalls floor({Plane{}});
    eng.run(20000, floor);
    builds = eng.neighbor_list_builds();
    const auto& p = eng.particles();
    const std::size_t a = p.id[0] == 0 ? 0 : 1;
    return Eigen::Vector3d(p.position(a) - p.position(1 - a));
  };
  std::size_t builds_small = 0, builds_big = 0;
  const Eigen::Vector3d d_small = run(2e-6, builds_small), d_big = run(5e-3, builds_big);
  EXPECT_GT(builds_small, 100u);
  EXPECT_EQ(builds_big, 1u);
  EXPECT_LT((d_small - d_big).norm(), 1e-13);
  // The pair stuck together and rotates: separation stays 2R - alpha, not flying apart.
  EXPECT_NEAR(d_big.norm(), 2 * kR, 1e-6);
}

// Elastic (K2 = K1), frictionless, non-cohesive spheres in a closed box, no gravity: total energy
// (kinetic + spring energy K1 alpha^2/2 of pairs and walls) drifts by < 1e-4 over 1e5 steps.
TEST(DemEngine, ElasticBoxConservesEnergy) {
  const double h = 3.5e-3;
  PlaneWalls walls = box(h);
  const Material m = testing::elastic_frictionless(1e4);
  DemParams prm = box_params(h, 1);
  prm.gravity_m_s2.setZero();
  prm.timestep_s = 5e-7;  // ~ 150 steps per pair contact
  DemEngine eng(m, prm, lattice(3, 2.3e-3, 4, 0.5));
  auto energy = [&] {
    const auto& p = eng.particles();
    double e = eng.kinetic_energy_J();
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const double ov = p.radius[i] + p.radius[j] - (p.position(i) - p.position(j)).norm();
        if (ov > 0) e += 0.5 * m.K1_N_m * ov * ov;
      }
      for (int a = 0; a < 3; ++a)
        for (double s : {-1.0, 1.0}) {
          const double ov = p.radius[i] - (h - s * p.position(i)[a]);
          if (ov > 0) e += 0.5 * m.K1_N_m * ov * ov;
        }
    }
    return e;
  };
  const double e0 = energy();
  double worst = 0.0;
  std::size_t contacts = 0;
  for (int block = 0; block < 100; ++block) {
    eng.run(1000, walls);
    contacts += eng.contact_diagnostics().pair_contacts + eng.contact_diagnostics().wall_contacts;
    worst = std::max(worst, std::abs(energy() - e0) / e0);
  }
  EXPECT_GT(contacts, 5u);
  EXPECT_LT(worst, 1e-4);
}

TEST(DemEngine, PeriodicYWrapsAndCollidesAcrossTheBoundary) {
  Material m = frictional_cohesive(0.0, 0.0);
  m.restitution = 0.8;
  DemParams prm;
  prm.gravity_m_s2.setZero();
  prm.timestep_s = 2e-7;
  prm.periodic_y = true;
  prm.domain_lo_m = Eigen::Vector3d(-0.01, 0.0, -0.01);
  prm.domain_hi_m = Eigen::Vector3d(0.01, 0.012, 0.01);
  ParticleState ps;
  // Head-on across y = 0 == y = 12 mm.
  ps.add({0, 0.012 - kR - 1e-5, 0}, kR, kRho, {0, 0.3, 0});
  ps.add({0, kR + 1e-5, 0}, kR, kRho, {0, -0.3, 0});
  DemEngine eng(m, prm, ps);
  NoWalls none;
  std::size_t contact_steps = 0;
  for (int s = 0; s < 3000; ++s) {
    eng.step(none);
    contact_steps += eng.contact_diagnostics().pair_contacts;
  }
  EXPECT_GT(contact_steps, 100u);
  const auto& p = eng.particles();
  const std::size_t a = p.id[0] == 0 ? 0 : 1;
  EXPECT_NEAR(p.vy[a], -0.8 * 0.3, 0.003);  // rebounded with e = 0.8
  EXPECT_NEAR(p.vy[1 - a], 0.8 * 0.3, 0.003);
  // Free flight wraps.
  ParticleState one;
  one.add({0, 0.0115, 0}, kR, kRho, {0, 1.0, 0});
  DemEngine f(m, prm, one);
  f.run(5000, none);  // 1 ms at 1 m/s: 1 mm -> wraps to 0.5 mm
  EXPECT_NEAR(f.particles().y[0], 0.0005, 1e-12);
}

TEST(DemEngine, WallLoadIsTheWeightOfASphereAtRestAndItsMoment) {
  Material m = frictional_cohesive(0.0, 0.0);
  DemParams prm = box_params(0.02, 1);
  ParticleState ps;
  const double mass = sphere_mass(kR, kRho);
  ps.add({0.004, -0.003, kR - mass * kStandardGravity_m_s2 / m.K1_N_m}, kR, kRho);
  DemEngine eng(m, prm, ps);
  PlaneWalls floor({Plane{}});
  eng.run(5000, floor);
  eng.reset_wall_load_accumulators();
  eng.run(5000, floor);
  const WallLoad& w = eng.wall_loads()[0];
  EXPECT_NEAR(w.force_N.z(), -mass * kStandardGravity_m_s2, 1e-6 * mass * kStandardGravity_m_s2);
  EXPECT_NEAR(w.force_N.x(), 0.0, 1e-12);
  // Moment about the origin of F applied at the contact point (0.004, -0.003, 0).
  EXPECT_NEAR(w.moment_origin_N_m.x(), -0.003 * w.force_N.z(), 1e-12);
  EXPECT_NEAR(w.moment_origin_N_m.y(), -0.004 * w.force_N.z(), 1e-12);
  ASSERT_EQ(eng.accumulated_steps(), 5000u);
  const Eigen::Vector3d mean = eng.accumulated_wall_loads()[0].force_N / 5000.0;
  EXPECT_NEAR(mean.z(), -mass * kStandardGravity_m_s2, 1e-6 * mass * kStandardGravity_m_s2);
}

TEST(DemEngine, DiagnosticsMatchAnalyticValues) {
  // 3x3x3 simple cubic lattice compressed by 1 um per contact, no gravity, no walls.
  Material m = frictional_cohesive(10.0, 0.2 * kR);
  DemParams prm = box_params(0.02, 1);  // gravity on: the well depth is K m |g|
  ParticleState ps;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        ps.add({(i - 1) * (2 * kR - 1e-6), (j - 1) * (2 * kR - 1e-6), (k - 1) * (2 * kR - 1e-6)}, kR, kRho,
               {0.01 * i, 0, 0}, {0, 0, 2.0 * k});
  DemEngine eng(m, prm, ps);
  NoWalls none;
  // Analytic values before any motion.
  const double mass = sphere_mass(kR, kRho);
  double I = 0.0, ke = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        const double s = 2 * kR - 1e-6, x = (i - 1) * s, z = (k - 1) * s;
        I += mass * (x * x + z * z + 0.4 * kR * kR);
        ke += 0.5 * mass * (0.01 * i) * (0.01 * i) + 0.5 * 0.4 * mass * kR * kR * 4.0 * k * k;
      }
  EXPECT_NEAR(eng.moment_of_inertia(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 2, 0)), I, 1e-12 * I);
  EXPECT_NEAR(eng.kinetic_energy_J(), ke, 1e-12 * ke);
  EXPECT_NEAR(eng.center_of_mass_m().norm(), 0.0, 1e-15);
  eng.step(none);
  const ContactDiagnostics& d = eng.contact_diagnostics();
  EXPECT_EQ(d.pair_contacts, 54u);  // 3 axes x 9 lines x 2 bonds
  EXPECT_EQ(d.cohesive_pair_contacts, 54u);  // face diagonals (2.83 mm) are outside the 0.2 mm well
  EXPECT_DOUBLE_EQ(d.coordination_number, 4.0);
  EXPECT_NEAR(d.max_overlap_over_diameter, 1e-6 / (2 * kR), 3e-5 * 1e-6 / (2 * kR) + 2e-6);
}

TEST(DemEngine, NonFiniteStateStopsTheRunNamingParticleAndStep) {
  const double h = 6e-3;
  PlaneWalls walls = box(h);
  ParticleState ps = lattice(2, 2.5e-3, 1);
  ps.vx[5] = std::nan("");
  DemEngine eng(frictional_cohesive(0.0, 0.0), box_params(h, 1), ps);
  try {
    eng.run(10, walls);
    FAIL() << "no exception";
  } catch (const DemRunError& e) {
    EXPECT_EQ(e.particle_id(), 5u);
    EXPECT_EQ(e.step(), 1u);
    EXPECT_THAT(e.what(), HasSubstr("particle 5"));
    EXPECT_THAT(e.what(), HasSubstr("non-finite"));
    EXPECT_THAT(e.what(), HasSubstr("time step"));
  }
}

TEST(DemEngine, EscapingParticleStopsTheRun) {
  DemParams prm = box_params(0.005, 1);
  ParticleState ps;
  ps.add({0, 0, 0}, kR, kRho, {2.0, 0, 0});  // leaves x = 6 mm after 3 ms = 1500 steps
  DemEngine eng(frictional_cohesive(0.0, 0.0), prm, ps);
  NoWalls none;
  try {
    eng.run(5000, none);
    FAIL() << "no exception";
  } catch (const DemRunError& e) {
    EXPECT_EQ(e.particle_id(), 0u);
    EXPECT_NEAR(double(e.step()), 1500.0, 2.0);
    EXPECT_THAT(e.what(), HasSubstr("escaped"));
    EXPECT_THAT(e.what(), HasSubstr("wall mesh"));
  }
}

TEST(DemEngine, RejectsBadSetupsWithFieldNames) {
  auto msg = [](const Material& m, const DemParams& p, ParticleState ps) {
    try {
      DemEngine e(m, p, std::move(ps));
    } catch (const std::invalid_argument& ex) {
      return std::string(ex.what());
    }
    return std::string("accepted");
  };
  ParticleState one;
  one.add({0, 0, 0}, kR, kRho);
  const Material ok = frictional_cohesive(0.0, 0.0);
  DemParams p = box_params(0.01, 1);
  p.timestep_s = 1e-4;  // far above 0.1 x critical
  EXPECT_THAT(msg(ok, p, one), HasSubstr("dem.timestep_s"));
  p.allow_unsafe_timestep = true;
  EXPECT_EQ(msg(ok, p, one), "accepted");
  p = box_params(0.01, 1);
  Material bad = ok;
  bad.cohesion_range_m = 2 * kR;
  EXPECT_THAT(msg(bad, p, one), HasSubstr("material.cohesion_range_m"));
  bad = ok;
  bad.K1_N_m = -1;
  EXPECT_THAT(msg(bad, p, one), HasSubstr("material.K1_N_m"));
  bad = ok;
  bad.restitution = 1.2;
  EXPECT_THAT(msg(bad, p, one), HasSubstr("material.restitution"));
  bad = ok;
  bad.mu_d_pp = 0.9;
  EXPECT_THAT(msg(bad, p, one), HasSubstr("material.mu_d_pp"));
  p.skin_m = 0;
  EXPECT_THAT(msg(ok, p, one), HasSubstr("dem.skin_m"));
  p = box_params(0.01, 1);
  ParticleState outside;
  outside.add({0.5, 0, 0}, kR, kRho);
  EXPECT_THAT(msg(ok, p, outside), HasSubstr("outside the domain"));
  p.periodic_y = true;
  p.domain_lo_m.y() = 0.0;
  p.domain_hi_m.y() = 0.004;  // < 2 x (2 r + skin)
  ParticleState inside;
  inside.add({0, 0.002, 0}, kR, kRho);
  EXPECT_THAT(msg(ok, p, inside), HasSubstr("periodic length"));
}

}  // namespace
}  // namespace vgdr::particles
