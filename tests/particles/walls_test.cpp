// WallSet (particles/walls.h): exact closest points, contact reduction, motion, caching.
#include "particles/walls.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

namespace vgdr::particles {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

struct Spheres {
  std::vector<double> x, y, z, r;
  void add(const Eigen::Vector3d& p, double radius) {
    x.push_back(p.x());
    y.push_back(p.y());
    z.push_back(p.z());
    r.push_back(radius);
  }
  std::size_t size() const { return x.size(); }
};

std::vector<WallContact> contacts(WallSet& ws, const Spheres& s, double range = 0.0) {
  std::vector<WallContact> out;
  ws.find_contacts(s.x.data(), s.y.data(), s.z.data(), s.r.data(), s.size(), range, out);
  return out;
}

template <class F>
void expect_throws_with(F f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument mentioning '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr(needle));
  }
}

// Tests: closest point on a triangle.

TEST(ClosestPointOnTriangle, EveryVoronoiRegionMatchesHandComputedPoint) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  struct Case {
    Eigen::Vector3d p, expected;
    TriangleRegion region;
  };
  const Case cases[] = {
      {{0.25, 0.25, 2.0}, {0.25, 0.25, 0.0}, TriangleRegion::kFace},
      {{0.1, 0.2, -0.5}, {0.1, 0.2, 0.0}, TriangleRegion::kFace},
      {{-1.0, -1.0, 1.0}, a, TriangleRegion::kVertexA},
      {{2.0, -0.5, 0.3}, b, TriangleRegion::kVertexB},
      {{-0.5, 2.0, -1.0}, c, TriangleRegion::kVertexC},
      {{0.5, -1.0, 0.7}, {0.5, 0.0, 0.0}, TriangleRegion::kEdgeAB},
      {{1.0, 1.0, 0.5}, {0.5, 0.5, 0.0}, TriangleRegion::kEdgeBC},
      {{-1.0, 0.5, 0.2}, {0.0, 0.5, 0.0}, TriangleRegion::kEdgeCA},
  };
  for (const Case& k : cases) {
    const ClosestPointOnTriangle r = closest_point_on_triangle(k.p, a, b, c);
    EXPECT_NEAR((r.point_m - k.expected).norm(), 0.0, 1e-15) << k.p.transpose();
    EXPECT_EQ(r.region, k.region) << k.p.transpose();
  }
}

// Independent reference: the minimum over the in-plane projection (if inside) and the three edges.
Eigen::Vector3d brute_closest(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const Eigen::Vector3d& c) {
  auto seg = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    const double t = std::clamp((p - u).dot(v - u) / (v - u).squaredNorm(), 0.0, 1.0);
    return Eigen::Vector3d(u + t * (v - u));
  };
  Eigen::Vector3d best = seg(a, b);
  for (const Eigen::Vector3d& q : {seg(b, c), seg(c, a)}) {
    if ((q - p).norm() < (best - p).norm()) best = q;
  }
  const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
  const Eigen::Vector3d q = p - n * (p - a).dot(n);
  const auto inside = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) { return (v - u).cross(q - u).dot(n) >= 0.0; };
  if (inside(a, b) && inside(b, c) && inside(c, a)) best = q;
  return best;
}

TEST(ClosestPointOnTriangle, RandomPointsMatchBruteForce) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    const Eigen::Vector3d p = 2.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d q = closest_point_on_triangle(p, a, b, c).point_m;
    EXPECT_NEAR((q - p).norm(), (brute_closest(p, a, b, c) - p).norm(), 1e-12);
  }
}

// Tests: curved drum shell vs the analytic cylinder.

class DrumShellContact : public ::testing::TestWithParam<double> {};

TEST_P(DrumShellContact, DepthAndNormalMatchCylinderAndCountOnce) {
  const double R = GetParam();
  const double r = 1e-3;            // 2 mm particles
  const double range = 2e-4;        // cohesion range
  DrumShellSpec spec;
  spec.radius_m = R;
  spec.y_min_m = -0.01;
  spec.y_max_m = 0.01;
  const std::uint32_t n = drum_shell_segments(spec);
  const double sagitta = polygon_sagitta_m(R, n);
  ASSERT_LE(sagitta, 1e-3 * 2.0 * r);
  WallSet ws;
  ws.add_wall("shell", make_drum_shell(spec));

  Spheres s;
  std::vector<double> phis, deltas = {-1.5e-4, 0.0, 1e-6, 5e-5, 2e-4};
  for (std::uint32_t k = 0; k < 40; ++k) {
    const std::uint32_t facet = (k * 37) % n;
    const double th = 2.0 * kPi * facet / n;
    phis.push_back(th);                                  // exactly over a shared edge (facet vertex line)
    phis.push_back(th + kPi / n);                        // over the middle of a facet
    phis.push_back(th + 0.3 * 2.0 * kPi / n);            // generic
  }
  const std::vector<double> ys = {0.0, 0.004, spec.y_max_m};  // y_max: over the rim vertices
  for (double phi : phis)
    for (double delta : deltas)
      for (double y : ys) {
        const double rho = R - r + delta;  // analytic overlap = delta
        s.add(Eigen::Vector3d(rho * std::cos(phi), y, rho * std::sin(phi)), r);
      }
  const auto out = contacts(ws, s, range);
  ASSERT_EQ(out.size(), s.size()) << "exactly one contact per particle on the smooth shell";
  std::size_t idx = 0;
  for (double phi : phis)
    for (double delta : deltas)
      for (double y : ys) {
        const WallContact& c = out[idx];
        ASSERT_EQ(c.particle, idx);
        const Eigen::Vector3d er(std::cos(phi), 0.0, std::sin(phi));
        // Facet depth exceeds the true depth by at most the sagitta (2 um = 1e-3 d).
        EXPECT_GE(c.overlap_m, delta - 1e-15);
        EXPECT_LE(c.overlap_m, delta + sagitta + 1e-15) << "phi=" << phi << " delta=" << delta;
        // Normal within the facet half-angle pi/n of the radial direction.
        EXPECT_LE((c.normal + er).norm(), 2.0 * std::sin(0.5 * kPi / n) + 1e-12);
        EXPECT_NEAR(c.point_m.y(), y, 1e-15);
        EXPECT_NEAR(std::hypot(c.point_m.x(), c.point_m.z()), R, sagitta + 1e-15);
        ++idx;
      }
}

INSTANTIATE_TEST_SUITE_P(DefaultAndSmallDrum, DrumShellContact, ::testing::Values(0.1016, 0.045));

TEST(DrumShellContact, ShellAndEndCapAreSeparateContactsInTheCorner) {
  const double R = 0.045, r = 1e-3;
  WallSet ws;
  ws.add_wall("shell", make_drum_shell(R, 0.01));
  DiscSpec cap;
  cap.radius_m = R;
  cap.y_m = 0.005;
  cap.normal_sign = -1;
  ws.add_wall("cap_front", make_disc(cap));
  Spheres s;
  s.add(Eigen::Vector3d(0.0, 0.005 - r + 1e-4, -(R - r + 2e-4)), r);
  const auto out = contacts(ws, s);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].wall, 0u);
  EXPECT_EQ(out[1].wall, 1u);
  EXPECT_NEAR(out[0].overlap_m, 2e-4, polygon_sagitta_m(R, 334) + 1e-15);
  EXPECT_NEAR(out[1].overlap_m, 1e-4, 1e-15);
  EXPECT_NEAR((out[1].normal - Eigen::Vector3d(0, -1, 0)).norm(), 0.0, 1e-15);
}

TEST(DiscContact, SpheresOverSharedVerticesAndEdgesCountOnce) {
  DiscSpec cap;
  cap.radius_m = 0.045;
  cap.y_m = 0.0;
  cap.normal_sign = +1;
  const TriangleMesh mesh = make_disc(cap);
  WallSet ws;
  ws.add_wall("cap", mesh);
  Spheres s;
  const double r = 1e-3, delta = 3e-5;
  for (std::size_t v = 0; v < mesh.vertices_m.size(); v += 7) {  // vertices, rim included
    s.add(mesh.vertices_m[v] + Eigen::Vector3d(0.0, r - delta, 0.0), r);
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); t += 11) {  // edge midpoints
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d mid = 0.5 * (mesh.vertices_m[tri[0]] + mesh.vertices_m[tri[1]]);
    s.add(mid + Eigen::Vector3d(0.0, r - delta, 0.0), r);
  }
  const auto out = contacts(ws, s);
  ASSERT_EQ(out.size(), s.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].particle, i);
    EXPECT_NEAR(out[i].overlap_m, delta, 1e-15);
    EXPECT_NEAR((out[i].normal - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
  }
}

// Distance from a disc's centre to its rim's edges (the rim: the drum shell's polygon of that radius).
double disc_inradius(const DiscSpec& cap) {
  DrumShellSpec rim;
  rim.radius_m = cap.radius_m;
  rim.max_chord_error_m = cap.max_chord_error_m;
  rim.segments = cap.segments;
  return cap.radius_m * std::cos(kPi / drum_shell_segments(rim));
}

// Over the disc a planar mesh covers, the plane answers (no triangle test); the contact is the one the
// exact tests give: the nearest point of all triangles, by brute force here.
TEST(DiscContact, OverItsCoveredDiscThePlaneAnswersWithTheNearestPointOfTheMesh) {
  DiscSpec cap;
  cap.radius_m = 0.045;
  cap.y_m = 0.002;
  cap.normal_sign = -1;  // solid-free side towards -y, as a drum's back cap
  const TriangleMesh mesh = make_disc(cap);
  const double inradius = disc_inradius(cap);
  WallSet ws;
  ws.add_wall("cap", mesh);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Spheres s;
  const double r = 1.5e-3, range = 2e-4;
  for (int i = 0; i < 400; ++i) {  // projections within 0.98 of the rim's inradius; gaps -0.5 r ... reach
    const double phi = kPi * u(rng), rho = 0.98 * inradius * std::sqrt(0.5 + 0.5 * u(rng));
    const double gap = 0.5 * r + (0.5 * r + 0.5 * range) * u(rng);  // centre's distance in front of the plane
    s.add(Eigen::Vector3d(rho * std::cos(phi), cap.y_m - gap, rho * std::sin(phi)), r);
  }
  s.add(Eigen::Vector3d(0.0, cap.y_m + 0.5 * r, 0.0), r);  // behind the one-sided cap: pushed back
  ws.reset_stats();
  const auto out = contacts(ws, s, range);
  EXPECT_EQ(ws.stats().disc_evaluations, s.size());
  EXPECT_EQ(ws.stats().triangle_tests, 0u);
  std::size_t k = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d p(s.x[i], s.y[i], s.z[i]);
    double nearest = std::numeric_limits<double>::infinity();
    Eigen::Vector3d nearest_point = Eigen::Vector3d::Zero();
    for (const auto& t : mesh.triangles) {
      const auto cp = closest_point_on_triangle(p, mesh.vertices_m[t[0]], mesh.vertices_m[t[1]], mesh.vertices_m[t[2]]);
      if ((p - cp.point_m).norm() < nearest) nearest = (p - cp.point_m).norm(), nearest_point = cp.point_m;
    }
    const bool behind = p.y() > cap.y_m;
    const double overlap = behind ? r + nearest : r - nearest;
    if (!behind && overlap < -range) continue;  // beyond reach: no contact
    ASSERT_LT(k, out.size());
    EXPECT_EQ(out[k].particle, i);
    EXPECT_NEAR(out[k].overlap_m, overlap, 1e-15) << i;
    EXPECT_NEAR((out[k].point_m - nearest_point).norm(), 0.0, 1e-15) << i;
    EXPECT_NEAR((out[k].normal + Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12) << i;
    ++k;
  }
  EXPECT_EQ(k, out.size());
  EXPECT_GT(k, 300u);
}

// The disc's edge: a sphere over the mesh but beyond the covered disc (near the rim), and any mesh that
// is not one planar patch around its centroid (an annulus, a drum shell), goes through the triangles.
TEST(DiscContact, RimSpheresAnnuliAndCurvedMeshesUseTheTriangles) {
  DiscSpec cap;
  cap.radius_m = 0.045;
  WallSet ws;
  ws.add_wall("cap", make_disc(cap));
  Spheres rim;  // over the mesh near a rim vertex (angle 0), beyond the rim edges' distance
  rim.add(Eigen::Vector3d(0.5 * (disc_inradius(cap) + cap.radius_m), 1e-3, 0.0), 1.5e-3);
  ws.reset_stats();
  auto out = contacts(ws, rim);
  EXPECT_EQ(ws.stats().disc_evaluations, 0u);
  EXPECT_GT(ws.stats().triangle_tests, 0u);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].overlap_m, 0.5e-3, 1e-15);

  AnnulusSpec ring;
  ring.inner_radius_m = 0.01;
  ring.outer_radius_m = 0.05;
  WallSet annulus;
  annulus.add_wall("ring", make_annulus(ring));
  Spheres over_ring;
  over_ring.add(Eigen::Vector3d(0.03, 0.0, ring.z_m + 1e-3), 1.5e-3);
  annulus.reset_stats();
  out = contacts(annulus, over_ring);
  EXPECT_EQ(annulus.stats().disc_evaluations, 0u);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].overlap_m, 0.5e-3, 1e-12);

  WallSet shell;
  shell.add_wall("shell", make_drum_shell(0.045, 0.01));
  Spheres inside;
  inside.add(Eigen::Vector3d(0.0, 0.0, -0.045 + 1e-3), 1.5e-3);
  out = contacts(shell, inside);
  EXPECT_EQ(shell.stats().disc_evaluations, 0u);
  EXPECT_EQ(out.size(), 1u);
}

// With the disc answering, the cached search stays bit-identical to fresh queries on a turning cap.
TEST(DiscContact, CachedSearchOverATurningCapIsBitIdenticalToFreshQueries) {
  DiscSpec cap;
  cap.radius_m = 0.045;
  cap.y_m = -0.005;
  WallSetParams params;
  params.chunk_particles = 16;
  WallSet ws(params);
  ws.add_wall("cap", make_disc(cap));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Spheres s;
  for (int i = 0; i < 200; ++i) {  // over the whole cap, rim included, within reach of it
    const double phi = kPi * u(rng), rho = 0.046 * std::sqrt(0.5 + 0.5 * u(rng));
    s.add(Eigen::Vector3d(rho * std::cos(phi), cap.y_m + 1.2e-3 + 4e-4 * u(rng), rho * std::sin(phi)), 1.5e-3);
  }
  std::vector<WallContact> cached, fresh;
  const double omega = 1.5708, dt = 1e-3;
  for (int step = 0; step < 40; ++step) {
    RigidMotion m;
    m.rotation = Eigen::AngleAxisd(omega * dt * step, Eigen::Vector3d::UnitY()).toRotationMatrix();
    m.angular_velocity_rad_s = Eigen::Vector3d(0.0, omega, 0.0);
    ws.set_motion(0, m);
    ws.find_contacts(s.x.data(), s.y.data(), s.z.data(), s.r.data(), s.size(), 1e-4, cached);
    ws.find_contacts_uncached(s.x.data(), s.y.data(), s.z.data(), s.r.data(), s.size(), 1e-4, fresh);
    ASSERT_EQ(cached.size(), fresh.size()) << "step " << step;
    for (std::size_t k = 0; k < cached.size(); ++k) {
      EXPECT_EQ(cached[k].particle, fresh[k].particle);
      EXPECT_EQ(cached[k].overlap_m, fresh[k].overlap_m);
      EXPECT_EQ(cached[k].normal, fresh[k].normal);
      EXPECT_EQ(cached[k].point_m, fresh[k].point_m);
    }
  }
  EXPECT_GT(ws.stats().disc_evaluations, 0u);
  EXPECT_GT(ws.stats().triangle_tests, 0u);
}

// Tests: flat plates: zero margin, sides, cohesion range.

TEST(PlateContact, ZeroMarginTouchingSphereHasZeroOverlap) {
  WallSet ws;
  ws.add_wall("plate", make_plate(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.05, 0.05));
  Spheres s;
  s.add(Eigen::Vector3d(0.01, -0.02, 1e-3), 1e-3);        // touching
  s.add(Eigen::Vector3d(0.0, 0.0, 1e-3 + 5e-5), 1e-3);    // gap 50 um, inside range
  s.add(Eigen::Vector3d(0.0, 0.0, 1e-3 + 2e-4), 1e-3);    // gap 200 um, outside range
  s.add(Eigen::Vector3d(0.0, 0.0, 0.04), 1e-3);           // where a 0.04 m margin would bite
  const auto out = contacts(ws, s, 1e-4);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].particle, 0u);
  EXPECT_LT(std::abs(out[0].overlap_m), 1e-12);
  EXPECT_NEAR((out[0].point_m - Eigen::Vector3d(0.01, -0.02, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((out[0].normal - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
  EXPECT_EQ(out[1].particle, 1u);
  EXPECT_NEAR(out[1].overlap_m, -5e-5, 1e-15);
}

TEST(PlateContact, OneSidedPushesBackTwoSidedDoesNot) {
  Spheres s;
  s.add(Eigen::Vector3d(0.0, 0.0, -5e-4), 1e-3);  // centre 0.5 mm behind the plate
  s.add(Eigen::Vector3d(0.0505, 0.0, -5e-4), 1e-3);  // behind and beyond the edge: not in the face prism
  WallSet one;
  one.add_wall("plate", make_plate(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.05, 0.05));
  auto out = contacts(one, s);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].overlap_m, 1.5e-3, 1e-15);
  EXPECT_NEAR((out[0].normal - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
  WallSet two;
  WallOptions o;
  o.two_sided = true;
  two.add_wall("plate", make_plate(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.05, 0.05), o);
  out = contacts(two, s);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].overlap_m, 0.5e-3, 1e-15);
  EXPECT_NEAR((out[0].normal + Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
  // Edge contact of the second sphere: closest point on the plate edge x = 0.05.
  EXPECT_NEAR(out[1].overlap_m, 1e-3 - std::hypot(5e-4, 5e-4), 1e-15);
  EXPECT_NEAR(out[1].point_m.x(), 0.05, 1e-15);
}

// Tests: box corner and cone.

TEST(BoxContact, CornerGivesThreeEdgeTwoFaceOne) {
  WallSet ws;
  ws.add_wall("box", make_box_inward(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.05)));
  const double r = 1e-3, g = 0.05 - r + 1e-4;  // each touching face: overlap 1e-4
  Spheres s;
  s.add(Eigen::Vector3d(g, g, g), r);
  s.add(Eigen::Vector3d(-g, 0.01, -g), r);
  s.add(Eigen::Vector3d(0.0, -g, 0.02), r);
  const auto out = contacts(ws, s);
  ASSERT_EQ(out.size(), 6u);
  std::vector<Eigen::Vector3d> corner_normals;
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(out[k].particle, 0u);
    EXPECT_NEAR(out[k].overlap_m, 1e-4, 1e-15);
    corner_normals.push_back(out[k].normal);
  }
  for (const Eigen::Vector3d& e : {Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 0, -1)}) {
    int hits = 0;
    for (const auto& nrm : corner_normals) hits += (nrm - e).norm() < 1e-15;
    EXPECT_EQ(hits, 1) << e.transpose();
  }
  EXPECT_EQ(out[3].particle, 1u);
  EXPECT_EQ(out[4].particle, 1u);
  EXPECT_EQ(out[5].particle, 2u);
  EXPECT_NEAR((out[5].normal - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
}

TEST(ConeContact, NormalFromHalfAngle) {
  ConeHopperSpec spec;
  spec.wall_angle_from_horizontal_deg = 60.0;
  spec.orifice_diameter_m = 0.01;
  spec.height_m = 0.05;
  const TriangleMesh mesh = make_cone_hopper(spec);
  const auto n = static_cast<std::uint32_t>(mesh.triangles.size() / 2);
  const double half_angle = cone_half_angle_from_vertical_deg(spec) * kPi / 180.0;  // 30 deg
  WallSet ws;
  ws.add_wall("cone", mesh);
  const double r = 1e-3, delta = 1e-4;
  Spheres s;
  std::vector<Eigen::Vector3d> normals, points;
  for (int k = 0; k < 24; ++k) {
    const double phi = 2.0 * kPi * k / 24.0 + 0.01;
    const double zw = 0.01 + 0.0015 * k;
    const Eigen::Vector3d er(std::cos(phi), std::sin(phi), 0.0);
    const Eigen::Vector3d wall_point = (0.005 + zw * std::tan(half_angle)) * er + Eigen::Vector3d(0, 0, zw);
    const Eigen::Vector3d nrm = -std::cos(half_angle) * er + Eigen::Vector3d(0, 0, std::sin(half_angle));
    s.add(wall_point + (r - delta) * nrm, r);
    normals.push_back(nrm);
    points.push_back(wall_point);
  }
  const auto out = contacts(ws, s);
  ASSERT_EQ(out.size(), s.size());
  const double top_radius = 0.5 * cone_top_diameter_m(spec);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].particle, i);
    EXPECT_LE((out[i].normal - normals[i]).norm(), 2.0 * std::sin(0.5 * kPi / n) + 1e-12);
    EXPECT_NEAR(out[i].overlap_m, delta + 0.5 * polygon_sagitta_m(top_radius, n), 0.5 * polygon_sagitta_m(top_radius, n) + 1e-15);
  }
}

// Tests: rigid motion.

TEST(MovingWall, RotationAboutOffCentreAxisGivesAnalyticPointAndVelocity) {
  WallSet ws;
  const auto id = ws.add_wall("plate", make_plate(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.05, 0.05));
  const Eigen::Vector3d q(0.2, -0.1, 0.1);      // a point on the rotation axis (not the mesh centroid)
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 1.0, -0.2).normalized();
  const double theta = 0.7, omega = 1.5708;      // rad, rad/s
  RigidMotion m;
  m.rotation = Eigen::AngleAxisd(theta, axis).toRotationMatrix();
  m.translation_m = q - m.rotation * q;
  m.angular_velocity_rad_s = omega * axis;
  m.velocity_m_s = m.angular_velocity_rad_s.cross(m.translation_m - q);
  ws.set_motion(id, m);
  const Eigen::Vector3d u = m.rotation * Eigen::Vector3d::UnitX(), v = m.rotation * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d nw = m.rotation * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d expected_point = m.translation_m + 0.01 * u - 0.02 * v;
  const double r = 1e-3;
  Spheres s;
  s.add(expected_point + (r - 3e-5) * nw, r);
  const auto out = contacts(ws, s);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].overlap_m, 3e-5, 1e-15);
  EXPECT_NEAR((out[0].normal - nw).norm(), 0.0, 1e-14);
  EXPECT_NEAR((out[0].point_m - expected_point).norm(), 0.0, 1e-15);
  const Eigen::Vector3d expected_velocity = (omega * axis).cross(expected_point - q);
  EXPECT_NEAR((out[0].wall_velocity_m_s - expected_velocity).norm(), 0.0, 1e-15);
  const auto wv = ws.world_vertices(id);
  EXPECT_NEAR((wv[0] - (m.rotation * ws.body_mesh(id).vertices_m[0] + m.translation_m)).norm(), 0.0, 1e-15);
}

// Tests: caching.

void expect_bit_identical(const std::vector<WallContact>& a, const std::vector<WallContact>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].particle, b[k].particle);
    EXPECT_EQ(a[k].wall, b[k].wall);
    EXPECT_EQ(a[k].overlap_m, b[k].overlap_m);
    EXPECT_TRUE(a[k].normal == b[k].normal);
    EXPECT_TRUE(a[k].point_m == b[k].point_m);
    EXPECT_TRUE(a[k].wall_velocity_m_s == b[k].wall_velocity_m_s);
  }
}

TEST(Caching, BitIdenticalToFreshQueriesAndFewRequeries) {
  const double R = 0.045, r = 1e-3, range = 1e-4;
  WallSetParams params;
  params.skin_m = 0.5e-3;
  params.chunk_particles = 16;
  WallSet ws(params);
  ws.add_wall("shell", make_drum_shell(R, 0.014));
  ws.add_wall("box", make_box_inward(Eigen::Vector3d(0.0, 0.0, -0.02), Eigen::Vector3d(0.03, 0.006, 0.02)));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Spheres s;
  for (int i = 0; i < 300; ++i) {
    const double phi = -0.5 * kPi + 1.2 * u(rng), rho = R - r - 0.004 * (0.5 + 0.5 * u(rng));
    s.add(Eigen::Vector3d(rho * std::cos(phi), 0.005 * u(rng), rho * std::sin(phi)), r * (1.0 + 0.2 * u(rng)));
  }
  const Eigen::Vector3d axis_point(0.0, 0.0, 0.01);  // rotation axis parallel to y, off the centroids
  const double omega = 1.5708, dt = 1e-3;
  std::vector<WallContact> cached, fresh;
  std::uint64_t evaluations = 0;
  for (int step = 0; step < 120; ++step) {
    RigidMotion m;
    m.rotation = Eigen::AngleAxisd(omega * dt * step, Eigen::Vector3d::UnitY()).toRotationMatrix();
    m.translation_m = axis_point - m.rotation * axis_point;
    m.angular_velocity_rad_s = Eigen::Vector3d(0.0, omega, 0.0);
    m.velocity_m_s = m.angular_velocity_rad_s.cross(m.translation_m - axis_point);
    ws.set_motion(0, m);
    ws.set_motion(1, m);
    for (std::size_t i = 0; i < s.size(); ++i) {  // small random moves (2 um rms per axis)
      s.x[i] += 2e-6 * u(rng);
      s.y[i] += 2e-6 * u(rng);
      s.z[i] += 2e-6 * u(rng);
    }
    ws.find_contacts(s.x.data(), s.y.data(), s.z.data(), s.r.data(), s.size(), range, cached);
    ws.find_contacts_uncached(s.x.data(), s.y.data(), s.z.data(), s.r.data(), s.size(), range, fresh);
    evaluations += 2 * s.size();
    ASSERT_NO_FATAL_FAILURE(expect_bit_identical(cached, fresh)) << "step " << step;
    if (step == 0) {
      EXPECT_GT(cached.size(), 50u);
    }
  }
  const WallStats& st = ws.stats();
  EXPECT_EQ(st.bvh_queries + st.cache_hits, evaluations);
  // The walls turn 0.19 rad (~8 mm at the particles, 66 um per step): a particle re-queries about
  // every 0.5 mm / 66 um ~ 8 steps per wall, i.e. ~13 % of evaluations, far below one query per step.
  EXPECT_LT(st.bvh_queries, evaluations / 5);
  EXPECT_GE(st.bvh_queries, 2 * s.size());

  // Barely moving particles and a still wall: no re-queries at all.
  ws.reset_stats();
  for (int step = 0; step < 10; ++step) {
    for (std::size_t i = 0; i < s.size(); ++i) s.z[i] += 1e-7;
    ws.find_contacts(s.x.data(), s.y.data(), s.z.data(), s.r.data(), s.size(), range, cached);
  }
  EXPECT_EQ(ws.stats().bvh_queries, 0u);
  EXPECT_EQ(ws.stats().cache_hits, 10u * 2u * s.size());
}

TEST(Caching, OutputIndependentOfThreadCountAndParticleOrder) {
  WallSetParams params;
  params.chunk_particles = 8;
  WallSet ws(params);
  ws.add_wall("shell", make_drum_shell(0.045, 0.014));
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Spheres s;
  for (int i = 0; i < 200; ++i) {
    const double phi = 2.0 * kPi * (0.5 + 0.5 * u(rng)), rho = 0.045 - 1e-3 + 2e-4 * u(rng);
    s.add(Eigen::Vector3d(rho * std::cos(phi), 0.005 * u(rng), rho * std::sin(phi)), 1e-3);
  }
  const int threads_before = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = contacts(ws, s, 1e-4);
  ws.invalidate_cache();
  omp_set_num_threads(2);
  const auto two = contacts(ws, s, 1e-4);
  omp_set_num_threads(threads_before);
  expect_bit_identical(one, two);
  // Reverse the particle order without invalidating: cache validity is geometric, results identical.
  Spheres rev;
  for (std::size_t i = s.size(); i-- > 0;) rev.add(Eigen::Vector3d(s.x[i], s.y[i], s.z[i]), s.r[i]);
  auto reversed = contacts(ws, rev, 1e-4);
  std::vector<WallContact> fresh;
  ws.find_contacts_uncached(rev.x.data(), rev.y.data(), rev.z.data(), rev.r.data(), rev.size(), 1e-4, fresh);
  expect_bit_identical(reversed, fresh);
  EXPECT_EQ(reversed.size(), one.size());
}

// Tests: motion hint.

TEST(MotionHint, BodyFrameBoundCoversRotationTranslationAndWorldMotion) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d lo(-0.05, -0.01, -0.05), hi(0.05, 0.01, 0.05);
  for (int trial = 0; trial < 2000; ++trial) {
    RigidMotion a, b;
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    a.rotation = Eigen::AngleAxisd(3.0 * u(rng), axis).toRotationMatrix();
    b.rotation = Eigen::AngleAxisd(1e-3 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
                     .toRotationMatrix() * a.rotation;
    a.translation_m = 0.01 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    b.translation_m = a.translation_m + 1e-5 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const double d_max = 1e-5 * (0.5 + 0.5 * u(rng));
    const Eigen::Vector3d p0(0.05 * u(rng), 0.01 * u(rng), 0.05 * u(rng));
    const Eigen::Vector3d p1 = p0 + d_max * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized() * (0.5 + 0.5 * u(rng));
    const double moved = (b.rotation.transpose() * (p1 - b.translation_m) - a.rotation.transpose() * (p0 - a.translation_m)).norm();
    const double bound = body_frame_displacement_bound(a, b, d_max, lo, hi);
    ASSERT_LE(moved, bound) << "trial " << trial;
    EXPECT_LT(bound, d_max + 2e-5 + 2e-3 * 0.08);  // not absurdly loose either
  }
  // Still pose: the bound is the world displacement (plus rounding slack).
  RigidMotion still;
  EXPECT_NEAR(body_frame_displacement_bound(still, still, 3e-6, lo, hi), 3e-6, 1e-11);
  // A pure rotation by theta about the origin moves a corner point by 2 sin(theta/2) |p|; the bound
  // uses the Frobenius norm of the change, sqrt(2) x that.
  RigidMotion turned;
  const double theta = 1e-4;
  turned.rotation = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const double corner = hi.norm();
  EXPECT_NEAR(body_frame_displacement_bound(still, turned, 0.0, lo, hi), std::sqrt(2.0) * 2.0 * std::sin(0.5 * theta) * corner,
              1e-10);
}

// Particles drifting in a turning drum with the hint of a caller that moves them, permutes them and
// makes some jump: every call's output equals fresh queries, and the hint does skip work.
TEST(MotionHint, SkipsParticlesButChangesNoContact) {
  const double R = 0.045, r = 1e-3, range = 1e-4;
  WallSetParams params;
  params.chunk_particles = 32;
  WallSet ws(params);
  ws.add_wall("shell", make_drum_shell(R, 0.02));
  ws.add_wall("plate", make_box_inward(Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.044, 0.01, 0.044)));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Spheres s;
  std::vector<Eigen::Vector3d> vel;
  for (int i = 0; i < 400; ++i) {
    const double phi = kPi * u(rng), rho = (R - 2.0 * r) * std::sqrt(0.5 + 0.5 * u(rng));
    s.add(Eigen::Vector3d(rho * std::cos(phi), 0.008 * u(rng), rho * std::sin(phi)), r * (1.0 + 0.1 * u(rng)));
    vel.emplace_back(0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng));
  }
  const Eigen::Vector3d lo(-0.05, -0.012, -0.05), hi(0.05, 0.012, 0.05);
  const double omega = 1.5708, dt = 1e-5;
  int source_token = 0;
  ParticleMotionHint hint;
  hint.source = &source_token;
  hint.box_lo_m = lo;
  hint.box_hi_m = hi;
  std::vector<std::uint32_t> order(s.size());
  std::vector<std::uint8_t> jumped(s.size(), 0);
  std::vector<WallContact> hinted, fresh;
  std::uint64_t calls = 0;
  for (int step = 0; step < 600; ++step) {
    RigidMotion m;
    m.rotation = Eigen::AngleAxisd(omega * dt * step, Eigen::Vector3d::UnitY()).toRotationMatrix();
    m.angular_velocity_rad_s = Eigen::Vector3d(0.0, omega, 0.0);
    ws.set_motion(0, m);
    ws.set_motion(1, m);
    double max_move = 0.0;
    std::fill(jumped.begin(), jumped.end(), 0);
    for (std::size_t i = 0; i < s.size(); ++i) {  // bounce inside the box; one particle jumps now and then
      Eigen::Vector3d p(s.x[i], s.y[i], s.z[i]);
      Eigen::Vector3d& v = vel[i];
      Eigen::Vector3d q = p + v * dt;
      for (int a = 0; a < 3; ++a)
        if (q[a] < lo[a] + 0.002 || q[a] > hi[a] - 0.002) v[a] = -v[a], q[a] = p[a];
      if (step % 50 == 7 && i == std::size_t(step) % s.size()) {
        q.y() = -q.y();  // a periodic-like jump, flagged
        jumped[i] = 1;
      } else {
        max_move = std::max(max_move, (q - p).norm());
      }
      s.x[i] = q.x(), s.y[i] = q.y(), s.z[i] = q.z();
    }
    hint.order = nullptr;
    if (step % 40 == 39) {  // permute the arrays as the engine's spatial sort does
      std::iota(order.begin(), order.end(), 0u);
      std::shuffle(order.begin(), order.end(), rng);
      Spheres t;
      std::vector<Eigen::Vector3d> tv;
      std::vector<std::uint8_t> tj(s.size());
      for (std::size_t k = 0; k < s.size(); ++k) {
        t.add(Eigen::Vector3d(s.x[order[k]], s.y[order[k]], s.z[order[k]]), s.r[order[k]]);
        tv.push_back(vel[order[k]]);
        tj[k] = jumped[order[k]];
      }
      s = t, vel = tv, jumped = tj;
      hint.order = order.data();
    }
    hint.previous_call = calls;
    hint.call = ++calls;
    hint.max_displacement_m = max_move;
    hint.jumped = jumped.data();
    ws.find_contacts(s.x.data(), s.y.data(), s.z.data(), s.r.data(), s.size(), range, hinted, &hint);
    ws.find_contacts_uncached(s.x.data(), s.y.data(), s.z.data(), s.r.data(), s.size(), range, fresh);
    ASSERT_NO_FATAL_FAILURE(expect_bit_identical(hinted, fresh)) << "step " << step;
  }
  // Two pose groups (shell and plate share a pose: one group), 400 particles, 600 calls.
  EXPECT_GT(ws.stats().skipped, 400u * 600u / 4u);

  // A call that does not continue the last one (another caller, or a gap) screens everything.
  ws.reset_stats();
  int other = 0;
  hint.source = &other;
  hint.previous_call = 0;
  hint.call = 1;
  hint.order = nullptr;
  ws.find_contacts(s.x.data(), s.y.data(), s.z.data(), s.r.data(), s.size(), range, hinted, &hint);
  EXPECT_EQ(ws.stats().skipped, 0u);
  ws.find_contacts(s.x.data(), s.y.data(), s.z.data(), s.r.data(), s.size(), range, hinted, nullptr);
  EXPECT_EQ(ws.stats().skipped, 0u);
}

// Tests: bad inputs.

TEST(WallSetValidation, BadInputsNameTheField) {
  WallSetParams p;
  p.skin_m = -1e-3;
  expect_throws_with([&] { WallSet ws(p); }, "skin_m = -0.001");
  p = {};
  p.chunk_particles = 0;
  expect_throws_with([&] { WallSet ws(p); }, "chunk_particles");
  WallSet ws;
  WallOptions o;
  o.merge_angle_deg = 120.0;
  expect_throws_with([&] { ws.add_wall("x", make_box_inward(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()), o); },
                     "merge_angle_deg = 120");
  TriangleMesh broken;
  broken.vertices_m = {Eigen::Vector3d::Zero()};
  broken.triangles = {{0, 0, 0}};
  expect_throws_with([&] { ws.add_wall("x", broken); }, "body_mesh.triangles[0]");
  const auto id = ws.add_wall("box", make_box_inward(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()));
  EXPECT_EQ(ws.wall_count(), 1u);
  EXPECT_EQ(ws.name(id), "box");
  RigidMotion m;
  m.rotation(0, 0) = 2.0;
  expect_throws_with([&] { ws.set_motion(id, m); }, "motion.rotation");
  m = {};
  m.rotation = -Eigen::Matrix3d::Identity();  // orthogonal but a reflection
  expect_throws_with([&] { ws.set_motion(id, m); }, "motion.rotation");
  expect_throws_with([&] { ws.set_motion(5, RigidMotion{}); }, "wall = 5");
  expect_throws_with([&] { ws.name(1); }, "wall = 1");
  Spheres s;
  s.add(Eigen::Vector3d::Zero(), 1e-3);
  expect_throws_with([&] { contacts(ws, s, -1.0); }, "cohesion_range_m = -1");
}

}  // namespace
}  // namespace vgdr::particles
