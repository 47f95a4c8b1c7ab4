#include "scenarios/schema/hopper_schema.h"

#include "scenarios/schema/scenario.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace vgdr::scenarios {
namespace fs = std::filesystem;
namespace ph = particles::hopper;

namespace {

const std::vector<std::string> kVesselChoices = {"cone", "flat_bottom"};
const std::vector<std::string> kFillChoices = {"lattice", "random", "drum_bed"};

[[noreturn]] void bad(const std::string& field, double value, const std::string& range) {
  std::ostringstream os;
  os << "hopper." << field << " = " << format_number(value) << " is outside the allowed range " << range;
  throw std::invalid_argument(os.str());
}
void check_choice(const char* field, const std::string& value, const std::vector<std::string>& choices) {
  if (std::find(choices.begin(), choices.end(), value) != choices.end()) return;
  std::string msg = std::string("hopper.") + field + " = \"" + value + "\" is not one of ";
  for (std::size_t i = 0; i < choices.size(); ++i) msg.append(i ? ", \"" : "\"").append(choices[i]).append("\"");
  throw std::invalid_argument(msg);
}

// The cross-field checks (each key's own range is in hopper_keys).
void validate_cross_fields(const HopperSpec& h) {
  if (vessel_kind(h) == ph::VesselKind::flat_bottom && !(h.bin_height_over_d > 0.0))
    bad("bin_height_over_d", h.bin_height_over_d, "(0, 500] when vessel = \"flat_bottom\"");
  const bool drum_bed = fill_kind(h) == ph::FillKind::drum_bed;
  if (drum_bed && h.drum_bed_file.empty())
    throw std::invalid_argument("hopper.drum_bed_file is required (a drum run's bed_final.csv) when hopper.fill = \"drum_bed\"");
  if (drum_bed && !(h.drum_bed_block_over_d >= 2.0 && h.drum_bed_block_over_d <= std::min(20.0, 0.5 * h.top_diameter_over_d)))
    bad("drum_bed_block_over_d", h.drum_bed_block_over_d, "[2, min(20, top_diameter_over_d / 2)] when fill = \"drum_bed\"");
  if (!(h.top_diameter_over_d >= h.orifice_over_d + 2.0))
    bad("top_diameter_over_d", h.top_diameter_over_d, "[orifice_over_d + 2, 200]");
  if (h.vibration_amplitude_m > 0.0 && !(h.vibration_frequency_Hz > 0.0))
    bad("vibration_frequency_Hz", h.vibration_frequency_Hz, "(0, inf) when vibration_amplitude_m > 0");
  if (!(h.sample_interval_s <= h.arch_window_s)) bad("sample_interval_s", h.sample_interval_s, "(0, arch_window_s]");
  if (!(h.stall_stop_s >= h.arch_window_s)) bad("stall_stop_s", h.stall_stop_s, "[arch_window_s, inf)");
}

// The checks of bind_hopper for a HopperSpec in memory: hopper_keys' ranges and choices.
struct RangeCheck {
  void number(const char* key, double v, const Range& range, const char*, const char*) const {
    if (!range.contains(v)) bad(key, v, range.describe());
  }
  void integer(const char* key, std::int64_t v, std::int64_t lo, std::int64_t hi, const char*) const {
    if (v < lo || v > hi)
      bad(key, static_cast<double>(v), "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  void choice(const char* key, const std::string& v, const std::vector<std::string>& choices, const char*) const {
    check_choice(key, v, choices);
  }
  void text(const char*, const std::string&, const char*) const {}
};

// Every [hopper] key with its range, written once: read by bind_hopper (Keys = TableReader) and
// checked by validate (Keys = RangeCheck). The order is the scenario reference's.
template <class Keys>
void hopper_keys(Keys& t, HopperSpec& h) {
  t.choice("vessel", h.vessel, kVesselChoices,
           "cone: conical hopper (+ optional bin); flat_bottom: bin on a flat plate with the orifice (needs bin_height_over_d > 0)");
  t.number("wall_angle_deg", h.wall_angle_deg, Range::closed(kMinHopperWallAngle_deg, kMaxHopperWallAngle_deg), "deg",
           "hopper wall angle from the horizontal (paper: 35..75); half-angle from vertical = 90 - this; unused for vessel = flat_bottom");
  t.number("particle_diameter_m", h.particle_diameter_m, Range::positive(), "m", "DEM particle diameter d");
  t.number("orifice_over_d", h.orifice_over_d, Range::closed(1.0, 50.0), "", "orifice diameter / d");
  t.number("top_diameter_over_d", h.top_diameter_over_d, Range::closed(2.0, 200.0), "",
           "cone top (and bin) diameter / d");
  t.number("bin_height_over_d", h.bin_height_over_d, Range::closed(0.0, 500.0), "",
           "height of the cylindrical bin above the cone / d (0: none)");
  t.integer("max_particles", h.max_particles, 0, kMaxParticles, "cap on inserted particles (0: fill the vessel)");
  t.choice("fill", h.fill, kFillChoices,
           "insertion: lattice (ordered, settles crystalline), random (random sequential insertion, settles random) "
           "or drum_bed (the grains of a drum bed at the end of a vgdr run, drum_bed_file, moved block by block "
           "into the vessel and settled with cohesion on; docs/hopper.md)");
  t.text("drum_bed_file", h.drum_bed_file,
         "fill = drum_bed: the drum run's bed_final.csv (x_m,y_m,z_m,radius_m), relative to the scenario file's folder (unused by the other fills)");
  t.number("drum_bed_block_over_d", h.drum_bed_block_over_d, Range::closed(2.0, 20.0), "",
           "fill = drum_bed: edge (x and z) of the blocks the drum bed is cut into / d; at most top_diameter_over_d / 2");
  t.number("random_fill_solid_fraction", h.random_fill_solid_fraction, Range::closed(0.05, 0.35), "",
           "target solid fraction of the random insertion (fill = random)");
  t.number("particle_diameters_per_inch", h.particle_diameters_per_inch, Range::positive(), "1/in",
           "hopper-matrix scaling: orifice D/d = orifice in inches * this");
  t.number("vibration_amplitude_m", h.vibration_amplitude_m, Range::non_negative(), "m",
           "amplitude of the steady vertical vibration of the hopper (0: none)");
  t.number("vibration_frequency_Hz", h.vibration_frequency_Hz, Range::non_negative_up_to(kMaxRate_hz), "Hz",
           "vibration frequency (> 0 when vibrating)");
  t.number("removal_depth_over_d", h.removal_depth_over_d, Range::closed(1.0, 100.0), "",
           "particles this many d below the orifice (or beside the vessel below the cone top) are "
           "removed and counted as discharged");
  t.number("discharge_time_s", h.discharge_time_s, Range::positive_up_to(kMaxSimulatedDuration_s), "s", "longest discharge simulated");
  t.number("sample_interval_s", h.sample_interval_s, Range::positive_up_to(kMaxSimulatedDuration_s), "s", "discharge record interval");
  t.number("arch_window_s", h.arch_window_s, Range::positive_up_to(kMaxSimulatedDuration_s), "s",
           "no discharge for this long while not empty counts as a stoppage (arch)");
  t.number("stall_stop_s", h.stall_stop_s, Range::positive_up_to(kMaxSimulatedDuration_s), "s", "end the run after no discharge for this long");
  t.number("empty_fraction", h.empty_fraction, Range::open(0.0, 1.0), "",
           "the hopper counts as empty below this fraction of the initial mass");
  t.number("stagnant_speed_fraction", h.stagnant_speed_fraction, Range::open(0.0, 1.0), "",
           "stagnant: |v| < this * sqrt(g D)");
  t.number("mass_flow_velocity_ratio", h.mass_flow_velocity_ratio, Range::open(0.0, 1.0), "",
           "mass flow needs wall/core mean speed above this");
  t.number("mass_flow_max_stagnant_fraction", h.mass_flow_max_stagnant_fraction, Range::closed(0.0, 1.0), "",
           "mass flow allows at most this stagnant fraction");
  t.number("effective_friction_angle_deg", h.effective_friction_angle_deg, Range::closed(20.0, 70.0), "deg",
           "Jenike effective angle of internal friction of the material, for the mass-flow boundary in summary.json");
  t.number("settle_ke_per_particle_J", h.settle_ke_per_particle_J, Range::positive(), "J",
           "fill counts as settled below this kinetic energy per particle");
  t.number("max_settle_time_s", h.max_settle_time_s, Range::positive_up_to(kMaxSimulatedDuration_s), "s", "give up settling after this");
  t.number("vtk_interval_s", h.vtk_interval_s, Range::non_negative_up_to(kMaxSimulatedDuration_s), "s", "VTK snapshot interval (0: none)");
  t.integer("seed", h.seed, 0, std::numeric_limits<std::int64_t>::max(), "RNG seed of the lattice jitter");
}

}  // namespace

void bind_hopper(TableReader t, HopperSpec& h) {
  hopper_keys(t, h);
  t.finish();
}

void validate(const HopperSpec& h) {
  RangeCheck check;
  HopperSpec copy = h;
  hopper_keys(check, copy);
  validate_cross_fields(h);
}

ph::VesselKind vessel_kind(const HopperSpec& h) {
  check_choice("vessel", h.vessel, kVesselChoices);
  return h.vessel == "flat_bottom" ? ph::VesselKind::flat_bottom : ph::VesselKind::cone;
}

ph::FillKind fill_kind(const HopperSpec& h) {
  check_choice("fill", h.fill, kFillChoices);
  if (h.fill == "random") return ph::FillKind::random;
  if (h.fill == "drum_bed") return ph::FillKind::drum_bed;
  return ph::FillKind::lattice;
}

ph::HopperGeometry hopper_geometry(const HopperSpec& h) {
  ph::VesselInDiameters v;
  v.vessel = vessel_kind(h);
  v.particle_diameter_m = h.particle_diameter_m;
  v.wall_angle_from_horizontal_deg = h.wall_angle_deg;
  v.orifice_over_d = h.orifice_over_d;
  v.top_diameter_over_d = h.top_diameter_over_d;
  v.bin_height_over_d = h.bin_height_over_d;
  v.removal_depth_over_d = h.removal_depth_over_d;
  return ph::HopperGeometry(v);
}

HopperScenario load_hopper_scenario(const fs::path& file, const HopperOverrides& overrides) {
  toml::value root = parse_toml_file(file.string());
  if (overrides.material) root.as_table()["material"] = toml::table{{"preset", *overrides.material}};
  expand_presets(root, file);
  if (!overrides.set.empty()) apply_set_overrides(root, overrides.set);
  HopperScenario s;
  s.file = file;
  TableReader reader(root, file.string(), "");
  bind_hopper(reader.table("hopper"), s.hopper);
  bind_material(reader.table("material"), s.material);
  bind_dem(reader.table("dem"), s.dem);
  reader.finish();
  try {
    validate(s.hopper);
    particles::validate(s.material.dem);
  } catch (const std::invalid_argument& e) {
    // Cross-field errors: point at the section (the field is named in the message).
    const std::string msg = e.what();
    const std::string key = msg.substr(0, msg.find(' '));
    throw ScenarioError(locate_key(root, file.string(), key) + ": " + msg);
  }
  if (fill_kind(s.hopper) == particles::hopper::FillKind::drum_bed) {
    const std::string where = locate_key(root, file.string(), "hopper.drum_bed_file");
    fs::path bed_file = s.hopper.drum_bed_file;
    if (bed_file.is_relative()) bed_file = file.parent_path() / bed_file;
    try {
      s.drum_bed = read_drum_bed_csv(bed_file);
      check_drum_bed_grains(s.drum_bed, s.hopper);
      check_drum_bed_material(s.drum_bed, s.material, s.hopper);
    } catch (const ScenarioError& e) {
      std::string msg = where;
      msg.append(": hopper.drum_bed_file = \"").append(s.hopper.drum_bed_file).append("\": ").append(e.what());
      throw ScenarioError(msg);
    } catch (const std::invalid_argument& e) {
      std::string msg = where;
      msg.append(": ").append(e.what());
      throw ScenarioError(msg);
    }
  }
  return s;
}

void check_drum_bed_grains(const DrumBed& bed, const HopperSpec& h) {
  double dmin = std::numeric_limits<double>::infinity(), dmax = 0.0;
  for (const DrumBedGrain& g : bed.grains) {
    dmin = std::min(dmin, 2.0 * g.radius_m);
    dmax = std::max(dmax, 2.0 * g.radius_m);
  }
  const double d = h.particle_diameter_m;
  if (std::abs(dmin - d) <= kDrumBedDiameterTolerance * d && std::abs(dmax - d) <= kDrumBedDiameterTolerance * d) return;
  std::ostringstream os;
  os << "hopper.drum_bed_file = \"" << h.drum_bed_file << "\" (" << bed.file.string() << "): grain diameters "
     << format_number(dmin);
  if (dmax != dmin) os << " .. " << format_number(dmax);
  os << " m do not match hopper.particle_diameter_m = " << format_number(d) << " m (allowed: every grain within "
     << format_number(100.0 * kDrumBedDiameterTolerance) << " %, a monodisperse bed of that diameter)";
  throw std::invalid_argument(os.str());
}

void check_drum_bed_material(const DrumBed& bed, const MaterialSpec& material, const HopperSpec& h) {
  const std::string recorded = bed.material();
  if (recorded.empty() || recorded == material.name) return;
  std::ostringstream os;
  os << "hopper.drum_bed_file = \"" << h.drum_bed_file << "\" (" << bed.file.string() << ") is a bed of material \""
     << recorded << "\", but the hopper's material is \"" << material.name
     << "\" (the drum-bed fill needs the drum run's material: set [material] preset = \"" << recorded << "\")";
  throw std::invalid_argument(os.str());
}

double similarity_diameters_per_inch(double particle_diameter_m) {
  if (!(particle_diameter_m > 0.0) || !std::isfinite(particle_diameter_m))
    throw_invalid_value("hopper.particle_diameter_m", particle_diameter_m, "finite and > 0");
  return kMetresPerInch / particle_diameter_m;
}

}  // namespace vgdr::scenarios
