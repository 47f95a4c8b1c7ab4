#include "coupling/bed_metrics.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <numbers>
#include <vector>

#include "dsp/avalanche.h"
#include "dsp/normalize.h"
#include "dsp/statistics.h"

namespace vgdr::coupling {

double occupied_area_m2(std::span<const double> x_m, std::span<const double> z_m, double cell_m) {
  if (!(cell_m > 0.0)) throw std::invalid_argument("occupied_area_m2: cell_m must be > 0");
  if (x_m.size() != z_m.size()) throw std::invalid_argument("occupied_area_m2: x and z differ in length");
  if (x_m.empty()) return 0.0;
  const auto [xmin, xmax] = std::minmax_element(x_m.begin(), x_m.end());
  const auto [zmin, zmax] = std::minmax_element(z_m.begin(), z_m.end());
  const auto nx = static_cast<std::size_t>(std::floor((*xmax - *xmin) / cell_m)) + 1;
  const auto nz = static_cast<std::size_t>(std::floor((*zmax - *zmin) / cell_m)) + 1;
  std::vector<std::uint8_t> occupied(nx * nz, 0);
  for (std::size_t i = 0; i < x_m.size(); ++i) {
    const auto ix = static_cast<std::size_t>((x_m[i] - *xmin) / cell_m);
    const auto iz = static_cast<std::size_t>((z_m[i] - *zmin) / cell_m);
    occupied[std::min(iz, nz - 1) * nx + std::min(ix, nx - 1)] = 1;
  }
  std::size_t count = 0;
  for (const auto o : occupied) count += o;
  return static_cast<double>(count) * cell_m * cell_m;
}

double bed_com_angle_deg(double com_x_m, double com_z_m) {
  return std::abs(std::atan2(com_x_m, -com_z_m)) * 180.0 / std::numbers::pi;
}

TruthStatistics truth_statistics(std::span<const double> com_x_m, std::span<const double> com_z_m,
                                 std::span<const double> moment_of_inertia_kg_m2, double sample_rate_hz,
                                 const TruthStatisticsOptions& options) {
  if (com_x_m.empty() || com_x_m.size() != com_z_m.size() || com_x_m.size() != moment_of_inertia_kg_m2.size())
    throw std::invalid_argument("truth_statistics: the channels must be non-empty and of equal length");
  if (!(sample_rate_hz > 0.0)) throw std::invalid_argument("truth_statistics: sample_rate_hz must be > 0");
  if (!(options.avalanche_drop_deg > 0.0))
    throw std::invalid_argument("truth_statistics: avalanche_drop_deg must be > 0");
  std::vector<double> angle(com_x_m.size());
  for (std::size_t i = 0; i < angle.size(); ++i) angle[i] = bed_com_angle_deg(com_x_m[i], com_z_m[i]);
  TruthStatistics t;
  t.com_angle_mean_deg = dsp::mean(angle);
  t.com_angle_sd_deg = dsp::standard_deviation(angle);
  t.moment_of_inertia_mean_kg_m2 = dsp::mean(moment_of_inertia_kg_m2);
  t.moment_of_inertia_sd_kg_m2 = dsp::standard_deviation(moment_of_inertia_kg_m2);
  dsp::AvalancheOptions av;
  av.threshold_absolute = options.avalanche_drop_deg;
  const dsp::AvalancheStats st = dsp::detect_avalanches(angle, sample_rate_hz, 0.0, av);
  t.avalanches = st.events.size();
  t.avalanche_mean_drop_deg = st.mean_amplitude;
  t.avalanche_rate_hz = st.rate_hz;
  return t;
}

double kinetic_energy_over_solid_body(std::span<const double> kinetic_energy_J,
                                      std::span<const double> moment_of_inertia_kg_m2,
                                      std::span<const double> drum_omega_rad_s) {
  if (kinetic_energy_J.empty() || kinetic_energy_J.size() != moment_of_inertia_kg_m2.size() ||
      kinetic_energy_J.size() != drum_omega_rad_s.size())
    throw std::invalid_argument("kinetic_energy_over_solid_body: the channels must be non-empty and of equal length");
  double ke = 0.0, rigid = 0.0;
  for (std::size_t i = 0; i < kinetic_energy_J.size(); ++i) {
    ke += kinetic_energy_J[i];
    rigid += 0.5 * moment_of_inertia_kg_m2[i] * drum_omega_rad_s[i] * drum_omega_rad_s[i];
  }
  return rigid > 0.0 ? ke / rigid : std::numeric_limits<double>::quiet_NaN();
}

WallLayerMotion wall_layer_motion(const particles::ParticleState& p, std::span<const particles::WallTouch> touches,
                                  std::uint32_t wall, const Eigen::Vector3d& axis_point_m,
                                  const Eigen::Vector3d& axis_velocity_m_s) {
  WallLayerMotion out;
  double omega_sum = 0.0;
  std::size_t contacts = 0, sliding = 0;
  std::vector<std::uint8_t> counted;
  for (const particles::WallTouch& c : touches) {
    if (c.wall != wall) continue;
    ++contacts;
    sliding += c.sliding ? 1u : 0u;
    const std::uint32_t i = c.particle;
    assert(i < p.size());
    if (counted.empty()) counted.assign(p.size(), 0);
    if (counted[i] != 0) continue;
    counted[i] = 1;
    const double rx = p.x[i] - axis_point_m.x(), rz = p.z[i] - axis_point_m.z();
    const double r2 = rx * rx + rz * rz;
    if (!(r2 > 0.0)) continue;
    const double vx = p.vx[i] - axis_velocity_m_s.x(), vz = p.vz[i] - axis_velocity_m_s.z();
    omega_sum += (rz * vx - rx * vz) / r2;
    ++out.particles;
  }
  if (out.particles > 0) out.mean_angular_velocity_rad_s = omega_sum / static_cast<double>(out.particles);
  if (contacts > 0) out.sliding_fraction = static_cast<double>(sliding) / static_cast<double>(contacts);
  return out;
}

double wall_layer_speed_over_drum(std::span<const double> wall_layer_omega_rad_s,
                                  std::span<const double> drum_omega_rad_s) {
  if (wall_layer_omega_rad_s.empty() || wall_layer_omega_rad_s.size() != drum_omega_rad_s.size())
    throw std::invalid_argument("wall_layer_speed_over_drum: the channels must be non-empty and of equal length");
  const double drum = dsp::mean(drum_omega_rad_s);
  return drum != 0.0 ? dsp::mean(wall_layer_omega_rad_s) / drum : std::numeric_limits<double>::quiet_NaN();
}

double circular_segment_centroid_depth_m(double radius_m, double area_fraction) {
  if (!(radius_m > 0.0) || !(area_fraction > 0.0 && area_fraction < 1.0)) {
    throw std::invalid_argument("circular_segment_centroid_depth_m: needs radius_m > 0 and 0 < area_fraction < 1");
  }
  // (a - sin a) / 2 pi is increasing in a on (0, 2 pi): bisection.
  double lo = 0.0, hi = 2.0 * std::numbers::pi;
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    ((mid - std::sin(mid)) / (2.0 * std::numbers::pi) < area_fraction ? lo : hi) = mid;
  }
  const double a = 0.5 * (lo + hi);
  const double s = std::sin(0.5 * a);
  return 4.0 * radius_m * s * s * s / (3.0 * (a - std::sin(a)));
}

}  // namespace vgdr::coupling
