#include "particles/field_error.h"
#include "particles/mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <tuple>

namespace vgdr::particles {
namespace {

using detail::bad;

void require_positive(const std::string& field, double v) {
  if (!(std::isfinite(v) && v > 0.0)) bad(field, format_number(v), "finite and > 0");
}

void require_finite(const std::string& field, double v) {
  if (!std::isfinite(v)) bad(field, format_number(v), "finite");
}

void check_segments(const std::string& field, std::uint32_t segments) {
  if (segments != 0 && segments < 3) bad(field, std::to_string(segments), "0 (from error bound) or >= 3");
}

// Tessellation of a circular rim: `segments` (0 or >= 3) and, when segments == 0, the sagitta bound
// 0 < max_chord_error_m < the rim radius (named radius_field in the message).
void check_rim_tessellation(std::uint32_t segments, double max_chord_error_m, const std::string& radius_field,
                            double radius_m) {
  check_segments("segments", segments);
  if (segments != 0) return;
  require_positive("max_chord_error_m", max_chord_error_m);
  if (!(max_chord_error_m < radius_m)) {
    std::string allowed = "< ";
    allowed.append(radius_field).append(" = ").append(format_number(radius_m));
    bad("max_chord_error_m", format_number(max_chord_error_m), allowed);
  }
}

void check_normal_sign(int normal_sign) {
  if (normal_sign != 1 && normal_sign != -1) bad("normal_sign", std::to_string(normal_sign), "+1 or -1");
}

// Orients every triangle so that its normal has a positive component along `desired(centroid)`.
template <class F>
void orient(TriangleMesh& mesh, F desired) {
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    auto& tri = mesh.triangles[t];
    const Eigen::Vector3d& a = mesh.vertices_m[tri[0]];
    const Eigen::Vector3d& b = mesh.vertices_m[tri[1]];
    const Eigen::Vector3d& c = mesh.vertices_m[tri[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.dot(desired((a + b + c) / 3.0)) < 0.0) std::swap(tri[1], tri[2]);
  }
}

// Adds the triangles joining ring A (outer, indices a0 .. a0+ma-1 at angles 2 pi i / ma) and ring B
// (inner, b0 .. b0+mb-1 at angles 2 pi j / mb) by merging the two angle sequences.
void stitch_rings(TriangleMesh& mesh, std::uint32_t a0, std::uint32_t ma, std::uint32_t b0, std::uint32_t mb) {
  std::uint32_t i = 0, j = 0;
  while (i < ma || j < mb) {
    const double next_a = static_cast<double>(i + 1) / ma;
    const double next_b = static_cast<double>(j + 1) / mb;
    if (j == mb || (i < ma && next_a <= next_b)) {
      mesh.triangles.push_back({a0 + i, a0 + (i + 1) % ma, b0 + j % mb});
      ++i;
    } else {
      mesh.triangles.push_back({a0 + i % ma, b0 + (j + 1) % mb, b0 + j});
      ++j;
    }
  }
}

}  // namespace

Eigen::Vector3d TriangleMesh::triangle_normal(std::size_t t) const {
  const auto& tri = triangles[t];
  const Eigen::Vector3d n =
      (vertices_m[tri[1]] - vertices_m[tri[0]]).cross(vertices_m[tri[2]] - vertices_m[tri[0]]);
  return n.normalized();
}

double TriangleMesh::triangle_area_m2(std::size_t t) const {
  const auto& tri = triangles[t];
  return 0.5 * (vertices_m[tri[1]] - vertices_m[tri[0]]).cross(vertices_m[tri[2]] - vertices_m[tri[0]]).norm();
}

void validate(const TriangleMesh& mesh, const std::string& what) {
  if (mesh.triangles.empty()) bad(what + ".triangles", "[] (empty)", "at least one triangle");
  for (std::size_t i = 0; i < mesh.vertices_m.size(); ++i) {
    if (!mesh.vertices_m[i].allFinite()) {
      bad(what + ".vertices_m[" + std::to_string(i) + "]", "non-finite", "finite coordinates");
    }
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const std::string field = what + ".triangles[" + std::to_string(t) + "]";
    std::ostringstream value_stream;  // (not operator+: GCC 12 -Wrestrict false positive)
    value_stream << '{' << tri[0] << ", " << tri[1] << ", " << tri[2] << '}';
    const std::string value = value_stream.str();
    for (auto v : tri) {
      if (v >= mesh.vertices_m.size()) {
        bad(field, value, "indices < vertex count " + std::to_string(mesh.vertices_m.size()));
      }
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) bad(field, value, "three distinct vertices");
    const Eigen::Vector3d& a = mesh.vertices_m[tri[0]];
    const Eigen::Vector3d e1 = mesh.vertices_m[tri[1]] - a, e2 = mesh.vertices_m[tri[2]] - a;
    const double scale = std::max(e1.squaredNorm(), e2.squaredNorm());
    if (!(e1.cross(e2).norm() > 1e-12 * scale) || scale == 0.0) bad(field, value, "non-degenerate (area > 0)");
  }
}

double polygon_sagitta_m(double radius_m, std::uint32_t segments) {
  return radius_m * (1.0 - std::cos(std::numbers::pi / static_cast<double>(segments)));
}

std::uint32_t segments_for_chord_error(double radius_m, double max_chord_error_m) {
  require_positive("radius_m", radius_m);
  require_positive("max_chord_error_m", max_chord_error_m);
  if (max_chord_error_m >= radius_m) return 3;
  // Small-angle estimate n ~ pi sqrt(R / 2e), then correct to the exact smallest n.
  double estimate = std::numbers::pi * std::sqrt(radius_m / (2.0 * max_chord_error_m));
  if (estimate > 1e8) bad("max_chord_error_m", format_number(max_chord_error_m), "large enough that n <= 1e8 segments");
  auto n = static_cast<std::uint32_t>(std::max(3.0, std::floor(estimate) - 2.0));
  while (polygon_sagitta_m(radius_m, n) > max_chord_error_m) ++n;
  while (n > 3 && polygon_sagitta_m(radius_m, n - 1) <= max_chord_error_m) --n;
  return n;
}

void validate(const DrumShellSpec& s) {
  require_positive("radius_m", s.radius_m);
  require_finite("y_min_m", s.y_min_m);
  require_finite("y_max_m", s.y_max_m);
  if (!(s.y_max_m > s.y_min_m)) bad("y_max_m", format_number(s.y_max_m), "> y_min_m = " + format_number(s.y_min_m));
  check_rim_tessellation(s.segments, s.max_chord_error_m, "radius_m", s.radius_m);
}

std::uint32_t drum_shell_segments(const DrumShellSpec& s) {
  validate(s);
  return s.segments != 0 ? s.segments : segments_for_chord_error(s.radius_m, s.max_chord_error_m);
}

TriangleMesh make_drum_shell(const DrumShellSpec& s) {
  const std::uint32_t n = drum_shell_segments(s);
  TriangleMesh mesh;
  mesh.vertices_m.reserve(2 * n);
  for (std::uint32_t k = 0; k < n; ++k) {
    const double theta = 2.0 * std::numbers::pi * k / n;
    const double cx = s.radius_m * std::cos(theta), cz = s.radius_m * std::sin(theta);
    mesh.vertices_m.emplace_back(cx, s.y_min_m, cz);  // 2k
    mesh.vertices_m.emplace_back(cx, s.y_max_m, cz);  // 2k+1
  }
  mesh.triangles.reserve(2 * n);
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::uint32_t k1 = (k + 1) % n;
    mesh.triangles.push_back({2 * k, 2 * k + 1, 2 * k1});
    mesh.triangles.push_back({2 * k1, 2 * k + 1, 2 * k1 + 1});
  }
  orient(mesh, [](const Eigen::Vector3d& c) { return Eigen::Vector3d(-c.x(), 0.0, -c.z()); });
  return mesh;
}

TriangleMesh make_drum_shell(double radius_m, double length_m, double max_chord_error_m) {
  require_positive("length_m", length_m);
  DrumShellSpec s;
  s.radius_m = radius_m;
  s.y_min_m = -0.5 * length_m;
  s.y_max_m = 0.5 * length_m;
  s.max_chord_error_m = max_chord_error_m;
  return make_drum_shell(s);
}

void validate(const DiscSpec& s) {
  require_positive("radius_m", s.radius_m);
  require_finite("y_m", s.y_m);
  check_normal_sign(s.normal_sign);
  check_rim_tessellation(s.segments, s.max_chord_error_m, "radius_m", s.radius_m);
}

TriangleMesh make_disc(const DiscSpec& s) {
  validate(s);
  const std::uint32_t n =
      s.segments != 0 ? s.segments : segments_for_chord_error(s.radius_m, s.max_chord_error_m);
  TriangleMesh mesh;
  auto add_ring = [&](double r, std::uint32_t m) {
    const auto first = static_cast<std::uint32_t>(mesh.vertices_m.size());
    for (std::uint32_t k = 0; k < m; ++k) {
      const double theta = 2.0 * std::numbers::pi * k / m;
      mesh.vertices_m.emplace_back(r * std::cos(theta), s.y_m, r * std::sin(theta));
    }
    return first;
  };
  // Graded rings: the edge length grows by 1.5x per ring up to radius/4; the radial step equals the
  // current edge length, so triangles stay roughly equilateral.
  const double max_edge = 0.25 * s.radius_m;
  double r = s.radius_m;
  std::uint32_t m = n;
  double edge = 2.0 * std::numbers::pi * r / m;
  std::uint32_t ring = add_ring(r, m);
  while (true) {
    const double next_edge = std::min(1.5 * edge, std::max(max_edge, edge));
    const double next_r = r - edge;
    if (next_r < 0.75 * next_edge) break;
    const auto next_m = static_cast<std::uint32_t>(
        std::clamp(std::lround(2.0 * std::numbers::pi * next_r / next_edge), 6L, static_cast<long>(m)));
    const std::uint32_t next_ring = add_ring(next_r, next_m);
    stitch_rings(mesh, ring, m, next_ring, next_m);
    r = next_r, m = next_m, edge = next_edge, ring = next_ring;
  }
  const auto centre = static_cast<std::uint32_t>(mesh.vertices_m.size());
  mesh.vertices_m.emplace_back(0.0, s.y_m, 0.0);
  for (std::uint32_t k = 0; k < m; ++k) mesh.triangles.push_back({ring + k, ring + (k + 1) % m, centre});
  const Eigen::Vector3d up(0.0, static_cast<double>(s.normal_sign), 0.0);
  orient(mesh, [&](const Eigen::Vector3d&) { return up; });
  return mesh;
}

void validate(const AnnulusSpec& s) {
  require_positive("inner_radius_m", s.inner_radius_m);
  require_finite("outer_radius_m", s.outer_radius_m);
  if (!(s.outer_radius_m > s.inner_radius_m)) {
    bad("outer_radius_m", format_number(s.outer_radius_m), "> inner_radius_m = " + format_number(s.inner_radius_m));
  }
  require_finite("z_m", s.z_m);
  check_normal_sign(s.normal_sign);
  check_rim_tessellation(s.segments, s.max_chord_error_m, "inner_radius_m", s.inner_radius_m);
}

TriangleMesh make_annulus(const AnnulusSpec& s) {
  validate(s);
  const std::uint32_t n =
      s.segments != 0 ? s.segments : segments_for_chord_error(s.outer_radius_m, s.max_chord_error_m);
  // Geometric ring radii from the inner to the outer rim; the last step is stretched to end exactly
  // on the outer rim.
  const double growth = 1.0 + 2.0 * std::numbers::pi / n;
  const auto steps = static_cast<std::uint32_t>(
      std::max(1.0, std::round(std::log(s.outer_radius_m / s.inner_radius_m) / std::log(growth))));
  TriangleMesh mesh;
  std::uint32_t prev = 0;
  for (std::uint32_t j = 0; j <= steps; ++j) {
    const double r = s.inner_radius_m * std::pow(s.outer_radius_m / s.inner_radius_m, static_cast<double>(j) / steps);
    const auto first = static_cast<std::uint32_t>(mesh.vertices_m.size());
    for (std::uint32_t k = 0; k < n; ++k) {
      const double theta = 2.0 * std::numbers::pi * k / n;
      mesh.vertices_m.emplace_back(r * std::cos(theta), r * std::sin(theta), s.z_m);
    }
    if (j > 0) stitch_rings(mesh, first, n, prev, n);
    prev = first;
  }
  const Eigen::Vector3d up(0.0, 0.0, static_cast<double>(s.normal_sign));
  orient(mesh, [&](const Eigen::Vector3d&) { return up; });
  return mesh;
}

void validate(const ConeHopperSpec& s) {
  const double a = s.wall_angle_from_horizontal_deg;
  if (!(std::isfinite(a) && a > 0.0 && a < 90.0)) bad("wall_angle_from_horizontal_deg", format_number(a), "in (0, 90)");
  if (!(std::isfinite(s.orifice_diameter_m) && s.orifice_diameter_m >= 0.0)) {
    bad("orifice_diameter_m", format_number(s.orifice_diameter_m), "finite and >= 0");
  }
  require_positive("height_m", s.height_m);
  check_segments("segments", s.segments);
  if (s.segments == 0) require_positive("max_chord_error_m", s.max_chord_error_m);
}

double cone_half_angle_from_vertical_deg(const ConeHopperSpec& s) { return 90.0 - s.wall_angle_from_horizontal_deg; }

double cone_top_diameter_m(const ConeHopperSpec& s) {
  const double a = s.wall_angle_from_horizontal_deg * std::numbers::pi / 180.0;
  return s.orifice_diameter_m + 2.0 * s.height_m / std::tan(a);
}

TriangleMesh make_cone_hopper(const ConeHopperSpec& s) {
  validate(s);
  const double r0 = 0.5 * s.orifice_diameter_m;
  const double r1 = 0.5 * cone_top_diameter_m(s);
  const std::uint32_t n = s.segments != 0 ? s.segments : segments_for_chord_error(r1, s.max_chord_error_m);
  const double a = s.wall_angle_from_horizontal_deg * std::numbers::pi / 180.0;
  TriangleMesh mesh;
  const bool apex = (r0 == 0.0);
  for (std::uint32_t k = 0; k < n; ++k) {
    const double theta = 2.0 * std::numbers::pi * k / n;
    const double c = std::cos(theta), sn = std::sin(theta);
    mesh.vertices_m.emplace_back(r1 * c, r1 * sn, s.height_m);  // k: top ring
  }
  if (apex) {
    mesh.vertices_m.emplace_back(0.0, 0.0, 0.0);
    for (std::uint32_t k = 0; k < n; ++k) mesh.triangles.push_back({k, (k + 1) % n, n});
  } else {
    for (std::uint32_t k = 0; k < n; ++k) {
      const double theta = 2.0 * std::numbers::pi * k / n;
      mesh.vertices_m.emplace_back(r0 * std::cos(theta), r0 * std::sin(theta), 0.0);  // n + k
    }
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::uint32_t k1 = (k + 1) % n;
      mesh.triangles.push_back({k, k1, n + k});
      mesh.triangles.push_back({n + k, k1, n + k1});
    }
  }
  orient(mesh, [&](const Eigen::Vector3d& c) {
    const Eigen::Vector2d er = Eigen::Vector2d(c.x(), c.y()).normalized();
    return Eigen::Vector3d(-std::sin(a) * er.x(), -std::sin(a) * er.y(), std::cos(a));
  });
  return mesh;
}

TriangleMesh make_plate(const Eigen::Vector3d& center_m, const Eigen::Vector3d& normal, double half_extent_u_m,
                        double half_extent_v_m, const Eigen::Vector3d& u_direction) {
  if (!center_m.allFinite()) bad("center_m", "non-finite", "finite");
  if (!(normal.allFinite() && normal.norm() > 0.0)) bad("normal", "zero or non-finite", "finite, non-zero");
  require_positive("half_extent_u_m", half_extent_u_m);
  require_positive("half_extent_v_m", half_extent_v_m);
  if (!u_direction.allFinite()) bad("u_direction", "non-finite", "finite");
  const Eigen::Vector3d nz = normal.normalized();
  Eigen::Vector3d u = u_direction - u_direction.dot(nz) * nz;
  if (u.norm() <= 1e-12 * std::max(1.0, u_direction.norm())) {
    // Deterministic perpendicular: the coordinate axis least aligned with the normal.
    Eigen::Index axis = 0;
    nz.cwiseAbs().minCoeff(&axis);
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
    u = e - e.dot(nz) * nz;
  }
  u.normalize();
  const Eigen::Vector3d v = nz.cross(u);
  TriangleMesh mesh;
  const Eigen::Vector3d du = half_extent_u_m * u, dv = half_extent_v_m * v;
  mesh.vertices_m = {center_m - du - dv, center_m + du - dv, center_m + du + dv, center_m - du + dv};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  orient(mesh, [&](const Eigen::Vector3d&) { return nz; });
  return mesh;
}

TriangleMesh make_box_inward(const Eigen::Vector3d& center_m, const Eigen::Vector3d& half_extents_m) {
  if (!center_m.allFinite()) bad("center_m", "non-finite", "finite");
  for (int i = 0; i < 3; ++i) require_positive("half_extents_m[" + std::to_string(i) + "]", half_extents_m[i]);
  TriangleMesh mesh;
  for (int k = 0; k < 8; ++k) {
    mesh.vertices_m.push_back(center_m + Eigen::Vector3d((k & 1) ? half_extents_m.x() : -half_extents_m.x(),
                                                         (k & 2) ? half_extents_m.y() : -half_extents_m.y(),
                                                         (k & 4) ? half_extents_m.z() : -half_extents_m.z()));
  }
  // Faces as quads of corner bit patterns: x-, x+, y-, y+, z-, z+.
  const std::uint32_t quads[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    mesh.triangles.push_back({q[0], q[1], q[2]});
    mesh.triangles.push_back({q[0], q[2], q[3]});
  }
  orient(mesh, [&](const Eigen::Vector3d& c) {
    // Inward: towards the centre along the face's axis.
    const Eigen::Vector3d d = (c - center_m).cwiseQuotient(half_extents_m);
    Eigen::Index axis = 0;
    d.cwiseAbs().maxCoeff(&axis);
    return Eigen::Vector3d(-Eigen::Vector3d::Unit(axis) * d[axis]);
  });
  return mesh;
}

TriangleMesh merge_meshes(const std::vector<TriangleMesh>& meshes) {
  TriangleMesh out;
  for (const auto& m : meshes) {
    const auto base = static_cast<std::uint32_t>(out.vertices_m.size());
    out.vertices_m.insert(out.vertices_m.end(), m.vertices_m.begin(), m.vertices_m.end());
    for (const auto& t : m.triangles) out.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  return out;
}


namespace {

[[noreturn]] void stl_error(const std::string& path, const std::string& what) {
  throw std::runtime_error("STL file '" + path + "': " + what);
}

// Welds vertices closer than tol using a hash grid of cell size tol (27-cell neighbourhood); the
// first vertex seen in a cluster is kept. Deterministic.
class Welder {
 public:
  explicit Welder(double tol) : tol_(tol) {}
  std::uint32_t add(const Eigen::Vector3d& p, std::vector<Eigen::Vector3d>& verts) {
    if (tol_ > 0.0) {
      const Key k = key(p);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            auto it = cells_.find({std::get<0>(k) + dx, std::get<1>(k) + dy, std::get<2>(k) + dz});
            if (it == cells_.end()) continue;
            for (auto idx : it->second) {
              if ((verts[idx] - p).norm() <= tol_) return idx;
            }
          }
      const auto idx = static_cast<std::uint32_t>(verts.size());
      verts.push_back(p);
      cells_[k].push_back(idx);
      return idx;
    }
    auto it = exact_.find({p.x(), p.y(), p.z()});
    if (it != exact_.end()) return it->second;
    const auto idx = static_cast<std::uint32_t>(verts.size());
    verts.push_back(p);
    exact_[{p.x(), p.y(), p.z()}] = idx;
    return idx;
  }

 private:
  using Key = std::tuple<long long, long long, long long>;
  // Cell indices beyond +-2^62 (a far vertex or a tiny tolerance) share the outermost cell: that costs
  // only distance tests, as the weld itself compares distances (found by fuzzing: 1e39 / 1e-7 does not
  // fit a long long).
  static long long cell(double x_over_tol) {
    constexpr double kMaxCell = 0x1p62;
    return static_cast<long long>(std::clamp(std::floor(x_over_tol), -kMaxCell, kMaxCell));
  }
  Key key(const Eigen::Vector3d& p) const {
    return {cell(p.x() / tol_), cell(p.y() / tol_), cell(p.z() / tol_)};
  }
  double tol_;
  std::map<Key, std::vector<std::uint32_t>> cells_;
  std::map<std::tuple<double, double, double>, std::uint32_t> exact_;
};

void add_facet(TriangleMesh& mesh, Welder& welder, const Eigen::Vector3d v[3]) {
  std::array<std::uint32_t, 3> tri{};
  for (int k = 0; k < 3; ++k) tri[k] = welder.add(v[k], mesh.vertices_m);
  if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) return;  // collapsed by welding
  const Eigen::Vector3d& a = mesh.vertices_m[tri[0]];
  if ((mesh.vertices_m[tri[1]] - a).cross(mesh.vertices_m[tri[2]] - a).norm() == 0.0) return;  // degenerate
  mesh.triangles.push_back(tri);
}

}  // namespace

TriangleMesh load_stl(const std::string& path, const StlLoadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) stl_error(path, "cannot open");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_stl(data, path, options);
}

TriangleMesh parse_stl(std::string_view bytes, const std::string& path, const StlLoadOptions& options) {
  if (!(std::isfinite(options.scale_to_m) && options.scale_to_m > 0.0)) {
    bad("scale_to_m", format_number(options.scale_to_m), "finite and > 0");
  }
  if (!(std::isfinite(options.weld_tolerance_m) && options.weld_tolerance_m >= 0.0)) {
    bad("weld_tolerance_m", format_number(options.weld_tolerance_m), "finite and >= 0");
  }
  const std::string data(bytes);
  TriangleMesh mesh;
  Welder welder(options.weld_tolerance_m);
  bool binary = true;
  std::uint32_t count = 0;
  if (data.size() >= 84) {
    std::memcpy(&count, data.data() + 80, 4);
    binary = (data.size() == 84 + 50ull * count);
  } else {
    binary = false;
  }
  const bool starts_solid = data.rfind("solid", 0) == 0;
  if (!binary && !starts_solid) {
    stl_error(path, "neither binary STL (size " + std::to_string(data.size()) +
                        " != 84 + 50 * triangle count) nor ASCII STL (no leading 'solid')");
  }
  if (binary) {
    for (std::uint32_t f = 0; f < count; ++f) {
      const char* rec = data.data() + 84 + 50ull * f;
      float vals[12];
      std::memcpy(vals, rec, sizeof vals);
      Eigen::Vector3d v[3];
      for (int k = 0; k < 3; ++k) {
        v[k] = options.scale_to_m *
               Eigen::Vector3d(vals[3 + 3 * k], vals[4 + 3 * k], vals[5 + 3 * k]);
        if (!v[k].allFinite()) stl_error(path, "non-finite vertex in facet " + std::to_string(f));
      }
      add_facet(mesh, welder, v);
    }
  } else {
    std::istringstream s(data);
    std::string word;
    std::size_t facet = 0;
    Eigen::Vector3d v[3];
    int nv = 0;
    while (s >> word) {
      if (word == "vertex") {
        double xyz[3];
        if (!(s >> xyz[0] >> xyz[1] >> xyz[2])) {
          stl_error(path, "malformed vertex in facet " + std::to_string(facet));
        }
        if (nv >= 3) stl_error(path, "more than 3 vertices in facet " + std::to_string(facet));
        v[nv++] = options.scale_to_m * Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
        if (!v[nv - 1].allFinite()) stl_error(path, "non-finite vertex in facet " + std::to_string(facet));
      } else if (word == "endfacet") {
        if (nv != 3) stl_error(path, "facet " + std::to_string(facet) + " has " + std::to_string(nv) + " vertices");
        add_facet(mesh, welder, v);
        nv = 0;
        ++facet;
      }
    }
    if (facet == 0) stl_error(path, "ASCII STL without facets");
  }
  if (mesh.triangles.empty()) stl_error(path, "no non-degenerate triangles");
  return mesh;
}

void save_stl_binary(const std::string& path, const TriangleMesh& mesh) {
  std::ofstream out(path, std::ios::binary);
  if (!out) stl_error(path, "cannot open for writing");
  char header[80] = {};
  std::memcpy(header, "vgdr binary STL", 15);
  out.write(header, 80);
  const auto count = static_cast<std::uint32_t>(mesh.triangles.size());
  out.write(reinterpret_cast<const char*>(&count), 4);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    float vals[12];
    const Eigen::Vector3d n = mesh.triangle_normal(t);
    for (int k = 0; k < 3; ++k) vals[k] = static_cast<float>(n[k]);
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) vals[3 + 3 * j + k] = static_cast<float>(mesh.vertices_m[mesh.triangles[t][j]][k]);
    out.write(reinterpret_cast<const char*>(vals), sizeof vals);
    const std::uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
  out.close();  // flushes: a failure of the last buffer shows here
  if (!out) stl_error(path, "write failed");
}

void save_stl_ascii(const std::string& path, const TriangleMesh& mesh, const std::string& solid_name) {
  std::ofstream out(path);
  if (!out) stl_error(path, "cannot open for writing");
  out.precision(17);
  out << "solid " << solid_name << "\n";
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3d n = mesh.triangle_normal(t);
    out << "  facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n    outer loop\n";
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d& v = mesh.vertices_m[mesh.triangles[t][j]];
      out << "      vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
    }
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid " << solid_name << "\n";
  out.close();  // flushes: a failure of the last buffer shows here
  if (!out) stl_error(path, "write failed");
}

}  // namespace vgdr::particles
