// The candidate references of the GDR's R.S.D. on a known rig (docs/filter-study.md, "The paper's
// R.S.D. normalisation"): Faqih et al. (2006) never say what their R.S.D. is relative to, so these are
// the static loads a reader of the paper could have divided the band-passed SD by, each a pure
// function of RigParams and the bed (mass, centre of mass). SI units: kg, m, N.
#pragma once
#include <Eigen/Core>
#include <optional>

#include "rig/params.h"

namespace vgdr::rig {

// Mass [kg] of a bed filling `fill_fraction` of the drum's inner volume (drum_mass_properties: inner
// radius and depth between the end plates) at `bulk_density_kg_m3` (the paper: "loaded with powder to
// approximately 40 %"). Preconditions: fill_fraction in (0, 1), bulk_density_kg_m3 > 0 (throws
// std::invalid_argument naming the argument).
double fill_bed_mass_kg(const DrumParams& drum, double fill_fraction, double bulk_density_kg_m3);

// Centre of mass (world, m; y = 0) of a bed at rest filling `fill_fraction` of a circle of
// `inner_radius_m` about the drum axis: the circular segment below a horizontal free surface, at
// x = 0 and z = -2 R sin^3(a) / (3 (a - sin a cos a)), where the half-angle a solves
// (a - sin a cos a) / pi = fill_fraction (bisection to 1e-14 rad). Preconditions: inner_radius_m > 0,
// fill_fraction in (0, 1) (throws std::invalid_argument).
Eigen::Vector3d settled_bed_com_m(double inner_radius_m, double fill_fraction);

// The static loads [N] of the rig carrying a rigid bed of bed_mass_kg at bed_com_m (world) in
// equilibrium (statics.h: static_load_N, choose_counterweight), the drive at its steady state. With
// preload_fraction the counterweight is chosen for this bed as a run chooses it (the reading is then
// preload x range); without, params.counterweight.body.mass_kg is kept (e.g. the mass a run reported).
struct RsdReferenceLoads {
  double bed_weight_N = 0.0;                   // m_bed g: vgdr's definition (dsp: bed_weight)
  double counterweight_mass_kg = 0.0;          // the counterweight used (chosen or kept)
  double load_cell_mean_N = 0.0;               // the reading with that counterweight (dsp: raw_mean)
  double load_cell_no_counterweight_N = 0.0;   // the reading without counterweight: bed + drum + frame share
  double load_cell_full_scale_N = 0.0;         // the load cell's rated capacity (load_cell.range_N; 5 lb)
  double drum_and_bed_weight_N = 0.0;          // (drum mass + m_bed) g
  double bed_share_N = 0.0;                    // the reading with the bed minus the empty rig's (a tare of
                                               // the empty drum, same counterweight): the bed's share
};
// Preconditions: bed_mass_kg > 0 and finite, preload_fraction (when set) in (0, 1), params valid (throws
// std::invalid_argument from validate / choose_counterweight, or naming bed_mass_kg).
RsdReferenceLoads rsd_reference_loads(const RigParams& params, double bed_mass_kg, const Eigen::Vector3d& bed_com_m,
                                      std::optional<double> preload_fraction);

// The factor that turns an RSD relative to the bed weight into one relative to `reference_N`:
// RSD_ref = RSD_bed_weight x bed_weight_N / reference_N (the same band-passed SD). Precondition: both
// finite and > 0 (throws std::invalid_argument naming reference_N or bed_weight_N).
double rsd_factor_from_bed_weight(double bed_weight_N, double reference_N);

}  // namespace vgdr::rig
