// Binds the DEM sections of a scenario file: [material] (or a preset from scenarios/materials/),
// [bed] (fill and sizes), [drum] (the simulated drum), [dem] (time step, skin, threads) and
// [coupling]. Presets: a section may say `preset = "name"`; the preset file's table is read first
// and the keys given beside `preset` override it.
#pragma once
#include <filesystem>
#include <string>

#include "coupling/cosim.h"
#include "particles/bed_preparation.h"
#include "particles/contact_laws.h"
#include "particles/dem.h"
#include "scenarios/schema/paper_hopper.h"
#include "scenarios/schema/schema.h"

namespace vgdr::scenarios {

// A material: the DEM contact parameters plus what the analysis needs.
struct MaterialSpec {
  std::string name = "custom";
  std::string description;                 // what it stands for and where the values came from
  particles::Material dem;                 // contact law parameters
  double bulk_density_kg_m3 = 1500.0;      // of the settled bed (analysis "volume" normalisation)
  double paper_flow_index = -1.0;          // measured GDR flow index (RSD %, Faqih et al. 2006 Table 3);
                                           // -1: not measured
  double paper_bond_number = -1.0;         // the K the paper's DEM matched this powder with (reported
                                           // only; -1: none)
  double bond_number_reference_diameter_m = 0.0;  // > 0: dem.bond_number holds for grains of this
                                           // diameter, m, and a bed of mean diameter d uses
                                           // K * d_ref / d (cohesive length K d kept); 0: K as given
  std::vector<PaperHopperRegime> paper_hopper_regimes;  // the paper's Table 4 cells of this powder
                                           // (scenarios/schema/paper_hopper.h); empty: none
  // The `--set material.KEY=VALUE` items applied on top of the file and its preset, in order: the
  // material is then not the one `name` stands for (material_label says so).
  std::vector<std::string> set_overrides;
};

// How reports name the material: `name`, or "name (modified: N keys)" when --set changed it.
std::string material_label(const MaterialSpec& m);

// The contact-law parameters for grains of mean diameter `mean_diameter_m` (> 0): the material's
// `dem` with the Bond number rescaled to that size when bond_number_reference_diameter_m > 0
// (docs/dem-model.md "Coarse graining of the Bond number").
particles::Material dem_material_for(const MaterialSpec& m, double mean_diameter_m);

// The simulated drum and how its end walls behave.
struct DrumSpec {
  // Defaults: a 1 cm periodic slice of the paper's 8 in. drum, matching the default (paper) rig. The
  // paper's DEM drum is 9 cm x 1 cm, closed (scenarios/paper_drum.toml, on the bench-scale rig).
  double diameter_m = 0.1905;        // inner diameter: 8 in. minus two 1/4 in. walls
  double length_m = 0.01;            // inner length, or the slice length when periodic
  bool periodic = true;              // periodic axial slice (no end walls) standing for a longer drum
  std::string end_walls = "frictionless";  // "frictionless" (paper) | "rotating" (friction, turn with
                                           // the drum) | "fixed" (friction, do not turn); a periodic
                                           // slice has none: bind_drum refuses "rotating"/"fixed" there
  double max_chord_error_m = 2e-6;   // tessellation sagitta bound
};

struct BedSpec {
  double fill_fraction = 0.4;        // bulk volume of the settled bed / drum volume
  double packing_fraction = 0.6;     // solid fraction assumed for the settled bed
  std::string size_kind = "monodisperse";  // "monodisperse" | "uniform" | "lognormal"
  double diameter_m = 2e-3;
  double min_diameter_m = 1.5e-3;
  double max_diameter_m = 2.5e-3;
  double geometric_std = 1.2;
  bool cohesion_during_fill = false; // false: fill and settle without cohesion, switch on before rotation
  double settle_ke_per_particle_J = 1e-10;
  double max_settle_time_s = 3.0;    // give up settling after this; bind_bed refuses values <=
                                     // particles::BedPreparationParams::min_settle_time_s (0.05 s)
};

struct DemSpec {
  double timestep_s = 1e-5;
  double skin_m = 0.5e-3;
  double timestep_safety_fraction = 0.1;
  bool allow_unsafe_timestep = false;
  int threads = 0;                   // 0: all cores (OMP_NUM_THREADS); results depend on this number
  double gravity_m_s2 = kStandardGravity_m_s2;  // |g| along -z, m/s^2: the one g of the scenario (bed,
                                     // rig, truth channels, the RSD's bed weight, hopper laws)
};

void bind_material(TableReader t, MaterialSpec& m);
void bind_drum(TableReader t, DrumSpec& d);
void bind_bed(TableReader t, BedSpec& b);
void bind_dem(TableReader t, DemSpec& d);
void bind_coupling(TableReader t, coupling::CouplingParams& c);

// Directories searched for presets: beside the scenario file, then the source tree's scenarios/.
// `kind` is "materials" or "rigs"; returns the preset file or throws ScenarioError listing the
// available names. A name ending in ".toml" is the path of a preset file (relative to the working
// directory), returned absolute, e.g. `vgdr run --material out/calibrated_material.toml`.
std::filesystem::path find_preset(const std::string& kind, const std::string& name,
                                  const std::filesystem::path& scenario_file);

// Replaces each `preset = "name"` in the root's [material] and [rig] tables by the preset file's
// table with the scenario's keys merged on top (values keep their own file and line for errors).
void expand_presets(toml::value& root, const std::filesystem::path& scenario_file);

// Reads a material preset by name (e.g. "avicel_ph101").
MaterialSpec load_material_preset(const std::string& name);

// Conversions to the particles module (validated there).
// The bed's nominal grain diameter, m: monodisperse diameter, uniform (min+max)/2, lognormal median.
double nominal_diameter_m(const BedSpec& b);
particles::BedPreparationParams bed_preparation_params(const BedSpec& b, const DrumSpec& d, std::uint64_t seed);
particles::DemParams dem_params(const DemSpec& d);

}  // namespace vgdr::scenarios
