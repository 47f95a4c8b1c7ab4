// Triangle meshes for DEM walls: procedural builders (drum shell, end discs, cone hopper, plates,
// boxes) and STL input/output. All coordinates are in the wall BODY frame, metres. Triangle winding
// is counter-clockwise seen from the side the unit normal (v1 - v0) x (v2 - v0) points to; every
// builder orients that normal towards the material (the side particles live on).
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vgdr::particles {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices_m;                  // body frame, metres
  std::vector<std::array<std::uint32_t, 3>> triangles;      // indices into vertices_m

  // Unit normal (v1 - v0) x (v2 - v0) / |...| of triangle `t`. Precondition: t < triangles.size(),
  // triangle not degenerate.
  Eigen::Vector3d triangle_normal(std::size_t t) const;
  // Area of triangle `t`, m^2.
  double triangle_area_m2(std::size_t t) const;
};

// Throws std::invalid_argument (naming `<what>.vertices_m[i]` / `<what>.triangles[t]`) if a vertex is
// not finite, an index is out of range, a triangle repeats a vertex or has (numerically) zero area,
// or the mesh has no triangles.
void validate(const TriangleMesh& mesh, const std::string& what = "mesh");

// Sagitta (max distance between a circle of radius R and its inscribed regular n-gon), metres:
// R (1 - cos(pi / n)).
double polygon_sagitta_m(double radius_m, std::uint32_t segments);

// Smallest n >= 3 with polygon_sagitta_m(radius_m, n) <= max_chord_error_m.
std::uint32_t segments_for_chord_error(double radius_m, double max_chord_error_m);

// Default tessellation error bound: 2 um = 1e-3 of the default 2 mm particle diameter.
inline constexpr double kDefaultMaxChordErrorM = 2e-6;

// Cylindrical drum shell about the body y-axis, y in [y_min_m, y_max_m], open ends, normals facing
// INWARD (towards the axis). Vertices lie on the true cylinder at angles 2 pi k / n measured in the
// body x-z plane from +x towards +z; each of the n facets is one quad (2 triangles) spanning the full
// length. For a sphere inside the cylinder the facet contact depth exceeds the true depth by at most
// the sagitta R (1 - cos(pi/n)).
struct DrumShellSpec {
  double radius_m = 0.1016;            // inner radius of the drum, m (> 0)
  double y_min_m = -0.127;             // start of the shell along the body y-axis, m
  double y_max_m = 0.127;              // end of the shell, m (> y_min_m)
  double max_chord_error_m = kDefaultMaxChordErrorM;  // sagitta bound, m (0 < e < radius_m)
  std::uint32_t segments = 0;          // facets around; 0 = smallest n meeting max_chord_error_m, else >= 3
};
void validate(const DrumShellSpec& spec);
// Number of facets around that make_drum_shell(spec) uses.
std::uint32_t drum_shell_segments(const DrumShellSpec& spec);
TriangleMesh make_drum_shell(const DrumShellSpec& spec);
// Convenience: y in [-length/2, +length/2].
TriangleMesh make_drum_shell(double radius_m, double length_m,
                             double max_chord_error_m = kDefaultMaxChordErrorM);

// Flat disc of radius radius_m in the plane y = y_m (end cap of a drum about y). The rim is the
// regular n-gon at angles 2 pi k / n (the same vertices as make_drum_shell with the same radius and
// error bound); the interior uses graded rings (triangles grow towards the centre) so that a particle
// touches only a few triangles. normal_sign = +1: normals along +y, -1: along -y.
struct DiscSpec {
  double radius_m = 0.1016;            // m (> 0)
  double y_m = 0.0;                    // plane position along body y, m
  int normal_sign = +1;                // +1 or -1
  double max_chord_error_m = kDefaultMaxChordErrorM;  // rim sagitta bound, m (0 < e < radius_m)
  std::uint32_t segments = 0;          // rim segments; 0 = from max_chord_error_m, else >= 3
};
void validate(const DiscSpec& spec);
TriangleMesh make_disc(const DiscSpec& spec);

// Flat annulus (ring plate) in the body plane z = z_m, centred on the z-axis, between inner_radius_m
// (a circular hole: the orifice of a flat-bottomed silo) and outer_radius_m (hopper frame as
// make_cone_hopper: axis along body z). Both rims are regular n-gons at angles 2 pi k / n with n from
// the sagitta bound at the OUTER radius (the inner rim is then within the bound too); the rings in
// between are spaced geometrically, r_{j+1} = r_j (1 + 2 pi / n), so each quad's radial and
// tangential sides are about equal. normal_sign = +1: normals along +z, -1: along -z.
struct AnnulusSpec {
  double inner_radius_m = 0.01;        // hole radius, m (> 0)
  double outer_radius_m = 0.05;        // outer rim radius, m (> inner_radius_m)
  double z_m = 0.0;                    // plane position along body z, m
  int normal_sign = +1;                // +1 or -1
  double max_chord_error_m = kDefaultMaxChordErrorM;  // rim sagitta bound, m (0 < e < inner_radius_m)
  std::uint32_t segments = 0;          // segments around; 0 = from max_chord_error_m, else >= 3
};
void validate(const AnnulusSpec& spec);
TriangleMesh make_annulus(const AnnulusSpec& spec);

// Conical hopper wall, axis along body +z, apex down, open at the orifice (z = 0, diameter
// orifice_diameter_m) and at the top (z = height_m). wall_angle_from_horizontal_deg is the angle
// between the wall and the horizontal; the usual hopper half-angle from the vertical is
// 90 deg - wall angle. The inward (material-side) normal is -sin(a) e_r + cos(a) e_z with
// a = wall angle from horizontal. Facets: n quads along the generators (each quad is planar), n from
// the sagitta bound at the top radius.
struct ConeHopperSpec {
  double wall_angle_from_horizontal_deg = 60.0;  // deg, in (0, 90)
  double orifice_diameter_m = 0.01;              // m (>= 0; 0 = closed apex)
  double height_m = 0.05;                        // vertical extent, m (> 0)
  double max_chord_error_m = kDefaultMaxChordErrorM;  // sagitta bound at the top ring, m (> 0)
  std::uint32_t segments = 0;                    // 0 = from max_chord_error_m, else >= 3
};
void validate(const ConeHopperSpec& spec);
double cone_half_angle_from_vertical_deg(const ConeHopperSpec& spec);  // 90 - wall angle
double cone_top_diameter_m(const ConeHopperSpec& spec);
TriangleMesh make_cone_hopper(const ConeHopperSpec& spec);

// Flat rectangle (2 triangles) centred at center_m with unit normal `normal` (towards the material).
// In-plane axes: u = normalised projection of u_direction onto the plane (if u_direction is zero or
// parallel to the normal, a deterministic perpendicular is chosen), v = normal x u. Extent:
// [-half_extent_u_m, +half_extent_u_m] x [-half_extent_v_m, +half_extent_v_m].
TriangleMesh make_plate(const Eigen::Vector3d& center_m, const Eigen::Vector3d& normal,
                        double half_extent_u_m, double half_extent_v_m,
                        const Eigen::Vector3d& u_direction = Eigen::Vector3d::Zero());

// Closed axis-aligned box (12 triangles) with all normals pointing INTO the box.
TriangleMesh make_box_inward(const Eigen::Vector3d& center_m, const Eigen::Vector3d& half_extents_m);

// Concatenate meshes (indices re-based). No welding.
TriangleMesh merge_meshes(const std::vector<TriangleMesh>& meshes);

// STL input. Detects binary vs ASCII (binary iff the size is 84 + 50 * count from the header, or the
// file does not start with "solid"). Vertices are multiplied by scale_to_m and welded: vertices
// closer than weld_tolerance_m (after scaling) become one; triangles that collapse are dropped.
// Errors (std::runtime_error) name the file. Facet normals in the file are ignored: the winding
// defines the normal.
struct StlLoadOptions {
  double scale_to_m = 1.0;          // file units -> metres (> 0), e.g. 1e-3 for millimetres
  double weld_tolerance_m = 1e-7;   // m (>= 0)
};
TriangleMesh load_stl(const std::string& path, const StlLoadOptions& options = {});
// The same from the file's bytes; `path` names the source in messages.
TriangleMesh parse_stl(std::string_view bytes, const std::string& path, const StlLoadOptions& options = {});
void save_stl_binary(const std::string& path, const TriangleMesh& mesh);
void save_stl_ascii(const std::string& path, const TriangleMesh& mesh, const std::string& solid_name = "vgdr");

}  // namespace vgdr::particles
