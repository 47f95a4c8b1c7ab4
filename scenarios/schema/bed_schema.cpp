#include "scenarios/schema/bed_schema.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace vgdr::scenarios {
namespace fs = std::filesystem;

void bind_material(TableReader t, MaterialSpec& m) {
  std::string preset;  // already expanded by expand_presets; accepted here so it is not "unknown"
  t.text("preset", preset, "name of a preset in scenarios/materials/ (its keys are read first)");
  t.text("name", m.name, "material name");
  t.text("description", m.description, "what the material stands for and where its values came from");
  auto& d = m.dem;
  t.number("density_kg_m3", d.density_kg_m3, Range::positive(), "kg/m^3", "solid density of the grains");
  t.number("bulk_density_kg_m3", m.bulk_density_kg_m3, Range::positive(), "kg/m^3",
           "bulk density (for the 'volume' normalisation of the signal)");
  t.number("paper_flow_index", m.paper_flow_index, Range::closed(-1.0, 1000.0), "%",
           "the real powder's measured GDR flow index (paper Table 3; -1: not measured); reported, not simulated");
  t.number("paper_bond_number", m.paper_bond_number, Range::closed(-1.0, 1000.0), "",
           "the Bond number the paper's DEM matched this powder with (-1: none); reported, not used");
  t.number("bond_number_reference_diameter_m", m.bond_number_reference_diameter_m, Range::non_negative(), "m",
           "grain diameter at which bond_number holds; other sizes use K * d_ref / d (0: K at any size)");
  t.number("K1_N_m", d.K1_N_m, Range::positive(), "N/m", "Walton-Braun loading stiffness K1");
  t.number("restitution", d.restitution, Range::open_closed(0.0, 1.0), "", "coefficient of restitution e = sqrt(K1/K2)");
  t.number("tangential_stiffness_ratio", d.tangential_stiffness_ratio, Range::open_closed(0.0, 1.0), "",
           "Walton tangential stiffness k_T / K1");
  t.number("mu_s_pp", d.mu_s_pp, Range::non_negative(), "", "particle-particle static friction");
  t.number("mu_d_pp", d.mu_d_pp, Range::non_negative(), "", "particle-particle dynamic friction (<= mu_s_pp)");
  t.number("mu_s_pw", d.mu_s_pw, Range::non_negative(), "", "particle-wall static friction");
  t.number("mu_d_pw", d.mu_d_pw, Range::non_negative(), "", "particle-wall dynamic friction (<= mu_s_pw)");
  t.number("bond_number", d.bond_number, Range::non_negative(), "",
           "Bond number K: square-well cohesive force = K m g (paper: 0..90)");
  t.number("cohesion_range_m", d.cohesion_range_m, Range::non_negative(), "m",
           "square-well width as a surface gap (0: in contact only; at most the particle radius)");
  bind_paper_hopper_regimes(t, m.paper_hopper_regimes);
  t.finish();
}

std::string material_label(const MaterialSpec& m) {
  if (m.set_overrides.empty()) return m.name;
  const std::size_t n = m.set_overrides.size();
  return m.name + " (modified: " + std::to_string(n) + (n == 1 ? " key)" : " keys)");
}

particles::Material dem_material_for(const MaterialSpec& m, double mean_diameter_m) {
  if (!(mean_diameter_m > 0.0)) throw std::invalid_argument("dem_material_for: mean_diameter_m must be > 0");
  particles::Material out = m.dem;
  if (m.bond_number_reference_diameter_m > 0.0)
    out.bond_number = m.dem.bond_number * m.bond_number_reference_diameter_m / mean_diameter_m;
  return out;
}

void bind_drum(TableReader t, DrumSpec& d) {
  t.number("diameter_m", d.diameter_m, Range::positive(), "m", "inner diameter of the simulated drum");
  t.number("length_m", d.length_m, Range::positive(), "m", "inner length, or the slice length when periodic");
  t.boolean("periodic", d.periodic, "periodic axial slice without end walls, standing for the rig's full drum");
  t.choice("end_walls", d.end_walls, {"frictionless", "rotating", "fixed"},
           "closed drum: frictionless (the paper's DEM), rotating with the drum (with wall friction), or fixed to "
           "the frame; a periodic slice has no end walls and accepts only the default \"frictionless\"");
  t.number("max_chord_error_m", d.max_chord_error_m, Range::positive(), "m",
           "largest distance between the facets and the true cylinder (sets the tessellation)");
  if (!t.documenting() && d.periodic && d.end_walls != "frictionless") {
    // Friction end walls of a periodic slice would be silently dropped (it has none).
    std::string msg = "value \"";
    msg += d.end_walls;
    msg += "\" conflicts with drum.periodic = true: a periodic slice has no end walls (allowed with "
           "periodic = true: \"frictionless\", the default, which has no effect); set drum.periodic = false "
           "for a closed drum with ";
    msg += d.end_walls;
    msg += " end walls, or remove drum.end_walls";
    t.fail("end_walls", msg);
  }
  t.finish();
}

void bind_bed(TableReader t, BedSpec& b) {
  t.number("fill_fraction", b.fill_fraction, Range::open(0.0, 1.0), "",
           "bulk volume of the settled bed / drum volume (paper: ~40 %)");
  t.number("packing_fraction", b.packing_fraction, Range::open_closed(0.0, 0.74), "",
           "solid fraction assumed for the settled bed (sets the particle count)");
  t.choice("size_distribution", b.size_kind, {"monodisperse", "uniform", "lognormal"}, "particle size distribution");
  t.number("diameter_m", b.diameter_m, Range::positive(), "m", "diameter (monodisperse) or median (lognormal)");
  t.number("min_diameter_m", b.min_diameter_m, Range::positive(), "m", "uniform: lower bound; lognormal: truncation");
  t.number("max_diameter_m", b.max_diameter_m, Range::positive(), "m", "uniform: upper bound; lognormal: truncation");
  t.number("geometric_std", b.geometric_std, Range::open(1.0, 10.0), "", "lognormal: geometric standard deviation");
  t.boolean("cohesion_during_fill", b.cohesion_during_fill,
            "false: fill and settle without cohesion and switch it on before rotation starts");
  t.number("settle_ke_per_particle_J", b.settle_ke_per_particle_J, Range::positive(), "J",
           "the bed counts as settled when its kinetic energy per particle falls below this");
  // The bed settles for at least particles::BedPreparationParams::min_settle_time_s, so giving up must come later.
  const double min_settle_time_s = particles::BedPreparationParams{}.min_settle_time_s;
  std::string settle_doc = "give up settling after this; the bed settles for at least ";
  settle_doc += format_number(min_settle_time_s);
  settle_doc += " s first";
  t.number("max_settle_time_s", b.max_settle_time_s,
           Range{min_settle_time_s, kMaxSimulatedDuration_s, false, true}, "s", settle_doc);
  t.finish();
}

void bind_dem(TableReader t, DemSpec& d) {
  t.number("timestep_s", d.timestep_s, Range::positive_up_to(kMaxSimulatedDuration_s), "s", "DEM time step");
  t.number("skin_m", d.skin_m, Range::positive(), "m", "Verlet-list and wall-candidate skin");
  t.number("timestep_safety_fraction", d.timestep_safety_fraction, Range::open_closed(0.0, 1.0), "",
           "the step must not exceed this fraction of the critical step (from K1, K2, smallest mass)");
  t.boolean("allow_unsafe_timestep", d.allow_unsafe_timestep, "run even if the step exceeds the safe fraction");
  t.integer("threads", d.threads, 0, kMaxThreads, "OpenMP threads of the DEM (0: all cores); results depend on it");
  t.number("gravity_m_s2", d.gravity_m_s2, Range::open_closed(0.0, 100.0), "m/s^2",
           "gravitational acceleration along -z: the one g of the scenario (the bed, the rig model, the truth "
           "channels, the bed weight of the RSD, the hopper's discharge laws)");
  t.finish();
}

void bind_coupling(TableReader t, coupling::CouplingParams& c) {
  t.number("interval_s", c.interval_s, Range::positive_up_to(kMaxSimulatedDuration_s), "s",
           "coupling interval: a whole number of DEM steps that divides the sample interval 1/sample_rate_hz or "
           "is a whole multiple of it (multiples: for the convergence study; docs/coupling.md)");
  t.finish();
}

fs::path find_preset(const std::string& kind, const std::string& name, const fs::path& scenario_file) {
  if (name.ends_with(".toml")) {  // a preset file given by its path (e.g. calibrate's calibrated_material.toml)
    if (fs::is_regular_file(name)) return fs::absolute(name);
    throw ScenarioError("no " + kind + " preset file " + name + " (a name ending in .toml is a file path)");
  }
  std::vector<fs::path> dirs;
  if (!scenario_file.empty()) dirs.push_back(fs::absolute(scenario_file).parent_path() / kind);
  dirs.push_back(fs::path(VGDR_SOURCE_DIR) / "scenarios" / kind);
  for (const auto& d : dirs) {
    const fs::path f = d / (name + ".toml");
    if (fs::exists(f)) return f;
  }
  std::string available;
  for (const auto& d : dirs) {
    if (!fs::is_directory(d)) continue;
    for (const auto& e : fs::directory_iterator(d)) {
      if (e.path().extension() == ".toml") available += (available.empty() ? "" : ", ") + e.path().stem().string();
    }
  }
  throw ScenarioError("no " + kind + " preset named \"" + name + "\" (available: " + available + ")");
}

namespace {
void merge_into(toml::value& base, const toml::value& over) {
  if (!base.is_table() || !over.is_table()) {
    base = over;
    return;
  }
  for (const auto& [k, v] : over.as_table()) {
    auto& bt = base.as_table();
    auto it = bt.find(k);
    if (it != bt.end() && it->second.is_table() && v.is_table()) {
      merge_into(it->second, v);
    } else {
      bt[k] = v;
    }
  }
}

void expand_one(toml::value& root, const std::string& section, const std::string& kind, const fs::path& file) {
  if (!root.is_table()) return;
  auto& t = root.as_table();
  auto it = t.find(section);
  if (it == t.end() || !it->second.is_table()) return;
  auto pit = it->second.as_table().find("preset");
  if (pit == it->second.as_table().end()) return;
  if (!pit->second.is_string()) {
    throw ScenarioError(file.string() + ":" + std::to_string(pit->second.location().line()) + ": key '" + section +
                        ".preset': expected a string");
  }
  const std::string name = pit->second.as_string().str;
  fs::path preset_file;
  try {
    preset_file = find_preset(kind, name, file);
  } catch (const ScenarioError& e) {
    throw ScenarioError(file.string() + ":" + std::to_string(pit->second.location().line()) + ": key '" + section +
                        ".preset': " + e.what());
  }
  const toml::value preset = parse_toml_file(preset_file.string());
  if (!preset.is_table() || !preset.as_table().count(section)) {
    throw ScenarioError(preset_file.string() + ": a " + kind + " preset must hold a [" + section + "] table");
  }
  toml::value merged = preset.as_table().at(section);
  toml::value over = it->second;
  over.as_table().erase("preset");
  merge_into(merged, over);
  merged.as_table()["preset"] = pit->second;
  it->second = merged;
}
}  // namespace

void expand_presets(toml::value& root, const fs::path& scenario_file) {
  expand_one(root, "material", "materials", scenario_file);
  expand_one(root, "rig", "rigs", scenario_file);
}

MaterialSpec load_material_preset(const std::string& name) {
  const fs::path f = find_preset("materials", name, {});
  const toml::value root = parse_toml_file(f.string());
  MaterialSpec m;
  TableReader reader(root, f.string(), "");
  bind_material(reader.table("material"), m);
  reader.finish();
  particles::validate(m.dem);
  return m;
}

double nominal_diameter_m(const BedSpec& b) {
  if (b.size_kind == "uniform") return 0.5 * (b.min_diameter_m + b.max_diameter_m);
  return b.diameter_m;  // monodisperse: the diameter; lognormal: the median
}

particles::BedPreparationParams bed_preparation_params(const BedSpec& b, const DrumSpec& d, std::uint64_t seed) {
  particles::BedPreparationParams p;
  p.drum.radius_m = 0.5 * d.diameter_m;
  p.drum.length_m = d.length_m;
  p.drum.max_chord_error_m = d.max_chord_error_m;
  p.drum.end_caps = !d.periodic;
  p.drum.frictionless_end_caps = d.end_walls == "frictionless";
  p.periodic_y = d.periodic;
  p.sizes.kind = b.size_kind == "uniform"     ? particles::SizeDistributionKind::uniform
                 : b.size_kind == "lognormal" ? particles::SizeDistributionKind::lognormal
                                              : particles::SizeDistributionKind::monodisperse;
  p.sizes.diameter_m = b.diameter_m;
  p.sizes.min_diameter_m = b.min_diameter_m;
  p.sizes.max_diameter_m = b.max_diameter_m;
  p.sizes.geometric_std = b.geometric_std;
  p.fill_fraction = b.fill_fraction;
  p.packing_fraction = b.packing_fraction;
  p.seed = seed;
  p.cohesion_during_fill = b.cohesion_during_fill;
  p.settle_ke_per_particle_J = b.settle_ke_per_particle_J;
  p.max_settle_time_s = b.max_settle_time_s;  // > p.min_settle_time_s (bind_bed's range)
  return p;
}

particles::DemParams dem_params(const DemSpec& d) {
  particles::DemParams p;
  p.timestep_s = d.timestep_s;
  p.skin_m = d.skin_m;
  p.timestep_safety_fraction = d.timestep_safety_fraction;
  p.allow_unsafe_timestep = d.allow_unsafe_timestep;
  p.num_threads = d.threads;
  p.gravity_m_s2 = Eigen::Vector3d(0.0, 0.0, -d.gravity_m_s2);
  return p;
}

}  // namespace vgdr::scenarios
