// Hopper vessel geometry (SI): a conical hopper, apex down, optionally with a cylindrical bin above
// it, or a flat-bottomed silo (a cylindrical bin on an annular bottom plate holding the orifice).
// World frame z up, vessel axis = z, orifice plane z = 0. Every geometric fact of the vessel (cone
// height, radius at height z, the inside test, the wall distance, the discharged test, volumes) is
// written here once; the fills, the walls and the flow measurements call these functions.
#pragma once
#include <Eigen/Core>

namespace vgdr::particles::hopper {

enum class VesselKind {
  cone,         // conical hopper (+ optional bin)
  flat_bottom,  // cylindrical bin on a flat annular bottom plate with the orifice; needs a bin
};

// The vessel in particle diameters d, as a coarse-grained DEM scenario states it (docs/hopper.md
// "Scaling"); HopperGeometry turns it into metres.
struct VesselInDiameters {
  VesselKind vessel = VesselKind::cone;
  double particle_diameter_m = 3e-3;             // d, m, > 0
  double wall_angle_from_horizontal_deg = 60.0;  // cone wall angle from the horizontal, deg, in
                                                 // (0, 90); not used by a flat bottom's shape
  double orifice_over_d = 6.0;                   // orifice diameter / d, > 0
  double top_diameter_over_d = 14.0;             // cone top (and bin) diameter / d, > orifice_over_d
  double bin_height_over_d = 0.0;                // cylindrical bin height / d, >= 0 (> 0: flat bottom)
  double removal_depth_over_d = 4.0;             // removal plane z = -this d, > 0
};

// The vessel in metres, built once from VesselInDiameters; the derived lengths (cone height, wall
// width) are computed in the constructor only, so they always agree with the stated ones.
class HopperGeometry {
 public:
  // Throws std::invalid_argument when a precondition of VesselInDiameters does not hold.
  explicit HopperGeometry(const VesselInDiameters& v);

  VesselKind vessel() const { return vessel_; }
  bool flat_bottom() const { return vessel_ == VesselKind::flat_bottom; }
  double particle_diameter_m() const { return d_; }
  double particle_radius_m() const { return 0.5 * d_; }
  double wall_angle_from_horizontal_deg() const { return angle_deg_; }
  double orifice_diameter_m() const { return orifice_d_; }
  double orifice_radius_m() const { return orifice_r_; }  // R0
  double top_radius_m() const { return top_r_; }          // R_top: cone top and bin radius
  double top_diameter_m() const { return top_d_; }
  // Radial width of the converging bottom (R_top - R0, as (D_top - D) / 2): the cone generator's
  // horizontal run, or the flat bottom plate's width, m.
  double wall_width_m() const { return wall_width_; }
  double cone_height_m() const { return cone_h_; }  // wall_width tan(angle); 0 for a flat bottom
  double bin_height_m() const { return bin_h_; }
  double vessel_top_m() const { return top_z_; }    // cone height + bin height: the lid's plane
  double removal_depth_m() const { return removal_; }
  double removal_plane_z_m() const { return -removal_; }
  double tan_wall_angle() const { return tan_a_; }
  double cos_wall_angle() const { return cos_a_; }
  double sin_wall_angle() const { return sin_a_; }

 private:
  VesselKind vessel_;
  double d_, angle_deg_, orifice_d_, orifice_r_, top_r_, top_d_, wall_width_, cone_h_, bin_h_, top_z_, removal_;
  double tan_a_, cos_a_, sin_a_;
};

double deg_to_rad(double deg);

// Half-angle of the converging section from the vertical, deg: 90 - wall angle; 90 for a flat bottom.
double half_angle_from_vertical_deg(const HopperGeometry& g);

// Top of the section where the wall and core speeds are compared, m above the orifice plane: the
// cone top; for a flat bottom the wall width (R_top - R0), where a 45 deg line from the orifice edge
// meets the bin (the region of the corner stagnant zones).
double measurement_section_top_m(const HopperGeometry& g);

// Radius of the cone generator at height z_m, m: R0 + max(0, z) / tan(angle) (any z, also above the
// cone top). Preconditions: a cone.
double cone_radius_at_m(const HopperGeometry& g, double z_m);
// Inner radius of the vessel at height z_m, m: the cone's radius below the cone top, R_top above it
// (and everywhere for a flat bottom).
double radius_at_m(const HopperGeometry& g, double z_m);

// Perpendicular distance, m, from a point at radius rho_m and height z_m inside the vessel to the
// nearest side wall (cone generator below the cone top, bin cylinder above). Negative outside.
double wall_distance_m(const HopperGeometry& g, double rho_m, double z_m);

// The inside-the-vessel test of the side walls: a sphere centre at radius rho_m and height z_m is at
// least clearance_m from the side wall at its height (wall_distance_m).
bool clear_of_side_walls(const HopperGeometry& g, double rho_m, double z_m, double clearance_m);
// Whether a sphere of radius radius_m at centre_m lies inside the vessel with margin_m to every
// side wall, the gate plane z = 0 and the lid z = vessel top.
bool sphere_inside_vessel(const HopperGeometry& g, const Eigen::Vector3d& centre_m, double radius_m, double margin_m);

// Whether a particle centre at (x_m, y_m, z_m) counts as discharged and is removed: below the
// removal plane, or beside the vessel below its widest section (radius > the bin radius while z < the
// cone top; z < 0 for a flat bottom). Particles that left through the orifice can be flung sideways
// under the cone by collisions in a cohesive stream; they cannot come back into the vessel and are
// counted like those reaching the removal plane.
bool particle_discharged(const HopperGeometry& g, double x_m, double y_m, double z_m);

// pi h / 3 (r0^2 + r0 r1 + r1^2), m^3: a frustum of height h_m between radii r0_m and r1_m.
double frustum_volume_m3(double h_m, double r0_m, double r1_m);
// pi r^2 h, m^3.
double cylinder_volume_m3(double r_m, double h_m);
// Volume of the whole vessel (cone frustum + bin), m^3.
double vessel_volume_m3(const HopperGeometry& g);
// Volume of the vessel below height z_m (>= 0), m^3.
double volume_below_m3(const HopperGeometry& g, double z_m);

}  // namespace vgdr::particles::hopper
