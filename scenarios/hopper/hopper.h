// Hopper discharge DEM runs (`vgdr hopper`, `vgdr hopper-matrix`): a conical hopper (optionally with
// a cylindrical bin above it) or a flat-bottomed silo (bin on an annular bottom plate) filled with a
// settled bed of one material, a gate under the orifice removed at t = 0, discharged particles
// counted, and the flow classified as mass flow, funnel flow, intermittent flow or no flow (the
// four behaviours of Faqih et al. 2006, Sec. 5.5 / Table 4).
// Geometry is in particle diameters (coarse-grained DEM; docs/hopper.md "Scaling"). SI units,
// world frame z up, cone axis = z, orifice plane z = 0, apex down.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "particles/dem.h"
#include "scenarios/schema/bed_schema.h"
#include "scenarios/run/drum_bed.h"
#include "scenarios/schema/schema.h"

namespace vgdr::scenarios {

// The [hopper] section.
struct HopperSpec {
  std::string vessel = "cone";         // "cone": conical hopper (+ optional bin); "flat_bottom": a
                                       // cylindrical bin (bin_height_over_d > 0) on a flat annular
                                       // bottom plate with the orifice; wall_angle_deg is then unused
  double wall_angle_deg = 60.0;        // wall angle from the HORIZONTAL (paper: 35..75 deg); the
                                       // Jenike half-angle from the vertical is 90 - this
  double particle_diameter_m = 3e-3;   // monodisperse DEM particle diameter d, m (coarse-grained)
  double orifice_over_d = 6.0;         // orifice diameter D / d
  double top_diameter_over_d = 14.0;   // cone top (and bin) diameter / d, >= orifice_over_d + 2
  double bin_height_over_d = 0.0;      // height of the cylindrical bin above the cone / d (0: none)
  int max_particles = 0;               // cap on inserted particles (lowest lattice sites first); 0: fill
  std::string fill = "lattice";        // "lattice": offset square lattice, spacing 1.1 d (settles to
                                       // an ordered, BCT-like bed of solid fraction ~0.69 inside);
                                       // "random": random sequential insertion (solid fraction
                                       // random_fill_solid_fraction) settling to a random packing;
                                       // "drum_bed": the grains of a drum bed at the end of a `vgdr
                                       // run` (drum_bed_file) moved block by block into the vessel
                                       // (scenarios/hopper/hopper_drum_fill.h), settled with cohesion on
  std::string drum_bed_file;           // fill = "drum_bed": the drum run's bed_final.csv, relative to
                                       // the scenario file's folder (or absolute)
  double drum_bed_block_over_d = 4.0;  // fill = "drum_bed": edge of the blocks the drum bed is cut
                                       // into (x and z) / d, in [2, top_diameter_over_d / 2]
  double random_fill_solid_fraction = 0.3;  // target solid fraction of the random insertion (0.05..0.35)
  double particle_diameters_per_inch = 8.0;  // hopper-matrix rule: D/d = orifice_in * this
  double vibration_amplitude_m = 0.0;  // steady vertical vibration of the hopper walls, m (0: none)
  double vibration_frequency_Hz = 0.0; // its frequency, Hz (> 0 when the amplitude is > 0)
  double removal_depth_over_d = 4.0;   // particles below z = -this * d are removed and counted
  double discharge_time_s = 2.0;       // longest discharge simulated after the gate opens, s
  double sample_interval_s = 0.01;     // discharge record interval, s
  double arch_window_s = 0.15;         // no discharge for this long while not empty = a stoppage, s
  double stall_stop_s = 0.4;           // end the run after no discharge for this long, s (>= arch_window_s)
  double empty_fraction = 0.05;        // hopper counts as empty below this fraction of the initial mass
  double stagnant_speed_fraction = 0.01;  // |v| < this * sqrt(g D) counts as stagnant
  double mass_flow_velocity_ratio = 0.5;  // wall/core mean speed above this (and few stagnant) = mass
                                          // flow; calibrated (docs/hopper.md): MF case 0.92, FF case 0.25
  double mass_flow_max_stagnant_fraction = 0.1;  // stagnant fraction allowed in mass flow
  double effective_friction_angle_deg = 30.0;  // Jenike's effective angle of internal friction delta
                                       // of the DEM material, deg (20..70), for the mass-flow boundary
  double settle_ke_per_particle_J = 1e-9;  // fill counts as settled below this KE per particle, J
  double max_settle_time_s = 1.5;      // give up settling after this, s
  double vtk_interval_s = 0.0;         // VTK snapshot interval during discharge, s (0: none)
  std::int64_t seed = 1;               // seed of the fill: lattice jitter, random insertion, the
                                       // drum-bed block order and turns
};

// Binds [hopper] (checks types and ranges, rejects unknown keys). Cross-field checks: validate().
void bind_hopper(TableReader t, HopperSpec& h);
// Throws std::invalid_argument naming the field ("hopper.top_diameter_over_d", ...), value and range.
void validate(const HopperSpec& h);

// A hopper scenario: [hopper], [material] (preset allowed), [dem].
struct HopperScenario {
  std::filesystem::path file;
  HopperSpec hopper;
  MaterialSpec material;
  DemSpec dem;
  DrumBed drum_bed;  // fill = "drum_bed": the grains of hopper.drum_bed_file (read and checked by
                     // load_hopper_scenario); empty otherwise
};
// Parses and validates; ScenarioError names file, line, key, value and range. With fill =
// "drum_bed" it also reads hopper.drum_bed_file (relative to the scenario's folder) and checks it
// (scenarios/hopper/hopper_drum_fill.h: readable, header x_m,y_m,z_m,radius_m, grain diameter = hopper.
// particle_diameter_m within 1 %, the same material as the drum run when the file records it).
HopperScenario load_hopper_scenario(const std::filesystem::path& file);

// ---- Geometry helpers (pure) ---------------------------------------------------------------------
bool is_flat_bottom(const HopperSpec& h);  // vessel == "flat_bottom"
// Height of the cone from orifice to top, m: (D_top - D)/2 * tan(wall angle from horizontal); 0 for
// a flat bottom.
double hopper_cone_height_m(const HopperSpec& h);
// Half-angle of the converging section from the vertical, deg: 90 - wall_angle_deg; 90 for a flat
// bottom.
double hopper_half_angle_from_vertical_deg(const HopperSpec& h);
// Top of the section where the wall and core speeds are compared, m above the orifice plane: the
// cone top; for a flat bottom (R_top - R0), where a 45 deg line from the orifice edge meets the wall
// (the region of the corner stagnant zones).
double hopper_measurement_section_top_m(const HopperSpec& h);
// Perpendicular distance, m, from a point at radius rho_m and height z_m (z = 0: orifice plane)
// inside the vessel to the nearest side wall (cone generator below the cone top, bin cylinder above).
// Negative outside.
double hopper_wall_distance_m(const HopperSpec& h, double rho_m, double z_m);

// Whether a particle centre at (x_m, y_m, z_m) counts as discharged and is removed: below the
// removal plane z = -removal_depth_over_d d, or beside the vessel below its widest section
// (radius > the bin radius while z < the cone top; z < 0 for a flat bottom). Particles that left
// through the orifice can be flung sideways under the cone by collisions in a cohesive stream; they
// cannot come back into the vessel and are counted like those reaching the removal plane.
bool hopper_particle_discharged(const HopperSpec& h, double x_m, double y_m, double z_m);

// ---- Measurements and classification (pure) ----------------------------------------------------
enum class HopperRegime { mass_flow, funnel_flow, intermittent, no_flow };
const char* regime_code(HopperRegime r);  // "MF", "FF", "IF", "NF"
const char* regime_name(HopperRegime r);  // "mass flow", ...

// Velocity statistics of one sample of the particles still in the vessel (z > 0).
struct FlowSample {
  double time_s = 0.0;                 // since the gate opened
  double discharged_mass_kg = 0.0;     // cumulative
  // Both in the cone (0 < z < cone height) only:
  double wall_mean_speed_m_s = 0.0;    // mean |v| of particles within one d of the cone wall (NaN: none)
  double core_mean_speed_m_s = 0.0;    // mean |v| of particles with rho < 0.3 R(z) (NaN: none)
  double stagnant_fraction = 0.0;      // particles in the vessel slower than the stagnant speed
  double section_stagnant_fraction = 0.0;  // the same within the measurement section only
                                       // (hopper_measurement_section_top_m; NaN: none there)
};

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
  double steady_rate_kg_s = 0.0;       // least-squares slope of m(t) between 20 % and 80 % of the final mass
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

// Jenike mass-flow boundary for a CONICAL hopper, in the approximation of Arnold & McLean (1976)
// (Powder Technol. 13, 255-260) to Jenike's charts (Bulletin 123, 1964):
//   theta_c = 90 deg - 0.5 acos((1 - sin delta) / (2 sin delta)) - phi_w,
// theta_c = the largest half-angle from the vertical that gives mass flow, deg (may be <= 0: mass
// flow impossible); delta = effective angle of internal friction, phi_w = wall friction angle.
// Preconditions (std::invalid_argument otherwise): delta in [asin(1/3) = 19.47, 90) deg (the acos
// argument must be <= 1), phi_w in [0, 90) deg.
double jenike_conical_mass_flow_half_angle_deg(double effective_friction_angle_deg, double wall_friction_angle_deg);

// The Jenike expectation for one hopper and material: phi_w = atan(mu_d_pw) (the sliding
// particle-wall coefficient: Jenike's wall yield locus is measured in steady sliding), delta =
// h.effective_friction_angle_deg. A flat bottom (half-angle 90) is never mass flow.
struct JenikeExpectation {
  double effective_friction_angle_deg = 0.0;  // delta, deg
  double wall_friction_angle_deg = 0.0;       // phi_w, deg
  double mass_flow_half_angle_deg = 0.0;      // theta_c, deg
  double half_angle_from_vertical_deg = 0.0;  // the hopper's theta, deg
  bool mass_flow = false;                     // theta < theta_c
};
JenikeExpectation jenike_expectation(const HopperSpec& h, const particles::Material& m);

// Beverloo et al. (1961): W = C rho_b sqrt(g) (D - k d)^{5/2}, kg/s (0 if D <= k d).
double beverloo_rate_kg_s(double bulk_density_kg_m3, double orifice_m, double particle_diameter_m,
                          double C = 0.58, double k = 1.5, double g_m_s2 = 9.81);
// Rose & Tanaka (1959) hopper factor (tan theta tan phi_d)^-0.35 for theta < 90 - phi_d, else 1;
// theta = half-angle from the vertical, phi_d = stagnant-zone boundary angle from the horizontal.
double rose_tanaka_factor(double half_angle_from_vertical_deg, double phi_d_deg = 45.0);

// ---- Runs ---------------------------------------------------------------------------------------
struct HopperRunResult {
  FlowStatistics stats;
  std::vector<FlowSample> samples;
  std::size_t initial_particles = 0;
  double initial_mass_kg = 0.0;
  std::size_t discharged_sideways = 0;  // of the discharged particles, those removed beside the vessel
                                        // (hopper_particle_discharged) rather than at the removal plane
  double settle_time_s = 0.0;
  double wall_time_s = 0.0;
  double beverloo_rate_kg_s = 0.0;     // Beverloo x Rose-Tanaka (x 1 for a flat bottom), C = 0.58,
                                       // k = 1.5, with interior_bulk_density_kg_m3
  double beverloo_flat_rate_kg_s = 0.0;  // plain (flat-bottom) Beverloo, same density
  double bulk_density_kg_m3 = 0.0;     // particle mass / vessel volume below the highest particle top
  double interior_bulk_density_kg_m3 = 0.0;  // mass of the particles whose centres lie >= 2 d from
                                       // every wall and >= 3 d below the highest particle top, over
                                       // that region's volume (falls back to bulk_density_kg_m3 if
                                       // the region is empty); the density Beverloo's law is used with
  double fill_height_m = 0.0;          // highest particle top above the orifice plane after settling
  // fill = "drum_bed": the counts of transfer_drum_bed (scenarios/hopper/hopper_drum_fill.h); zeros otherwise.
  struct DrumFill {
    std::size_t source_grains = 0;     // grains in the drum-bed file
    std::size_t cells = 0, blocks = 0, placements = 0;
    std::size_t dropped_at_walls = 0, dropped_at_seams = 0, dropped_above_target = 0;
    std::size_t target = 0;            // the lattice fill's count (capped by max_particles)
    double block_edge_m = 0.0;
  } drum_fill;
  JenikeExpectation jenike;
  // Velocity map: mean |v| on an r-z grid over the flowing samples (NaN where empty).
  int map_nr = 0, map_nz = 0;
  double map_dr_m = 0.0, map_dz_m = 0.0;
  std::vector<double> map_mean_speed;  // row-major [iz * nr + ir]
};

// Runs one hopper; `vtk_dir` empty: no snapshots. Throws std::runtime_error / invalid_argument.
HopperRunResult simulate_hopper(const HopperScenario& s, const std::filesystem::path& vtk_dir = {},
                                bool quiet = true);

// CLI entry points; return the process exit code (0 ok, 1 run failure, 2 bad input).
int run_hopper(const std::filesystem::path& scenario_file, const std::filesystem::path& out_dir, bool quiet);
// hopper-matrix: every material x angle x orifice cell runs `seeds` seeds (hopper.seed = the base
// scenario's seed + k, k = 0 .. seeds - 1; 1 <= seeds <= kMaxHopperMatrixSeeds, else exit code 2),
// two runs at a time. Writes regimes.csv (one row per run, with its seed), cells.csv (per cell: regime
// counts, majority, mean +- SD over the seeds; scenarios/hopper/hopper_cells.h), regimes.md (Table-4-style
// grid; with one seed exactly the single-seed table) and regimes.png (majority regime).
inline constexpr int kMaxHopperMatrixSeeds = 100;
int run_hopper_matrix(const std::vector<std::string>& materials, const std::vector<double>& angles_deg,
                      const std::vector<double>& orifices_in, const std::filesystem::path& base_scenario,
                      const std::filesystem::path& out_dir, bool quiet, int seeds = 1);

}  // namespace vgdr::scenarios
