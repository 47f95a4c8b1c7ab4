#include "particles/hopper/vessel.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "particles/field_error.h"

namespace vgdr::particles::hopper {
namespace {

[[noreturn]] void bad(const char* field, double value, const char* allowed) {
  throw_invalid_value(std::string("hopper geometry: ") + field, value, allowed);
}

}  // namespace

double deg_to_rad(double deg) { return deg * std::numbers::pi / 180.0; }

HopperGeometry::HopperGeometry(const VesselInDiameters& v) {
  if (!(v.particle_diameter_m > 0.0)) bad("particle_diameter_m", v.particle_diameter_m, "(0, inf)");
  if (!(v.wall_angle_from_horizontal_deg > 0.0 && v.wall_angle_from_horizontal_deg < 90.0))
    bad("wall_angle_from_horizontal_deg", v.wall_angle_from_horizontal_deg, "(0, 90)");
  if (!(v.orifice_over_d > 0.0)) bad("orifice_over_d", v.orifice_over_d, "(0, inf)");
  if (!(v.top_diameter_over_d > v.orifice_over_d)) bad("top_diameter_over_d", v.top_diameter_over_d, "(orifice_over_d, inf)");
  if (!(v.bin_height_over_d >= 0.0)) bad("bin_height_over_d", v.bin_height_over_d, "[0, inf)");
  if (v.vessel == VesselKind::flat_bottom && !(v.bin_height_over_d > 0.0))
    bad("bin_height_over_d", v.bin_height_over_d, "(0, inf) for a flat bottom");
  if (!(v.removal_depth_over_d > 0.0)) bad("removal_depth_over_d", v.removal_depth_over_d, "(0, inf)");
  vessel_ = v.vessel;
  d_ = v.particle_diameter_m;
  angle_deg_ = v.wall_angle_from_horizontal_deg;
  orifice_d_ = v.orifice_over_d * d_;
  orifice_r_ = 0.5 * v.orifice_over_d * d_;
  top_r_ = 0.5 * v.top_diameter_over_d * d_;
  top_d_ = v.top_diameter_over_d * d_;
  wall_width_ = 0.5 * (v.top_diameter_over_d - v.orifice_over_d) * d_;
  const double a = deg_to_rad(angle_deg_);
  tan_a_ = std::tan(a);
  cos_a_ = std::cos(a);
  sin_a_ = std::sin(a);
  cone_h_ = flat_bottom() ? 0.0 : wall_width_ * tan_a_;
  bin_h_ = v.bin_height_over_d * d_;
  top_z_ = cone_h_ + bin_h_;
  removal_ = v.removal_depth_over_d * d_;
}

double half_angle_from_vertical_deg(const HopperGeometry& g) {
  return g.flat_bottom() ? 90.0 : 90.0 - g.wall_angle_from_horizontal_deg();
}

double measurement_section_top_m(const HopperGeometry& g) {
  return g.flat_bottom() ? g.wall_width_m() : g.cone_height_m();
}

double cone_radius_at_m(const HopperGeometry& g, double z_m) {
  return g.orifice_radius_m() + std::max(0.0, z_m) / g.tan_wall_angle();
}

double radius_at_m(const HopperGeometry& g, double z_m) {
  return (g.flat_bottom() || z_m >= g.cone_height_m()) ? g.top_radius_m() : cone_radius_at_m(g, z_m);
}

double wall_distance_m(const HopperGeometry& g, double rho_m, double z_m) {
  if (z_m >= g.cone_height_m()) return g.top_radius_m() - rho_m;
  // Distance to the generator through (R0, 0) at the wall angle from the horizontal (meridional plane).
  return z_m * g.cos_wall_angle() - (rho_m - g.orifice_radius_m()) * g.sin_wall_angle();
}

bool clear_of_side_walls(const HopperGeometry& g, double rho_m, double z_m, double clearance_m) {
  return wall_distance_m(g, rho_m, z_m) >= clearance_m;
}

bool sphere_inside_vessel(const HopperGeometry& g, const Eigen::Vector3d& centre_m, double radius_m, double margin_m) {
  const double z = centre_m.z();
  if (z < radius_m + margin_m || z > g.vessel_top_m() - radius_m - margin_m) return false;
  return clear_of_side_walls(g, std::hypot(centre_m.x(), centre_m.y()), z, radius_m + margin_m);
}

bool particle_discharged(const HopperGeometry& g, double x_m, double y_m, double z_m) {
  if (z_m < g.removal_plane_z_m()) return true;
  return z_m < g.cone_height_m() && std::hypot(x_m, y_m) > g.top_radius_m();
}

double frustum_volume_m3(double h_m, double r0_m, double r1_m) {
  return std::numbers::pi * h_m / 3.0 * (r0_m * r0_m + r0_m * r1_m + r1_m * r1_m);
}

double cylinder_volume_m3(double r_m, double h_m) { return std::numbers::pi * r_m * r_m * h_m; }

double vessel_volume_m3(const HopperGeometry& g) {
  double v = cylinder_volume_m3(g.top_radius_m(), g.bin_height_m());
  if (g.cone_height_m() > 0.0) v += frustum_volume_m3(g.cone_height_m(), g.orifice_radius_m(), g.top_radius_m());
  return v;
}

double volume_below_m3(const HopperGeometry& g, double z_m) {
  const double hc = g.cone_height_m();
  const double zc = std::min(z_m, hc);
  double v = 0.0;
  if (zc > 0.0) v = frustum_volume_m3(zc, g.orifice_radius_m(), cone_radius_at_m(g, zc));
  if (z_m > hc) v += cylinder_volume_m3(g.top_radius_m(), z_m - hc);
  return v;
}

}  // namespace vgdr::particles::hopper
