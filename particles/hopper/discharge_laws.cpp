#include "particles/hopper/discharge_laws.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "particles/field_error.h"
#include "particles/hopper/vessel.h"

namespace vgdr::particles::hopper {

double beverloo_rate_kg_s(double bulk_density_kg_m3, double orifice_m, double particle_diameter_m,
                          double gravity_m_s2, const BeverlooCoefficients& coefficients) {
  const double De = orifice_m - coefficients.k * particle_diameter_m;
  if (De <= 0.0) return 0.0;
  return coefficients.C * bulk_density_kg_m3 * std::sqrt(gravity_m_s2) * std::pow(De, 2.5);
}

double rose_tanaka_factor(double half_angle_from_vertical_deg, double phi_d_deg) {
  if (half_angle_from_vertical_deg >= 90.0 - phi_d_deg) return 1.0;
  return std::pow(std::tan(deg_to_rad(half_angle_from_vertical_deg)) * std::tan(deg_to_rad(phi_d_deg)), -0.35);
}

double jenike_conical_mass_flow_half_angle_deg(double delta_deg, double phi_w_deg) {
  constexpr double kPi = std::numbers::pi;
  const double delta_min = std::asin(1.0 / 3.0) * 180.0 / kPi;
  if (!(delta_deg >= delta_min && delta_deg < 90.0))
    throw_invalid_value("jenike_conical_mass_flow_half_angle_deg: effective_friction_angle_deg", delta_deg,
                        "[19.47, 90) deg");
  if (!(phi_w_deg >= 0.0 && phi_w_deg < 90.0))
    throw_invalid_value("jenike_conical_mass_flow_half_angle_deg: wall_friction_angle_deg", phi_w_deg, "[0, 90) deg");
  const double sd = std::sin(deg_to_rad(delta_deg));
  const double arg = std::min(1.0, (1.0 - sd) / (2.0 * sd));
  return 90.0 - 0.5 * std::acos(arg) * 180.0 / kPi - phi_w_deg;
}

JenikeExpectation jenike_expectation(double half_angle_from_vertical_deg, bool flat_bottom,
                                     double effective_friction_angle_deg, double mu_d_pw) {
  JenikeExpectation j;
  j.effective_friction_angle_deg = effective_friction_angle_deg;
  j.wall_friction_angle_deg = std::atan(mu_d_pw) * 180.0 / std::numbers::pi;
  j.mass_flow_half_angle_deg = jenike_conical_mass_flow_half_angle_deg(j.effective_friction_angle_deg, j.wall_friction_angle_deg);
  j.half_angle_from_vertical_deg = half_angle_from_vertical_deg;
  j.mass_flow = !flat_bottom && j.half_angle_from_vertical_deg < j.mass_flow_half_angle_deg;
  return j;
}

}  // namespace vgdr::particles::hopper
