#include "rig/rsd_references.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "rig/statics.h"

namespace vgdr::rig {
namespace {

void require_open_unit(double x, const char* name) {
  if (!(x > 0.0 && x < 1.0)) throw std::invalid_argument(std::string(name) + " = " + std::to_string(x) + " must be in (0, 1)");
}
void require_positive(double x, const char* name) {
  if (!(x > 0.0 && std::isfinite(x)))
    throw std::invalid_argument(std::string(name) + " = " + std::to_string(x) + " must be finite and > 0");
}

// Area fraction of the circular segment of half-angle a (0 at a = 0, 1 at a = pi).
double segment_fraction(double a) { return (a - std::sin(a) * std::cos(a)) / std::numbers::pi; }

}  // namespace

double fill_bed_mass_kg(const DrumParams& drum, double fill_fraction, double bulk_density_kg_m3) {
  require_open_unit(fill_fraction, "fill_fraction");
  require_positive(bulk_density_kg_m3, "bulk_density_kg_m3");
  const DrumMassProperties d = drum_mass_properties(drum);
  const double volume_m3 = std::numbers::pi * d.inner_radius_m * d.inner_radius_m * d.inner_depth_m;
  return fill_fraction * volume_m3 * bulk_density_kg_m3;
}

Eigen::Vector3d settled_bed_com_m(double inner_radius_m, double fill_fraction) {
  require_positive(inner_radius_m, "inner_radius_m");
  require_open_unit(fill_fraction, "fill_fraction");
  constexpr double kTolerance_rad = 1e-14;
  double lo = 0.0, hi = std::numbers::pi;
  while (hi - lo > kTolerance_rad) {
    const double mid = 0.5 * (lo + hi);
    (segment_fraction(mid) < fill_fraction ? lo : hi) = mid;
  }
  const double a = 0.5 * (lo + hi);
  const double s = std::sin(a);
  const double depth_m = 2.0 * inner_radius_m * s * s * s / (3.0 * (a - s * std::cos(a)));
  return {0.0, 0.0, -depth_m};
}

RsdReferenceLoads rsd_reference_loads(const RigParams& params, double bed_mass_kg, const Eigen::Vector3d& bed_com_m,
                                      std::optional<double> preload_fraction) {
  require_positive(bed_mass_kg, "bed_mass_kg");
  validate(params);
  RsdReferenceLoads r;
  const double g = params.gravity_m_s2;
  r.bed_weight_N = bed_mass_kg * g;
  r.load_cell_full_scale_N = params.load_cell.range_N;
  r.drum_and_bed_weight_N = (drum_mass_properties(params.drum).mass_kg + bed_mass_kg) * g;
  const BedLoad bed = static_bed_load(params, bed_mass_kg, bed_com_m);

  RigParams with_cw = params;
  r.counterweight_mass_kg = preload_fraction
                                ? choose_counterweight(params, bed_mass_kg, bed_com_m, *preload_fraction)
                                : params.counterweight.body.mass_kg;
  with_cw.counterweight.body.mass_kg = r.counterweight_mass_kg;
  r.load_cell_mean_N = static_load_N(with_cw, bed);
  r.bed_share_N = r.load_cell_mean_N - static_load_N(with_cw, BedLoad{});

  RigParams without_cw = params;
  without_cw.counterweight.body.mass_kg = 0.0;
  r.load_cell_no_counterweight_N = static_load_N(without_cw, bed);
  return r;
}

double rsd_factor_from_bed_weight(double bed_weight_N, double reference_N) {
  require_positive(bed_weight_N, "bed_weight_N");
  require_positive(reference_N, "reference_N");
  return bed_weight_N / reference_N;
}

}  // namespace vgdr::rig
