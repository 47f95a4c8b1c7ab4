#include "particles/hopper/flow.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace vgdr::particles::hopper {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double speed_of(const ParticleState& p, std::size_t i) {
  return std::sqrt(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
}
}  // namespace

FlowSample measure_flow_sample(const HopperGeometry& g, const ParticleState& p, double time_s,
                               double discharged_mass_kg, double stagnant_speed_m_s) {
  const double d = g.particle_diameter_m(), section_top = measurement_section_top_m(g);
  FlowSample s{time_s, discharged_mass_kg, 0.0, 0.0, 0.0, 0.0};
  double ws = 0, cs = 0;
  int wn = 0, cn = 0, inside = 0, stag = 0, sec_in = 0, sec_stag = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.z[i] <= 0.0) continue;
    const double rho = std::hypot(p.x[i], p.y[i]);
    const double speed = speed_of(p, i);
    ++inside;
    if (speed < stagnant_speed_m_s) ++stag;
    // Wall and core speeds are compared in the converging section (where funnel-flow stagnant
    // zones form; for a flat bottom the corner region, measurement_section_top_m); a bin above it
    // only feeds it.
    if (p.z[i] < section_top) {
      ++sec_in;
      if (speed < stagnant_speed_m_s) ++sec_stag;
      if (wall_distance_m(g, rho, p.z[i]) < d) { ws += speed; ++wn; }
      if (rho < kCoreRadiusFraction * radius_at_m(g, p.z[i])) { cs += speed; ++cn; }
    }
  }
  s.wall_mean_speed_m_s = wn ? ws / wn : kNaN;
  s.core_mean_speed_m_s = cn ? cs / cn : kNaN;
  s.stagnant_fraction = inside ? static_cast<double>(stag) / inside : 0.0;
  s.section_stagnant_fraction = sec_in ? static_cast<double>(sec_stag) / sec_in : kNaN;
  return s;
}

SpeedMap make_speed_map(const HopperGeometry& g) {
  SpeedMap map;
  const double d = g.particle_diameter_m();
  map.dr_m = map.dz_m = d;
  map.nr = static_cast<int>(std::ceil(g.top_radius_m() / d));
  map.nz = static_cast<int>(std::ceil(g.vessel_top_m() / d));
  map.sum.assign(static_cast<std::size_t>(map.nr * map.nz), 0.0);
  map.count.assign(map.sum.size(), 0.0);
  return map;
}

void accumulate_speeds(SpeedMap& map, const ParticleState& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.z[i] <= 0.0) continue;
    const double rho = std::hypot(p.x[i], p.y[i]);
    const int ir = std::min(map.nr - 1, static_cast<int>(rho / map.dr_m));
    const int iz = std::min(map.nz - 1, static_cast<int>(p.z[i] / map.dz_m));
    map.sum[static_cast<std::size_t>(iz * map.nr + ir)] += speed_of(p, i);
    map.count[static_cast<std::size_t>(iz * map.nr + ir)] += 1.0;
  }
}

std::vector<double> mean_speeds(const SpeedMap& map) {
  std::vector<double> mean(map.sum.size());
  for (std::size_t i = 0; i < map.sum.size(); ++i) mean[i] = map.count[i] > 0 ? map.sum[i] / map.count[i] : kNaN;
  return mean;
}

FillDensities fill_densities(const HopperGeometry& g, const ParticleState& p, double total_mass_kg) {
  FillDensities out;
  const double d = g.particle_diameter_m(), r = g.particle_radius_m();
  double zmax = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) zmax = std::max(zmax, p.z[i] + r);
  out.fill_height_m = zmax;
  out.bulk_density_kg_m3 = total_mass_kg / volume_below_m3(g, zmax);
  const double z_lo = g.flat_bottom() ? 2.0 * d : 0.0, z_hi = zmax - 3.0 * d;
  auto interior = [&](double rho, double z) { return z > z_lo && z < z_hi && wall_distance_m(g, rho, z) > 2.0 * d; };
  double m_in = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (interior(std::hypot(p.x[i], p.y[i]), p.z[i])) m_in += p.mass[i];
  double vol_in = 0.0;  // midpoint quadrature of 2 pi rho over the region
  if (z_hi > z_lo) {
    const int n = 400;
    const double dr = g.top_radius_m() / n, dz = (z_hi - z_lo) / n;
    for (int iz = 0; iz < n; ++iz)
      for (int ir = 0; ir < n; ++ir) {
        const double rho = (ir + 0.5) * dr, z = z_lo + (iz + 0.5) * dz;
        if (interior(rho, z)) vol_in += 2.0 * std::numbers::pi * rho * dr * dz;
      }
  }
  out.interior_bulk_density_kg_m3 = (vol_in > 0.0 && m_in > 0.0) ? m_in / vol_in : out.bulk_density_kg_m3;
  return out;
}

const char* regime_code(HopperRegime r) {
  switch (r) {
    case HopperRegime::mass_flow: return "MF";
    case HopperRegime::funnel_flow: return "FF";
    case HopperRegime::intermittent: return "IF";
    case HopperRegime::no_flow: return "NF";
  }
  return "?";
}
const char* regime_name(HopperRegime r) {
  switch (r) {
    case HopperRegime::mass_flow: return "mass flow";
    case HopperRegime::funnel_flow: return "funnel flow";
    case HopperRegime::intermittent: return "intermittent flow";
    case HopperRegime::no_flow: return "no flow";
  }
  return "?";
}

FlowStatistics classify_hopper_flow(const std::vector<FlowSample>& samples, const ClassificationRule& rule) {
  if (!(rule.initial_mass_kg > 0.0)) throw std::invalid_argument("classify_hopper_flow: rule.initial_mass_kg must be > 0");
  FlowStatistics st;
  if (samples.empty()) return st;
  const double m_final = samples.back().discharged_mass_kg;
  st.discharged_fraction = m_final / rule.initial_mass_kg;
  const bool empty_at_end = (1.0 - st.discharged_fraction) < rule.empty_fraction;

  // Stoppages: intervals with no increase of the discharged mass lasting >= arch_window_s while the
  // hopper is not empty. The gap before the first discharge counts (from t = 0).
  double last_change_t = 0.0;
  double last_m = 0.0;
  bool in_gap_counted = false;
  for (const FlowSample& s : samples) {
    if (s.discharged_mass_kg > last_m) {
      if (st.first_discharge_time_s < 0.0) st.first_discharge_time_s = s.time_s;
      if (in_gap_counted) ++st.restarts;
      in_gap_counted = false;
      last_m = s.discharged_mass_kg;
      last_change_t = s.time_s;
    } else {
      const bool not_empty = (1.0 - last_m / rule.initial_mass_kg) >= rule.empty_fraction;
      if (!in_gap_counted && not_empty && s.time_s - last_change_t >= rule.arch_window_s) {
        ++st.stoppages;
        in_gap_counted = true;
      }
    }
  }
  st.arched_at_end = in_gap_counted && !empty_at_end;

  // Steady window: samples with the discharged mass between kSteadyWindowLoFraction and
  // kSteadyWindowHiFraction of the final mass.
  double sw = 0, st_ = 0, sm = 0, stt = 0, stm = 0;
  double ratio_sum = 0.0, stag_sum = 0.0, sec_sum = 0.0;
  int ratio_n = 0, stag_n = 0, sec_n = 0;
  for (const FlowSample& s : samples) {
    if (m_final <= 0.0) break;
    const double f = s.discharged_mass_kg / m_final;
    if (f < kSteadyWindowLoFraction || f > kSteadyWindowHiFraction) continue;
    sw += 1; st_ += s.time_s; sm += s.discharged_mass_kg;
    stt += s.time_s * s.time_s; stm += s.time_s * s.discharged_mass_kg;
    if (std::isfinite(s.wall_mean_speed_m_s) && std::isfinite(s.core_mean_speed_m_s) && s.core_mean_speed_m_s > 0.0) {
      ratio_sum += s.wall_mean_speed_m_s / s.core_mean_speed_m_s;
      ++ratio_n;
    }
    stag_sum += s.stagnant_fraction;
    ++stag_n;
    if (std::isfinite(s.section_stagnant_fraction)) { sec_sum += s.section_stagnant_fraction; ++sec_n; }
  }
  const double den = sw * stt - st_ * st_;
  st.steady_rate_kg_s = (sw >= 2 && den > 0.0) ? (sw * stm - st_ * sm) / den : 0.0;
  st.wall_to_core_speed_ratio = ratio_n > 0 ? ratio_sum / ratio_n : kNaN;
  st.stagnant_fraction = stag_n > 0 ? stag_sum / stag_n : kNaN;
  st.section_stagnant_fraction = sec_n > 0 ? sec_sum / sec_n : kNaN;

  if (st.restarts > 0) {
    st.regime = HopperRegime::intermittent;  // even if the record ends inside a pause
  } else if (st.arched_at_end || m_final <= 0.0) {
    st.regime = HopperRegime::no_flow;
  } else if (std::isfinite(st.wall_to_core_speed_ratio) && st.wall_to_core_speed_ratio > rule.mass_flow_velocity_ratio &&
             st.stagnant_fraction <= rule.mass_flow_max_stagnant_fraction) {
    st.regime = HopperRegime::mass_flow;
  } else {
    st.regime = HopperRegime::funnel_flow;
  }
  return st;
}

}  // namespace vgdr::particles::hopper
