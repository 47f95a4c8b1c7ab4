// Procedural wall meshes and STL I/O (particles/mesh.h).
#include "particles/mesh.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

namespace vgdr::particles {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

double total_area(const TriangleMesh& m) {
  double a = 0.0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) a += m.triangle_area_m2(t);
  return a;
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

TEST(ChordError, SagittaMatchesFormulaAndSegmentChoiceIsMinimal) {
  // R (1 - cos(pi/128)): 13.6 um for R = 45 mm, 30.6 um for R = 101.6 mm.
  EXPECT_NEAR(polygon_sagitta_m(0.045, 128), 13.55e-6, 0.01e-6);
  EXPECT_NEAR(polygon_sagitta_m(0.1016, 128), 30.60e-6, 0.01e-6);
  for (double r : {0.1016, 0.045, 0.01}) {
    for (double e : {2e-6, 1e-5, 1e-4}) {
      const std::uint32_t n = segments_for_chord_error(r, e);
      EXPECT_LE(polygon_sagitta_m(r, n), e);
      EXPECT_GT(polygon_sagitta_m(r, n - 1), e) << "n not minimal for R=" << r << " e=" << e;
    }
  }
  EXPECT_EQ(segments_for_chord_error(0.1016, kDefaultMaxChordErrorM), 501u);
  EXPECT_EQ(segments_for_chord_error(0.045, kDefaultMaxChordErrorM), 334u);
  EXPECT_EQ(segments_for_chord_error(1.0, 2.0), 3u);
}

TEST(DrumShell, VerticesOnCylinderNormalsInwardAreaExact) {
  DrumShellSpec s;
  s.radius_m = 0.045;
  s.y_min_m = -0.007;
  s.y_max_m = 0.008;
  const TriangleMesh m = make_drum_shell(s);
  const std::uint32_t n = drum_shell_segments(s);
  EXPECT_EQ(n, 334u);
  ASSERT_EQ(m.triangles.size(), 2u * n);
  ASSERT_EQ(m.vertices_m.size(), 2u * n);
  EXPECT_NO_THROW(validate(m));
  for (const auto& v : m.vertices_m) {
    EXPECT_NEAR(std::hypot(v.x(), v.z()), s.radius_m, 1e-15);
    EXPECT_TRUE(v.y() == s.y_min_m || v.y() == s.y_max_m);
  }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Eigen::Vector3d nrm = m.triangle_normal(t);
    const auto& tri = m.triangles[t];
    const Eigen::Vector3d c = (m.vertices_m[tri[0]] + m.vertices_m[tri[1]] + m.vertices_m[tri[2]]) / 3.0;
    const Eigen::Vector3d inward = Eigen::Vector3d(-c.x(), 0.0, -c.z()).normalized();
    EXPECT_NEAR(nrm.y(), 0.0, 1e-12);
    EXPECT_GT(nrm.dot(inward), std::cos(kPi / n) - 1e-12);  // facet normal within pi/n of radial
  }
  // Lateral area of the inscribed prism: n * chord * length.
  EXPECT_NEAR(total_area(m), n * 2.0 * s.radius_m * std::sin(kPi / n) * (s.y_max_m - s.y_min_m), 1e-15);
  // Convenience overload.
  const TriangleMesh m2 = make_drum_shell(0.1016, 0.254);
  EXPECT_EQ(m2.triangles.size(), 2u * 501u);
}

TEST(Disc, RimMatchesShellGradedInteriorNormalsAndArea) {
  for (int sign : {+1, -1}) {
    DiscSpec s;
    s.radius_m = 0.1016;
    s.y_m = 0.127;
    s.normal_sign = sign;
    const TriangleMesh m = make_disc(s);
    EXPECT_NO_THROW(validate(m));
    const std::uint32_t n = segments_for_chord_error(s.radius_m, s.max_chord_error_m);
    // Area of the inscribed regular n-gon.
    EXPECT_NEAR(total_area(m), 0.5 * n * s.radius_m * s.radius_m * std::sin(2.0 * kPi / n), 1e-12);
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      EXPECT_NEAR(m.triangle_normal(t).y(), static_cast<double>(sign), 1e-12);
    }
    // The rim vertices coincide with the drum shell's (same angles 2 pi k / n).
    for (std::uint32_t k = 0; k < n; ++k) {
      const double th = 2.0 * kPi * k / n;
      EXPECT_NEAR((m.vertices_m[k] - Eigen::Vector3d(s.radius_m * std::cos(th), s.y_m, s.radius_m * std::sin(th))).norm(),
                  0.0, 1e-15);
    }
    // Graded: far fewer triangles than a uniform mesh of rim-sized triangles (~ 40,000 here).
    EXPECT_LT(m.triangles.size(), 8u * n);
  }
}

TEST(Annulus, AreaNormalsRimsAndErrors) {
  for (int sign : {+1, -1}) {
    AnnulusSpec s;
    s.inner_radius_m = 0.009;
    s.outer_radius_m = 0.042;
    s.z_m = 0.003;
    s.normal_sign = sign;
    s.max_chord_error_m = 3e-5;
    const TriangleMesh m = make_annulus(s);
    EXPECT_NO_THROW(validate(m));
    const std::uint32_t n = segments_for_chord_error(s.outer_radius_m, s.max_chord_error_m);
    // Area between the two inscribed regular n-gons.
    EXPECT_NEAR(total_area(m),
                0.5 * n * (s.outer_radius_m * s.outer_radius_m - s.inner_radius_m * s.inner_radius_m) * std::sin(2.0 * kPi / n),
                1e-12);
    for (std::size_t t = 0; t < m.triangles.size(); ++t) EXPECT_NEAR(m.triangle_normal(t).z(), double(sign), 1e-12);
    // Every vertex lies in the plane, within [inner, outer]; both rims are n-gons at 2 pi k / n.
    int inner = 0, outer = 0;
    for (const auto& v : m.vertices_m) {
      EXPECT_NEAR(v.z(), s.z_m, 1e-15);
      const double r = std::hypot(v.x(), v.y());
      EXPECT_GE(r, s.inner_radius_m - 1e-15);
      EXPECT_LE(r, s.outer_radius_m + 1e-15);
      inner += std::abs(r - s.inner_radius_m) < 1e-12;
      outer += std::abs(r - s.outer_radius_m) < 1e-12;
    }
    EXPECT_EQ(inner, static_cast<int>(n));
    EXPECT_EQ(outer, static_cast<int>(n));
    // Quads about as long radially as tangentially: the triangle count stays ~ 2 n ln(Ro/Ri) n / (2 pi).
    EXPECT_LT(m.triangles.size(), static_cast<std::size_t>(2.5 * n * n * std::log(s.outer_radius_m / s.inner_radius_m) / (2 * kPi)));
  }
  AnnulusSpec bad;
  bad.outer_radius_m = bad.inner_radius_m;
  expect_throws_with([&] { make_annulus(bad); }, "outer_radius_m = 0.01");
  bad = {};
  bad.normal_sign = 0;
  expect_throws_with([&] { make_annulus(bad); }, "normal_sign = 0");
  bad = {};
  bad.inner_radius_m = 0.0;
  expect_throws_with([&] { make_annulus(bad); }, "inner_radius_m = 0");
}

TEST(ConeHopper, GeometryAndInwardUpwardNormals) {
  ConeHopperSpec s;
  s.wall_angle_from_horizontal_deg = 60.0;
  s.orifice_diameter_m = 0.01;
  s.height_m = 0.05;
  EXPECT_DOUBLE_EQ(cone_half_angle_from_vertical_deg(s), 30.0);
  EXPECT_NEAR(cone_top_diameter_m(s), 0.01 + 2.0 * 0.05 / std::tan(kPi / 3.0), 1e-15);
  const TriangleMesh m = make_cone_hopper(s);
  EXPECT_NO_THROW(validate(m));
  const double a = kPi / 3.0;
  const auto n = static_cast<double>(m.triangles.size() / 2);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    const Eigen::Vector3d c = (m.vertices_m[tri[0]] + m.vertices_m[tri[1]] + m.vertices_m[tri[2]]) / 3.0;
    const Eigen::Vector2d er = Eigen::Vector2d(c.x(), c.y()).normalized();
    const Eigen::Vector3d expected(-std::sin(a) * er.x(), -std::sin(a) * er.y(), std::cos(a));
    EXPECT_GT(m.triangle_normal(t).dot(expected), std::cos(2.0 * kPi / n));
    EXPECT_NEAR(m.triangle_normal(t).z(), std::cos(a), 1e-3);
  }
  for (const auto& v : m.vertices_m) {
    const double r_expected = 0.005 + v.z() / std::tan(a);
    EXPECT_NEAR(std::hypot(v.x(), v.y()), r_expected, 1e-15);
  }
  // Closed apex variant.
  s.orifice_diameter_m = 0.0;
  EXPECT_NO_THROW(validate(make_cone_hopper(s)));
}

TEST(PlateAndBox, AreasAndNormals) {
  const Eigen::Vector3d nrm = Eigen::Vector3d(1.0, 2.0, 2.0) / 3.0;
  const TriangleMesh p = make_plate(Eigen::Vector3d(0.1, 0.2, 0.3), nrm * 5.0, 0.02, 0.03, Eigen::Vector3d::UnitX());
  ASSERT_EQ(p.triangles.size(), 2u);
  EXPECT_NEAR(total_area(p), 4.0 * 0.02 * 0.03, 1e-15);
  for (std::size_t t = 0; t < 2; ++t) EXPECT_NEAR((p.triangle_normal(t) - nrm).norm(), 0.0, 1e-14);
  for (const auto& v : p.vertices_m) EXPECT_NEAR((v - Eigen::Vector3d(0.1, 0.2, 0.3)).dot(nrm), 0.0, 1e-15);

  const Eigen::Vector3d c(1.0, -2.0, 0.5), h(0.1, 0.2, 0.3);
  const TriangleMesh b = make_box_inward(c, h);
  ASSERT_EQ(b.triangles.size(), 12u);
  EXPECT_NEAR(total_area(b), 8.0 * (h.x() * h.y() + h.y() * h.z() + h.x() * h.z()), 1e-14);
  for (std::size_t t = 0; t < 12; ++t) {
    const auto& tri = b.triangles[t];
    const Eigen::Vector3d on_face = b.vertices_m[tri[0]];
    EXPECT_GT(b.triangle_normal(t).dot(c - on_face), 0.0);  // towards the inside
    EXPECT_NEAR(b.triangle_normal(t).cwiseAbs().maxCoeff(), 1.0, 1e-15);  // axis aligned
  }
}

TEST(MeshValidation, BadInputsNameTheField) {
  DrumShellSpec s;
  s.radius_m = -1.0;
  expect_throws_with([&] { make_drum_shell(s); }, "radius_m = -1");
  s = {};
  s.y_max_m = s.y_min_m;
  expect_throws_with([&] { make_drum_shell(s); }, "y_max_m");
  s = {};
  s.max_chord_error_m = 0.0;
  expect_throws_with([&] { make_drum_shell(s); }, "max_chord_error_m = 0");
  s = {};
  s.segments = 2;
  expect_throws_with([&] { make_drum_shell(s); }, "segments = 2");
  expect_throws_with([] { make_drum_shell(0.1, -0.2); }, "length_m = -0.2");
  DiscSpec d;
  d.normal_sign = 0;
  expect_throws_with([&] { make_disc(d); }, "normal_sign = 0");
  ConeHopperSpec c;
  c.wall_angle_from_horizontal_deg = 90.0;
  expect_throws_with([&] { make_cone_hopper(c); }, "wall_angle_from_horizontal_deg = 90");
  c = {};
  c.height_m = 0.0;
  expect_throws_with([&] { make_cone_hopper(c); }, "height_m = 0");
  expect_throws_with([] { make_plate(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1.0, 1.0); }, "normal");
  expect_throws_with([] { make_box_inward(Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, 0.0, 1.0)); },
                     "half_extents_m[1] = 0");

  TriangleMesh m;
  expect_throws_with([&] { validate(m, "body_mesh"); }, "body_mesh.triangles");
  m.vertices_m = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
  m.triangles = {{0, 1, 3}};
  expect_throws_with([&] { validate(m, "body_mesh"); }, "body_mesh.triangles[0] = {0, 1, 3}");
  m.triangles = {{0, 1, 1}};
  expect_throws_with([&] { validate(m, "body_mesh"); }, "three distinct vertices");
  m.vertices_m[2] = Eigen::Vector3d(2.0, 0.0, 0.0);  // collinear
  m.triangles = {{0, 1, 2}};
  expect_throws_with([&] { validate(m, "body_mesh"); }, "non-degenerate");
  m.vertices_m[2] = Eigen::Vector3d(0.0, NAN, 0.0);
  expect_throws_with([&] { validate(m, "body_mesh"); }, "body_mesh.vertices_m[2]");
}

class StlRoundTrip : public ::testing::Test {
 protected:
  std::string path(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("vgdr_test_mesh_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
    std::filesystem::create_directories(dir);
    dir_ = dir;
    return (dir / name).string();
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;
};

void expect_same_geometry(const TriangleMesh& a, const TriangleMesh& b, double tol) {
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (std::size_t t = 0; t < a.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE((a.vertices_m[a.triangles[t][k]] - b.vertices_m[b.triangles[t][k]]).norm(), tol)
          << "triangle " << t << " vertex " << k;
    }
  }
}

TEST_F(StlRoundTrip, BinaryAndAsciiWeldAndPreserveWinding) {
  // Box with float-exact coordinates: 8 shared vertices, 12 triangles.
  const TriangleMesh box = make_box_inward(Eigen::Vector3d(0.5, 0.25, -0.125), Eigen::Vector3d(0.125, 0.25, 0.5));
  const std::string bin = path("box.stl"), asc = path("box_ascii.stl");
  save_stl_binary(bin, box);
  save_stl_ascii(asc, box, "box");
  EXPECT_EQ(std::filesystem::file_size(bin), 84u + 50u * 12u);
  for (const std::string& f : {bin, asc}) {
    const TriangleMesh m = load_stl(f);
    EXPECT_EQ(m.vertices_m.size(), 8u) << f;
    expect_same_geometry(box, m, 0.0);
    for (std::size_t t = 0; t < 12; ++t) EXPECT_NEAR((m.triangle_normal(t) - box.triangle_normal(t)).norm(), 0.0, 1e-15);
  }
  // Non-float-exact drum shell: binary keeps float precision (relative 6e-8), ASCII is exact.
  const TriangleMesh shell = make_drum_shell(0.045, 0.01, 1e-4);
  save_stl_binary(bin, shell);
  save_stl_ascii(asc, shell);
  const TriangleMesh mb = load_stl(bin), ma = load_stl(asc);
  EXPECT_EQ(mb.vertices_m.size(), shell.vertices_m.size());
  EXPECT_EQ(ma.vertices_m.size(), shell.vertices_m.size());
  expect_same_geometry(shell, mb, 0.05 * 6e-8);
  expect_same_geometry(shell, ma, 0.0);
  // Millimetre file with jittered duplicates: scaled and welded.
  {
    std::ofstream out(asc);
    out << "solid mm\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 10 0 0\n vertex 0 10 0\n"
           " endloop\n endfacet\n facet normal 0 0 1\n outer loop\n vertex 10.0000001 0 0\n"
           " vertex 10 10 0\n vertex 0 10.0000001 0\n endloop\n endfacet\nendsolid mm\n";
  }
  StlLoadOptions opt;
  opt.scale_to_m = 1e-3;
  opt.weld_tolerance_m = 1e-9;
  const TriangleMesh mm = load_stl(asc, opt);
  EXPECT_EQ(mm.vertices_m.size(), 4u);
  ASSERT_EQ(mm.triangles.size(), 2u);
  EXPECT_NEAR(total_area(mm), 1e-4, 1e-15);
  opt.weld_tolerance_m = 0.0;
  EXPECT_EQ(load_stl(asc, opt).vertices_m.size(), 6u);
}

TEST_F(StlRoundTrip, ErrorsNameTheFile) {
  const std::string missing = path("does_not_exist.stl");
  try {
    load_stl(missing);
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(missing));
  }
  const std::string junk = path("junk.stl");
  { std::ofstream(junk) << "this is not an STL file at all"; }
  try {
    load_stl(junk);
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(junk));
  }
  const std::string bad_vertex = path("bad_vertex.stl");
  { std::ofstream(bad_vertex) << "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\nendloop\nendfacet\nendsolid\n"; }
  try {
    load_stl(bad_vertex);
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(bad_vertex));
    EXPECT_THAT(e.what(), HasSubstr("facet 0"));
  }
  StlLoadOptions opt;
  opt.scale_to_m = 0.0;
  expect_throws_with([&] { load_stl(junk, opt); }, "scale_to_m = 0");
}

// A small mesh fits in the stream's buffer, so a full disk shows only when the file is closed: both
// writers still report it, naming the file.
TEST(StlWrite, AFullDiskIsAnErrorNamingTheFile) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  const TriangleMesh box = make_box_inward(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(1e-2));
  for (const bool binary : {true, false}) {
    try {
      binary ? save_stl_binary("/dev/full", box) : save_stl_ascii("/dev/full", box, "box");
      ADD_FAILURE() << (binary ? "binary" : "ASCII") << ": a write to a full device did not throw";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr("STL file '/dev/full': write failed"));
    }
  }
}

// Found by fuzzing (tests/data/fuzz/stl/): a vertex at 1.1e39 m with the default 1e-7 m weld
// tolerance made a weld-grid cell index beyond long long (undefined behaviour). The far vertex is
// now read as its own vertex, and the rest welds as before.
TEST(StlFuzzFindings, AFarVertexDoesNotOverflowTheWeldGrid) {
  const TriangleMesh m = load_stl(std::string(VGDR_TEST_DATA_DIR) + "/fuzz/stl/weld_cell_index_overflow.stl");
  EXPECT_EQ(m.vertices_m.size(), 5u);
  EXPECT_EQ(m.triangles.size(), 4u);
  double z_max = 0.0;
  for (const auto& v : m.vertices_m) z_max = std::max(z_max, v.z());
  EXPECT_EQ(z_max, 1.1e39);
}

}  // namespace
}  // namespace vgdr::particles
