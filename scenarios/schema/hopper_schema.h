// The [hopper] section of a hopper scenario (`vgdr hopper`, `vgdr hopper-matrix`): the TOML spec
// with its strings, its key ranges (each written once, used by the binder and by validate), the
// hopper scenario file (loading and checks), and the conversion at the boundary to the SI domain
// types of particles/hopper/ (geometry, fill kind). Geometry is in particle diameters (coarse-grained
// DEM; docs/hopper.md "Scaling").
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "particles/hopper/fill.h"
#include "particles/hopper/vessel.h"
#include "scenarios/run/drum_bed.h"
#include "scenarios/schema/bed_schema.h"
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
                                       // (particles/hopper/drum_bed_transfer.h), settled with cohesion on
  std::string drum_bed_file;           // fill = "drum_bed": the drum run's bed_final.csv, relative to
                                       // the scenario file's folder (or absolute)
  double drum_bed_block_over_d = 4.0;  // fill = "drum_bed": edge of the blocks the drum bed is cut
                                       // into (x and z) / d, in [2, top_diameter_over_d / 2]
  double random_fill_solid_fraction = 0.3;  // target solid fraction of the random insertion (0.05..0.35)
  double particle_diameters_per_inch = 8.0;  // hopper-matrix rule: D/d = orifice_in * this (a modelling
                                       // choice; hopper-matrix --material-file uses
                                       // similarity_diameters_per_inch instead)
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
// Binds [hopper] (checks types and ranges, rejects unknown keys). Cross-field checks: validate().
void bind_hopper(TableReader t, HopperSpec& h);
// Every check of bind_hopper (the same ranges) plus the cross-field ones, for a HopperSpec built in
// code. Throws std::invalid_argument naming the field ("hopper.top_diameter_over_d", ...), value and range.
void validate(const HopperSpec& h);

// The boundary to particles/hopper/: the enums of hopper.vessel and hopper.fill (std::invalid_argument
// naming the key for another string) and the vessel in metres. Preconditions of hopper_geometry:
// validate(h) holds.
particles::hopper::VesselKind vessel_kind(const HopperSpec& h);
particles::hopper::FillKind fill_kind(const HopperSpec& h);
particles::hopper::HopperGeometry hopper_geometry(const HopperSpec& h);

// A hopper scenario: [hopper], [material] (preset allowed), [dem].
struct HopperScenario {
  std::filesystem::path file;
  HopperSpec hopper;
  MaterialSpec material;
  DemSpec dem;
  DrumBed drum_bed;  // fill = "drum_bed": the grains of hopper.drum_bed_file (read and checked by
                     // load_hopper_scenario); empty otherwise
};
// Command-line changes to a hopper scenario (`vgdr hopper --material M --set k=v`, and the runs of
// `vgdr hopper-matrix`): `material` replaces the whole [material] table with that preset, then the
// `set` items ("section.key=value", as `vgdr run --set`) apply to the expanded tree.
struct HopperOverrides {
  std::optional<std::string> material;
  std::vector<std::string> set;
};

// Parses and validates; ScenarioError names file, line, key, value and range. With fill =
// "drum_bed" it also reads hopper.drum_bed_file (relative to the scenario's folder) and checks it
// (readable, header x_m,y_m,z_m,radius_m, check_drum_bed_grains, check_drum_bed_material).
HopperScenario load_hopper_scenario(const std::filesystem::path& file, const HopperOverrides& overrides = {});

// Metres per inch (the paper's orifices are in inches).
inline constexpr double kMetresPerInch = 0.0254;

// Grain diameters per inch of orifice when the DEM hopper keeps the real hopper's size in metres:
// 0.0254 m / d (particle_diameter_m > 0). It follows from the K*d rule of the presets and of a
// calibrated material: the cohesive length K d (cohesive force / grain weight x grain size) is the
// material's constant across grain sizes, so a calibrated K at the drum's real size holds the
// powder's cohesive length in metres, and the hopper whose orifice has the real size has the real
// ratio D / (K d) (docs/hopper.md, "The inch from the K*d rule").
double similarity_diameters_per_inch(double particle_diameter_m);

// Relative tolerance on each grain diameter of a drum bed against hopper.particle_diameter_m.
inline constexpr double kDrumBedDiameterTolerance = 0.01;
// Throws std::invalid_argument naming hopper.drum_bed_file (its value), the file, the grains'
// diameter range and hopper.particle_diameter_m when a grain diameter differs from
// h.particle_diameter_m by more than kDrumBedDiameterTolerance (relative).
void check_drum_bed_grains(const DrumBed& bed, const HopperSpec& h);
// Throws std::invalid_argument naming both materials when the file records its drum run's material
// ("# material = NAME") and `material.name` differs. A file without the record is accepted.
void check_drum_bed_material(const DrumBed& bed, const MaterialSpec& material, const HopperSpec& h);

}  // namespace vgdr::scenarios
