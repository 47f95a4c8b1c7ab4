// Hopper discharge measurements and the flow-regime classifier: the velocity statistics of one
// sample of the particles in the vessel, the mean-speed map, the bulk densities of the settled fill,
// and the rule that classifies a discharge record as mass flow, funnel flow, intermittent flow or no
// flow (the four behaviours of Faqih et al. 2006, Sec. 5.5 / Table 4). Pure functions, SI units.
#pragma once
#include <vector>

#include "particles/hopper/vessel.h"
#include "particles/particle_state.h"

namespace vgdr::particles::hopper {

enum class HopperRegime { mass_flow, funnel_flow, intermittent, no_flow };
const char* regime_code(HopperRegime r);  // "MF", "FF", "IF", "NF"
const char* regime_name(HopperRegime r);  // "mass flow", ...

// The core of a sample: particles closer to the axis than this fraction of the vessel's radius R(z).
inline constexpr double kCoreRadiusFraction = 0.3;
// The steady window of a discharge: the samples whose discharged mass lies between these fractions of
// the final discharged mass (drops the start-up and the emptying tail).
inline constexpr double kSteadyWindowLoFraction = 0.2;
inline constexpr double kSteadyWindowHiFraction = 0.8;

// Velocity statistics of one sample of the particles still in the vessel (z > 0).
struct FlowSample {
  double time_s = 0.0;                 // since the gate opened
  double discharged_mass_kg = 0.0;     // cumulative
  // Both in the measurement section (0 < z < measurement_section_top_m) only:
  double wall_mean_speed_m_s = 0.0;    // mean |v| of particles within one d of the wall (NaN: none)
  double core_mean_speed_m_s = 0.0;    // mean |v| of particles with rho < kCoreRadiusFraction R(z) (NaN: none)
  double stagnant_fraction = 0.0;      // particles in the vessel slower than the stagnant speed
  double section_stagnant_fraction = 0.0;  // the same within the measurement section only (NaN: none there)
};

// The sample of `p` at time_s: speeds |v| of the particles with z > 0; stagnant below
// stagnant_speed_m_s.
FlowSample measure_flow_sample(const HopperGeometry& g, const ParticleState& p, double time_s,
                               double discharged_mass_kg, double stagnant_speed_m_s);

// Mean |v| on an r-z grid of cells d x d over the vessel (rho in [0, R_top), z in [0, vessel top);
// outside points go to the edge cells), accumulated over the samples while the vessel discharges.
struct SpeedMap {
  int nr = 0, nz = 0;
  double dr_m = 0.0, dz_m = 0.0;
  std::vector<double> sum;    // row-major [iz * nr + ir], m/s
  std::vector<double> count;
};
SpeedMap make_speed_map(const HopperGeometry& g);
// Adds |v| of every particle with z > 0.
void accumulate_speeds(SpeedMap& map, const ParticleState& p);
// Mean speed per cell, m/s (NaN where no particle was seen), row-major as SpeedMap::sum.
std::vector<double> mean_speeds(const SpeedMap& map);

// Bulk densities of a settled fill of total mass total_mass_kg.
struct FillDensities {
  double fill_height_m = 0.0;          // highest particle top above the orifice plane
  double bulk_density_kg_m3 = 0.0;     // total mass / vessel volume below the fill height
  double interior_bulk_density_kg_m3 = 0.0;  // mass of the particles whose centres lie > 2 d from
                                       // every side wall, < 3 d below the fill height (and > 2 d above a
                                       // flat bottom), over that region's volume (midpoint quadrature,
                                       // 400 x 400); bulk_density_kg_m3 if the region is empty
};
FillDensities fill_densities(const HopperGeometry& g, const ParticleState& p, double total_mass_kg);

struct ClassificationRule {
  double initial_mass_kg = 0.0;        // mass in the hopper when the gate opened, > 0
  double arch_window_s = 0.15;         // no discharge over >= this while not empty: a stoppage
  double empty_fraction = 0.05;        // remaining / initial below this: empty
  double mass_flow_velocity_ratio = 0.5;
  double mass_flow_max_stagnant_fraction = 0.1;
};

struct FlowStatistics {
  HopperRegime regime = HopperRegime::no_flow;
  double discharged_fraction = 0.0;    // final discharged / initial mass
  double steady_rate_kg_s = 0.0;       // least-squares slope of m(t) over the steady window (kSteadyWindow*)
  int stoppages = 0;                   // gaps >= arch_window while not empty (including a final one)
  int restarts = 0;                    // stoppages followed by further discharge
  bool arched_at_end = false;          // last gap >= arch_window and not empty
  double first_discharge_time_s = -1.0;  // -1: none
  double wall_to_core_speed_ratio = 0.0;  // mean over the steady window samples (NaN if undefined)
  double stagnant_fraction = 0.0;         // mean over the steady window samples
  double section_stagnant_fraction = 0.0; // mean over the steady window samples (NaN if undefined);
                                          // reported, not used by the rule
};

// The rule (docs/hopper.md): any restart after a stoppage -> intermittent (even if the record ends
// inside a pause); else arched at the end (no discharge at all, or flow stopped for good with
// material left) or nothing discharged -> no flow; else wall/core speed
// ratio > mass_flow_velocity_ratio and stagnant fraction <= mass_flow_max_stagnant_fraction -> mass
// flow; else funnel flow. Samples must be in time order; the last sample's time is the end of the run.
FlowStatistics classify_hopper_flow(const std::vector<FlowSample>& samples, const ClassificationRule& rule);

}  // namespace vgdr::particles::hopper
