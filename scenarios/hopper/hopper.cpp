#include "scenarios/hopper/hopper.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "particles/bed.h"
#include "particles/mesh.h"
#include "particles/size_distribution.h"
#include "scenarios/report/heatmap.h"
#include "scenarios/hopper/hopper_cells.h"
#include "scenarios/hopper/hopper_drum_fill.h"
#include "scenarios/report/plot.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/report/vtk.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double deg2rad(double deg) { return deg * kPi / 180.0; }

[[noreturn]] void bad(const std::string& field, double value, const std::string& range) {
  std::ostringstream os;
  os << "hopper." << field << " = " << format_number(value) << " is outside the allowed range " << range;
  throw std::invalid_argument(os.str());
}
}  // namespace

void bind_hopper(TableReader t, HopperSpec& h) {
  t.choice("vessel", h.vessel, {"cone", "flat_bottom"},
           "cone: conical hopper (+ optional bin); flat_bottom: bin on a flat plate with the orifice (needs bin_height_over_d > 0)");
  t.number("wall_angle_deg", h.wall_angle_deg, Range::closed(15.0, 85.0), "deg",
           "hopper wall angle from the horizontal (paper: 35..75); half-angle from vertical = 90 - this; unused for vessel = flat_bottom");
  t.number("particle_diameter_m", h.particle_diameter_m, Range::positive(), "m", "DEM particle diameter d");
  t.number("orifice_over_d", h.orifice_over_d, Range::closed(1.0, 50.0), "", "orifice diameter / d");
  t.number("top_diameter_over_d", h.top_diameter_over_d, Range::closed(2.0, 200.0), "",
           "cone top (and bin) diameter / d");
  t.number("bin_height_over_d", h.bin_height_over_d, Range::closed(0.0, 500.0), "",
           "height of the cylindrical bin above the cone / d (0: none)");
  t.integer("max_particles", h.max_particles, 0, 10000000, "cap on inserted particles (0: fill the vessel)");
  t.choice("fill", h.fill, {"lattice", "random", "drum_bed"},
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
  t.number("vibration_frequency_Hz", h.vibration_frequency_Hz, Range::non_negative(), "Hz",
           "vibration frequency (> 0 when vibrating)");
  t.number("removal_depth_over_d", h.removal_depth_over_d, Range::closed(1.0, 100.0), "",
           "particles this many d below the orifice (or beside the vessel below the cone top) are "
           "removed and counted as discharged");
  t.number("discharge_time_s", h.discharge_time_s, Range::positive(), "s", "longest discharge simulated");
  t.number("sample_interval_s", h.sample_interval_s, Range::positive(), "s", "discharge record interval");
  t.number("arch_window_s", h.arch_window_s, Range::positive(), "s",
           "no discharge for this long while not empty counts as a stoppage (arch)");
  t.number("stall_stop_s", h.stall_stop_s, Range::positive(), "s", "end the run after no discharge for this long");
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
  t.number("max_settle_time_s", h.max_settle_time_s, Range::positive(), "s", "give up settling after this");
  t.number("vtk_interval_s", h.vtk_interval_s, Range::non_negative(), "s", "VTK snapshot interval (0: none)");
  t.integer("seed", h.seed, 0, std::numeric_limits<std::int64_t>::max(), "RNG seed of the lattice jitter");
  t.finish();
}

void validate(const HopperSpec& h) {
  if (h.vessel != "cone" && h.vessel != "flat_bottom")
    throw std::invalid_argument("hopper.vessel = \"" + h.vessel + "\" is not one of \"cone\", \"flat_bottom\"");
  if (is_flat_bottom(h) && !(h.bin_height_over_d > 0.0))
    bad("bin_height_over_d", h.bin_height_over_d, "(0, 500] when vessel = \"flat_bottom\"");
  if (h.fill != "lattice" && h.fill != "random" && h.fill != "drum_bed") {
    std::string msg = "hopper.fill = \"";
    msg.append(h.fill).append("\" is not one of \"lattice\", \"random\", \"drum_bed\"");
    throw std::invalid_argument(msg);
  }
  if (h.fill == "drum_bed" && h.drum_bed_file.empty())
    throw std::invalid_argument("hopper.drum_bed_file is required (a drum run's bed_final.csv) when hopper.fill = \"drum_bed\"");
  if (h.fill == "drum_bed" &&
      !(h.drum_bed_block_over_d >= 2.0 && h.drum_bed_block_over_d <= std::min(20.0, 0.5 * h.top_diameter_over_d)))
    bad("drum_bed_block_over_d", h.drum_bed_block_over_d, "[2, min(20, top_diameter_over_d / 2)] when fill = \"drum_bed\"");
  if (!(h.random_fill_solid_fraction >= 0.05 && h.random_fill_solid_fraction <= 0.35))
    bad("random_fill_solid_fraction", h.random_fill_solid_fraction, "[0.05, 0.35]");
  if (!(h.effective_friction_angle_deg >= 20.0 && h.effective_friction_angle_deg <= 70.0))
    bad("effective_friction_angle_deg", h.effective_friction_angle_deg, "[20, 70]");
  if (!(h.wall_angle_deg >= 15.0 && h.wall_angle_deg <= 85.0)) bad("wall_angle_deg", h.wall_angle_deg, "[15, 85]");
  if (!(h.particle_diameter_m > 0.0)) bad("particle_diameter_m", h.particle_diameter_m, "(0, inf)");
  if (!(h.orifice_over_d >= 1.0 && h.orifice_over_d <= 50.0)) bad("orifice_over_d", h.orifice_over_d, "[1, 50]");
  if (!(h.top_diameter_over_d >= h.orifice_over_d + 2.0 && h.top_diameter_over_d <= 200.0))
    bad("top_diameter_over_d", h.top_diameter_over_d, "[orifice_over_d + 2, 200]");
  if (!(h.bin_height_over_d >= 0.0)) bad("bin_height_over_d", h.bin_height_over_d, "[0, inf)");
  if (h.max_particles < 0) bad("max_particles", h.max_particles, "[0, 10000000]");
  if (!(h.particle_diameters_per_inch > 0.0)) bad("particle_diameters_per_inch", h.particle_diameters_per_inch, "(0, inf)");
  if (!(h.vibration_amplitude_m >= 0.0)) bad("vibration_amplitude_m", h.vibration_amplitude_m, "[0, inf)");
  if (h.vibration_amplitude_m > 0.0 && !(h.vibration_frequency_Hz > 0.0))
    bad("vibration_frequency_Hz", h.vibration_frequency_Hz, "(0, inf) when vibration_amplitude_m > 0");
  if (!(h.removal_depth_over_d >= 1.0)) bad("removal_depth_over_d", h.removal_depth_over_d, "[1, 100]");
  if (!(h.discharge_time_s > 0.0)) bad("discharge_time_s", h.discharge_time_s, "(0, inf)");
  if (!(h.sample_interval_s > 0.0 && h.sample_interval_s <= h.arch_window_s))
    bad("sample_interval_s", h.sample_interval_s, "(0, arch_window_s]");
  if (!(h.stall_stop_s >= h.arch_window_s)) bad("stall_stop_s", h.stall_stop_s, "[arch_window_s, inf)");
  if (!(h.empty_fraction > 0.0 && h.empty_fraction < 1.0)) bad("empty_fraction", h.empty_fraction, "(0, 1)");
  if (!(h.stagnant_speed_fraction > 0.0 && h.stagnant_speed_fraction < 1.0))
    bad("stagnant_speed_fraction", h.stagnant_speed_fraction, "(0, 1)");
  if (!(h.mass_flow_velocity_ratio > 0.0 && h.mass_flow_velocity_ratio < 1.0))
    bad("mass_flow_velocity_ratio", h.mass_flow_velocity_ratio, "(0, 1)");
  if (!(h.mass_flow_max_stagnant_fraction >= 0.0 && h.mass_flow_max_stagnant_fraction <= 1.0))
    bad("mass_flow_max_stagnant_fraction", h.mass_flow_max_stagnant_fraction, "[0, 1]");
  if (!(h.settle_ke_per_particle_J > 0.0)) bad("settle_ke_per_particle_J", h.settle_ke_per_particle_J, "(0, inf)");
  if (!(h.max_settle_time_s > 0.0)) bad("max_settle_time_s", h.max_settle_time_s, "(0, inf)");
  if (!(h.vtk_interval_s >= 0.0)) bad("vtk_interval_s", h.vtk_interval_s, "[0, inf)");
  if (h.seed < 0) bad("seed", static_cast<double>(h.seed), "[0, 2^63)");
}

HopperScenario load_hopper_scenario(const fs::path& file) {
  toml::value root = parse_toml_file(file.string());
  expand_presets(root, file);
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
  if (s.hopper.fill == "drum_bed") {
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

bool is_flat_bottom(const HopperSpec& h) { return h.vessel == "flat_bottom"; }

double hopper_half_angle_from_vertical_deg(const HopperSpec& h) {
  return is_flat_bottom(h) ? 90.0 : 90.0 - h.wall_angle_deg;
}

double hopper_measurement_section_top_m(const HopperSpec& h) {
  if (!is_flat_bottom(h)) return hopper_cone_height_m(h);
  return 0.5 * (h.top_diameter_over_d - h.orifice_over_d) * h.particle_diameter_m;
}

double hopper_cone_height_m(const HopperSpec& h) {
  if (is_flat_bottom(h)) return 0.0;
  return 0.5 * (h.top_diameter_over_d - h.orifice_over_d) * h.particle_diameter_m *
         std::tan(deg2rad(h.wall_angle_deg));
}

bool hopper_particle_discharged(const HopperSpec& h, double x_m, double y_m, double z_m) {
  const double d = h.particle_diameter_m;
  if (z_m < -h.removal_depth_over_d * d) return true;
  const double R_top = 0.5 * h.top_diameter_over_d * d;
  return z_m < hopper_cone_height_m(h) && std::hypot(x_m, y_m) > R_top;
}

double hopper_wall_distance_m(const HopperSpec& h, double rho_m, double z_m) {
  const double hc = hopper_cone_height_m(h);
  const double R_top = 0.5 * h.top_diameter_over_d * h.particle_diameter_m;
  if (z_m >= hc) return R_top - rho_m;
  const double a = deg2rad(h.wall_angle_deg);
  const double R0 = 0.5 * h.orifice_over_d * h.particle_diameter_m;
  // Distance to the generator through (R0, 0) at angle a from the horizontal (meridional plane).
  return z_m * std::cos(a) - (rho_m - R0) * std::sin(a);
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

  // Steady window: samples with the discharged mass between 20 % and 80 % of the final mass.
  double sw = 0, st_ = 0, sm = 0, stt = 0, stm = 0;
  double ratio_sum = 0.0, stag_sum = 0.0, sec_sum = 0.0;
  int ratio_n = 0, stag_n = 0, sec_n = 0;
  for (const FlowSample& s : samples) {
    if (m_final <= 0.0) break;
    const double f = s.discharged_mass_kg / m_final;
    if (f < 0.2 || f > 0.8) continue;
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

double jenike_conical_mass_flow_half_angle_deg(double delta_deg, double phi_w_deg) {
  const double delta_min = std::asin(1.0 / 3.0) * 180.0 / kPi;
  if (!(delta_deg >= delta_min && delta_deg < 90.0)) {
    std::ostringstream os;
    os << "jenike_conical_mass_flow_half_angle_deg: effective_friction_angle_deg = " << format_number(delta_deg)
       << " is outside the allowed range [19.47, 90)";
    throw std::invalid_argument(os.str());
  }
  if (!(phi_w_deg >= 0.0 && phi_w_deg < 90.0)) {
    std::ostringstream os;
    os << "jenike_conical_mass_flow_half_angle_deg: wall_friction_angle_deg = " << format_number(phi_w_deg)
       << " is outside the allowed range [0, 90)";
    throw std::invalid_argument(os.str());
  }
  const double sd = std::sin(deg2rad(delta_deg));
  const double arg = std::min(1.0, (1.0 - sd) / (2.0 * sd));
  return 90.0 - 0.5 * std::acos(arg) * 180.0 / kPi - phi_w_deg;
}

JenikeExpectation jenike_expectation(const HopperSpec& h, const particles::Material& m) {
  JenikeExpectation j;
  j.effective_friction_angle_deg = h.effective_friction_angle_deg;
  j.wall_friction_angle_deg = std::atan(m.mu_d_pw) * 180.0 / kPi;
  j.mass_flow_half_angle_deg = jenike_conical_mass_flow_half_angle_deg(j.effective_friction_angle_deg, j.wall_friction_angle_deg);
  j.half_angle_from_vertical_deg = hopper_half_angle_from_vertical_deg(h);
  j.mass_flow = !is_flat_bottom(h) && j.half_angle_from_vertical_deg < j.mass_flow_half_angle_deg;
  return j;
}

double beverloo_rate_kg_s(double bulk_density_kg_m3, double orifice_m, double particle_diameter_m, double C,
                          double k, double g_m_s2) {
  const double De = orifice_m - k * particle_diameter_m;
  if (De <= 0.0) return 0.0;
  return C * bulk_density_kg_m3 * std::sqrt(g_m_s2) * std::pow(De, 2.5);
}

double rose_tanaka_factor(double half_angle_from_vertical_deg, double phi_d_deg) {
  if (half_angle_from_vertical_deg >= 90.0 - phi_d_deg) return 1.0;
  return std::pow(std::tan(deg2rad(half_angle_from_vertical_deg)) * std::tan(deg2rad(phi_d_deg)), -0.35);
}

// ---- The run -----------------------------------------------------------------------------------
namespace {

struct Vessel {
  double d, r, R0, R_top, hc, hb, top_z;
};

Vessel vessel_of(const HopperSpec& h) {
  Vessel v;
  v.d = h.particle_diameter_m;
  v.r = 0.5 * v.d;
  v.R0 = 0.5 * h.orifice_over_d * v.d;
  v.R_top = 0.5 * h.top_diameter_over_d * v.d;
  v.hc = hopper_cone_height_m(h);
  v.hb = h.bin_height_over_d * v.d;
  v.top_z = v.hc + v.hb;
  return v;
}

// Lattice sites (spacing 1.1 d, jitter +-0.04 d) whose sphere lies inside the vessel, bottom up.
particles::ParticleState insert_hopper_particles(const HopperSpec& h, double density) {
  const Vessel v = vessel_of(h);
  const double s = 1.1 * v.d, jitter = 0.04 * v.d, margin = 0.05 * v.d;
  particles::Rng rng(static_cast<std::uint64_t>(h.seed));
  particles::ParticleState p;
  const int nxy = static_cast<int>(std::ceil(v.R_top / s)) + 1;
  for (double z = v.r + margin + jitter; z + v.r + jitter <= v.top_z; z += s) {
    for (int ix = -nxy; ix <= nxy; ++ix) {
      for (int iy = -nxy; iy <= nxy; ++iy) {
        // Odd layers offset by half a spacing (denser than simple cubic, no overlaps).
        const double off = (static_cast<int>(std::lround(z / s)) % 2) ? 0.5 * s : 0.0;
        const double x = ix * s + off + rng.uniform(-jitter, jitter);
        const double y = iy * s + off + rng.uniform(-jitter, jitter);
        const double zz = z + rng.uniform(-jitter, jitter);
        if (hopper_wall_distance_m(h, std::hypot(x, y), zz) < v.r + margin) continue;
        if (hopper_wall_distance_m(h, std::hypot(x, y), std::min(zz, v.hc)) < v.r + margin) continue;
        p.add(Eigen::Vector3d(x, y, zz), v.r, density);
        if (h.max_particles > 0 && p.size() >= static_cast<std::size_t>(h.max_particles)) return p;
      }
    }
  }
  return p;
}

// Random sequential insertion: uniform candidate centres in the vessel's bounding cylinder, kept if
// the sphere lies inside the vessel (margin as the lattice) and overlaps no kept sphere (cell grid of
// size d), until the kept volume reaches random_fill_solid_fraction of the vessel volume or
// 200 x the target count of candidates was tried. Sorted bottom up (so max_particles keeps the
// lowest).
particles::ParticleState insert_random_particles(const HopperSpec& h, double density) {
  const Vessel v = vessel_of(h);
  const double margin = 0.05 * v.d;
  particles::Rng rng(static_cast<std::uint64_t>(h.seed));
  double vessel_vol = kPi * v.R_top * v.R_top * v.hb;
  if (v.hc > 0.0) vessel_vol += kPi * v.hc / 3.0 * (v.R0 * v.R0 + v.R0 * v.R_top + v.R_top * v.R_top);
  const double vp = kPi / 6.0 * v.d * v.d * v.d;
  const auto target = static_cast<std::size_t>(h.random_fill_solid_fraction * vessel_vol / vp);
  const int nc = static_cast<int>(std::ceil(2.0 * v.R_top / v.d)) + 1;
  const int nzc = static_cast<int>(std::ceil(v.top_z / v.d)) + 1;
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(nc * nc * nzc));
  auto cell_of = [&](double c, int n, double lo) { return std::clamp(static_cast<int>((c - lo) / v.d), 0, n - 1); };
  std::vector<Eigen::Vector3d> kept;
  const std::size_t max_tries = 200 * std::max<std::size_t>(target, 1);
  for (std::size_t tries = 0; tries < max_tries && kept.size() < target; ++tries) {
    const Eigen::Vector3d c(rng.uniform(-v.R_top, v.R_top), rng.uniform(-v.R_top, v.R_top), rng.uniform(0.0, v.top_z));
    const double rho = std::hypot(c.x(), c.y());
    if (c.z() < v.r + margin || c.z() > v.top_z - v.r - margin) continue;
    if (hopper_wall_distance_m(h, rho, c.z()) < v.r + margin) continue;
    if (hopper_wall_distance_m(h, rho, std::min(c.z(), v.hc)) < v.r + margin) continue;
    const int ix = cell_of(c.x(), nc, -v.R_top), iy = cell_of(c.y(), nc, -v.R_top), iz = cell_of(c.z(), nzc, 0.0);
    bool overlap = false;
    for (int a = std::max(0, ix - 1); a <= std::min(nc - 1, ix + 1) && !overlap; ++a)
      for (int b = std::max(0, iy - 1); b <= std::min(nc - 1, iy + 1) && !overlap; ++b)
        for (int e = std::max(0, iz - 1); e <= std::min(nzc - 1, iz + 1) && !overlap; ++e)
          for (std::uint32_t k : cells[static_cast<std::size_t>((e * nc + b) * nc + a)])
            if ((kept[k] - c).squaredNorm() < (v.d + margin) * (v.d + margin)) { overlap = true; break; }
    if (overlap) continue;
    cells[static_cast<std::size_t>((iz * nc + iy) * nc + ix)].push_back(static_cast<std::uint32_t>(kept.size()));
    kept.push_back(c);
  }
  std::sort(kept.begin(), kept.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.z() < b.z(); });
  particles::ParticleState p;
  for (const auto& c : kept) {
    p.add(c, v.r, density);
    if (h.max_particles > 0 && p.size() >= static_cast<std::size_t>(h.max_particles)) break;
  }
  return p;
}

struct MapAccumulator {
  int nr = 0, nz = 0;
  double dr = 0, dz = 0;
  std::vector<double> sum;
  std::vector<double> count;
};

}  // namespace

HopperRunResult simulate_hopper(const HopperScenario& s, const fs::path& vtk_dir, bool quiet) {
  const HopperSpec& h = s.hopper;
  validate(h);
  const auto wall_t0 = std::chrono::steady_clock::now();
  const Vessel v = vessel_of(h);
  particles::Material mat = dem_material_for(s.material, s.hopper.particle_diameter_m);  // K rescaled to d
  particles::validate(mat);

  // Walls: cone or flat bottom plate (id 0), bin (optional for a cone), lid, gate plate under the
  // orifice.
  particles::WallSet walls;
  const double chord_error_m = std::min(particles::kDefaultMaxChordErrorM * 5.0, 0.01 * v.d);
  std::vector<std::uint32_t> vessel_walls;
  if (is_flat_bottom(h)) {
    particles::AnnulusSpec bottom;
    bottom.inner_radius_m = v.R0;
    bottom.outer_radius_m = v.R_top;
    bottom.z_m = 0.0;
    bottom.normal_sign = +1;
    bottom.max_chord_error_m = chord_error_m;
    vessel_walls.push_back(walls.add_wall("bottom", particles::make_annulus(bottom)));
  } else {
    particles::ConeHopperSpec cone;
    cone.wall_angle_from_horizontal_deg = h.wall_angle_deg;
    cone.orifice_diameter_m = 2.0 * v.R0;
    cone.height_m = v.hc;
    cone.max_chord_error_m = chord_error_m;
    vessel_walls.push_back(walls.add_wall("cone", particles::make_cone_hopper(cone)));
  }
  particles::RigidMotion bin_base;  // bin pose at rest (identity if no bin)
  if (v.hb > 0.0) {
    particles::DrumShellSpec shell;
    shell.radius_m = v.R_top;
    shell.y_min_m = 0.0;
    shell.y_max_m = v.hb;
    shell.max_chord_error_m = chord_error_m;
    vessel_walls.push_back(walls.add_wall("bin", particles::make_drum_shell(shell)));
    // Body y -> world z (rotation +90 deg about x), raised to the cone top.
    bin_base.rotation << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    bin_base.translation_m = Eigen::Vector3d(0, 0, v.hc);
    walls.set_motion(vessel_walls.back(), bin_base);
  }
  // Lid over the top rim, moving with the vessel, so vibration cannot throw particles out.
  vessel_walls.push_back(walls.add_wall(
      "lid", particles::make_plate(Eigen::Vector3d(0, 0, v.top_z), -Eigen::Vector3d::UnitZ(), v.R_top + v.d, v.R_top + v.d)));
  const std::uint32_t lid = vessel_walls.back();
  const std::uint32_t gate = walls.add_wall(
      "gate", particles::make_plate(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), v.R0 + 2 * v.d, v.R0 + 2 * v.d));

  HopperRunResult res;
  particles::ParticleState ps;
  if (h.fill == "drum_bed") {
    // The drum bed moved block by block into the vessel, up to the lattice fill's count.
    if (s.drum_bed.grains.empty())
      throw std::invalid_argument("hopper: fill = \"drum_bed\" but the scenario holds no drum bed (load it with load_hopper_scenario)");
    check_drum_bed_grains(s.drum_bed, h);
    check_drum_bed_material(s.drum_bed, s.material, h);
    const std::size_t target = insert_hopper_particles(h, mat.density_kg_m3).size();
    const DrumBedTransfer tr = transfer_drum_bed(s.drum_bed.grains, h, target);
    for (std::size_t i = 0; i < tr.centres_m.size(); ++i) ps.add(tr.centres_m[i], tr.radii_m[i], mat.density_kg_m3);
    auto& f = res.drum_fill;
    f.source_grains = s.drum_bed.grains.size();
    f.cells = tr.cells;
    f.blocks = tr.blocks;
    f.placements = tr.placements;
    f.dropped_at_walls = tr.dropped_at_walls;
    f.dropped_at_seams = tr.dropped_at_seams;
    f.dropped_above_target = tr.dropped_above_target;
    f.target = tr.target;
    f.block_edge_m = tr.block_edge_m;
  } else {
    ps = h.fill == "random" ? insert_random_particles(h, mat.density_kg_m3) : insert_hopper_particles(h, mat.density_kg_m3);
  }
  if (ps.size() == 0) throw std::invalid_argument("hopper: no particle fits the vessel (hopper.top_diameter_over_d too small)");

  particles::DemParams dem = dem_params(s.dem);
  const double removal_z = -h.removal_depth_over_d * v.d;
  const double side = v.R_top + 10.0 * v.d;
  dem.domain_lo_m = Eigen::Vector3d(-side, -side, removal_z - 20.0 * v.d);
  dem.domain_hi_m = Eigen::Vector3d(side, side, v.top_z + 20.0 * v.d);
  // Settling: cohesion off for the lattice and random insertions (fresh grains poured in); ON for the
  // drum bed, whose cohesive clusters and loose packing are what the transfer carries over (turning
  // cohesion off would let them collapse; docs/hopper.md).
  particles::Material fill_mat = mat;
  if (h.fill != "drum_bed") fill_mat.bond_number = 0.0;
  particles::Bed bed(std::move(walls), particles::DemEngine(fill_mat, dem, std::move(ps)));
  auto& eng = bed.engine();
  const double dt = dem.timestep_s;

  // Settle with the gate closed.
  const std::size_t chunk = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(0.005 / dt)));
  for (;;) {
    bed.run(chunk);
    const double ke = eng.kinetic_energy_J() / static_cast<double>(eng.particles().size());
    if (eng.time_s() >= 0.05 && ke < h.settle_ke_per_particle_J) break;
    if (eng.time_s() >= h.max_settle_time_s) {
      std::ostringstream os;
      os << "hopper: the fill did not settle within hopper.max_settle_time_s = " << h.max_settle_time_s
         << " s (KE per particle " << ke << " J)";
      throw std::runtime_error(os.str());
    }
  }
  res.settle_time_s = eng.time_s();
  eng.zero_velocities();
  eng.set_material(mat);
  res.initial_particles = eng.particles().size();
  res.initial_mass_kg = eng.total_mass_kg();
  {  // bulk densities (HopperRunResult): whole fill, and the interior away from walls and surface
    const auto& p = eng.particles();
    double zmax = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) zmax = std::max(zmax, p.z[i] + v.r);
    res.fill_height_m = zmax;
    const double zc = std::min(zmax, v.hc);
    double vol = 0.0;
    if (zc > 0.0) {
      const double Rz = v.R0 + zc / std::tan(deg2rad(h.wall_angle_deg));
      vol = kPi * zc / 3.0 * (v.R0 * v.R0 + v.R0 * Rz + Rz * Rz);
    }
    if (zmax > v.hc) vol += kPi * v.R_top * v.R_top * (zmax - v.hc);
    res.bulk_density_kg_m3 = res.initial_mass_kg / vol;
    const double z_lo = is_flat_bottom(h) ? 2.0 * v.d : 0.0, z_hi = zmax - 3.0 * v.d;
    auto interior = [&](double rho, double z) {
      return z > z_lo && z < z_hi && hopper_wall_distance_m(h, rho, z) > 2.0 * v.d;
    };
    double m_in = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (interior(std::hypot(p.x[i], p.y[i]), p.z[i])) m_in += p.mass[i];
    double vol_in = 0.0;  // midpoint quadrature of 2 pi rho over the region
    if (z_hi > z_lo) {
      const int n = 400;
      const double dr = v.R_top / n, dz = (z_hi - z_lo) / n;
      for (int iz = 0; iz < n; ++iz)
        for (int ir = 0; ir < n; ++ir) {
          const double rho = (ir + 0.5) * dr, z = z_lo + (iz + 0.5) * dz;
          if (interior(rho, z)) vol_in += 2.0 * kPi * rho * dr * dz;
        }
    }
    res.interior_bulk_density_kg_m3 = (vol_in > 0.0 && m_in > 0.0) ? m_in / vol_in : res.bulk_density_kg_m3;
  }
  res.beverloo_flat_rate_kg_s = beverloo_rate_kg_s(res.interior_bulk_density_kg_m3, 2.0 * v.R0, v.d);
  res.beverloo_rate_kg_s = res.beverloo_flat_rate_kg_s * rose_tanaka_factor(hopper_half_angle_from_vertical_deg(h));
  res.jenike = jenike_expectation(h, mat);

  // Open the gate: move it far below the domain.
  const double t_open = eng.time_s();
  {
    particles::RigidMotion away;
    away.translation_m = Eigen::Vector3d(0, 0, -1e3);
    bed.walls().set_motion(gate, away);
  }
  MapAccumulator map;
  map.dr = map.dz = v.d;
  map.nr = static_cast<int>(std::ceil(v.R_top / v.d));
  map.nz = static_cast<int>(std::ceil(v.top_z / v.d));
  map.sum.assign(static_cast<std::size_t>(map.nr * map.nz), 0.0);
  map.count.assign(map.sum.size(), 0.0);

  const double section_top = hopper_measurement_section_top_m(h);
  const double v_stag = h.stagnant_speed_fraction * std::sqrt(kG * 2.0 * v.R0);
  const std::size_t steps_per_sample = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(h.sample_interval_s / dt)));
  const std::size_t removal_every = std::max<std::size_t>(1, std::min<std::size_t>(steps_per_sample, static_cast<std::size_t>(std::lround(1e-3 / dt))));
  const double omega = 2.0 * kPi * h.vibration_frequency_Hz;
  const bool vib = h.vibration_amplitude_m > 0.0;
  double discharged = 0.0, last_discharge_t = 0.0;
  int vtk_index = 0;
  double next_vtk = 0.0;
  if (!vtk_dir.empty() && h.vtk_interval_s > 0.0) fs::create_directories(vtk_dir);
  res.samples.push_back({0.0, 0.0, kNaN, kNaN, 0.0, kNaN});
  std::uint64_t k = 0;
  for (;;) {
    const double t_new = eng.time_s() + dt - t_open;
    if (vib) {
      const double dz = h.vibration_amplitude_m * std::sin(omega * t_new);
      const double vz = h.vibration_amplitude_m * omega * std::cos(omega * t_new);
      for (std::uint32_t w : vessel_walls) {
        particles::RigidMotion m = (w == 0 || w == lid) ? particles::RigidMotion{} : bin_base;
        m.translation_m.z() += dz;
        m.velocity_m_s = Eigen::Vector3d(0, 0, vz);
        bed.walls().set_motion(w, m);
      }
    }
    bed.step();
    ++k;
    const double t = eng.time_s() - t_open;
    if (k % removal_every == 0) {
      const auto& p = eng.particles();
      std::vector<std::uint8_t> keep(p.size(), 1);
      bool any = false;
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (hopper_particle_discharged(h, p.x[i], p.y[i], p.z[i])) {
          keep[i] = 0;
          discharged += p.mass[i];
          any = true;
          if (!(p.z[i] < removal_z)) ++res.discharged_sideways;
        }
      }
      if (any) {
        eng.remove_particles(keep);
        last_discharge_t = t;
      }
    }
    if (k % steps_per_sample == 0) {
      const auto& p = eng.particles();
      FlowSample fs_{t, discharged, 0.0, 0.0, 0.0, 0.0};
      double ws = 0, cs = 0;
      int wn = 0, cn = 0, inside = 0, stag = 0, sec_in = 0, sec_stag = 0;
      const bool flowing = res.samples.back().discharged_mass_kg < discharged;
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.z[i] <= 0.0) continue;
        const double rho = std::hypot(p.x[i], p.y[i]);
        const double speed = std::sqrt(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
        ++inside;
        if (speed < v_stag) ++stag;
        const double wd = hopper_wall_distance_m(h, rho, p.z[i]);
        const double Rz = p.z[i] >= v.hc ? v.R_top : v.R0 + p.z[i] / std::tan(deg2rad(h.wall_angle_deg));
        // Wall and core speeds are compared in the converging section (where funnel-flow stagnant
        // zones form; for a flat bottom the corner region, hopper_measurement_section_top_m); a
        // bin above it only feeds it.
        if (p.z[i] < section_top) {
          ++sec_in;
          if (speed < v_stag) ++sec_stag;
          if (wd < v.d) { ws += speed; ++wn; }
          if (rho < 0.3 * Rz) { cs += speed; ++cn; }
        }
        if (flowing) {
          const int ir = std::min(map.nr - 1, static_cast<int>(rho / map.dr));
          const int iz = std::min(map.nz - 1, static_cast<int>(p.z[i] / map.dz));
          map.sum[static_cast<std::size_t>(iz * map.nr + ir)] += speed;
          map.count[static_cast<std::size_t>(iz * map.nr + ir)] += 1.0;
        }
      }
      fs_.wall_mean_speed_m_s = wn ? ws / wn : kNaN;
      fs_.core_mean_speed_m_s = cn ? cs / cn : kNaN;
      fs_.stagnant_fraction = inside ? static_cast<double>(stag) / inside : 0.0;
      fs_.section_stagnant_fraction = sec_in ? static_cast<double>(sec_stag) / sec_in : kNaN;
      res.samples.push_back(fs_);
      const bool empty = (res.initial_mass_kg - discharged) < h.empty_fraction * res.initial_mass_kg;
      if (!quiet && res.samples.size() % 20 == 0)
        std::cerr << "\rhopper: t = " << t << " s, discharged " << 100.0 * discharged / res.initial_mass_kg << " %   " << std::flush;
      // Run a little past "empty" so the last stragglers are counted, but stop on a stall.
      if (empty && p.size() == 0) break;
      if (empty && t - last_discharge_t >= h.arch_window_s) break;
      if (t >= h.discharge_time_s) break;
      if (t - last_discharge_t >= h.stall_stop_s) break;
    }
    if (!vtk_dir.empty() && h.vtk_interval_s > 0.0 && t >= next_vtk) {
      write_vtk_snapshot(vtk_dir, vtk_index++, bed, t);
      next_vtk += h.vtk_interval_s;
    }
  }
  if (!quiet) std::cerr << "\n";
  ClassificationRule rule;
  rule.initial_mass_kg = res.initial_mass_kg;
  rule.arch_window_s = h.arch_window_s;
  rule.empty_fraction = h.empty_fraction;
  rule.mass_flow_velocity_ratio = h.mass_flow_velocity_ratio;
  rule.mass_flow_max_stagnant_fraction = h.mass_flow_max_stagnant_fraction;
  res.stats = classify_hopper_flow(res.samples, rule);
  res.map_nr = map.nr;
  res.map_nz = map.nz;
  res.map_dr_m = map.dr;
  res.map_dz_m = map.dz;
  res.map_mean_speed.resize(map.sum.size());
  for (std::size_t i = 0; i < map.sum.size(); ++i) res.map_mean_speed[i] = map.count[i] > 0 ? map.sum[i] / map.count[i] : kNaN;
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_t0).count();
  return res;
}

// ---- Output ------------------------------------------------------------------------------------
namespace {

json num_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json summary_json(const HopperScenario& s, const HopperRunResult& r) {
  const HopperSpec& h = s.hopper;
  json j;
  j["scenario"] = s.file.string();
  j["geometry"] = {{"vessel", h.vessel},
                   {"wall_angle_from_horizontal_deg", is_flat_bottom(h) ? 0.0 : h.wall_angle_deg},
                   {"half_angle_from_vertical_deg", hopper_half_angle_from_vertical_deg(h)},
                   {"particle_diameter_m", h.particle_diameter_m},
                   {"orifice_over_d", h.orifice_over_d},
                   {"orifice_diameter_m", h.orifice_over_d * h.particle_diameter_m},
                   {"top_diameter_m", h.top_diameter_over_d * h.particle_diameter_m},
                   {"cone_height_m", hopper_cone_height_m(h)},
                   {"bin_height_m", h.bin_height_over_d * h.particle_diameter_m},
                   {"vibration_amplitude_m", h.vibration_amplitude_m},
                   {"vibration_frequency_Hz", h.vibration_frequency_Hz}};
  j["material"] = {{"name", s.material.name}, {"bond_number", s.material.dem.bond_number},
                   {"mu_s_pw", s.material.dem.mu_s_pw}, {"mu_d_pw", s.material.dem.mu_d_pw},
                   {"density_kg_m3", s.material.dem.density_kg_m3}};
  const auto& st = r.stats;
  j["regime"] = regime_code(st.regime);
  j["regime_name"] = regime_name(st.regime);
  j["particles"] = r.initial_particles;
  j["initial_mass_kg"] = r.initial_mass_kg;
  j["bulk_density_kg_m3"] = r.bulk_density_kg_m3;
  j["interior_bulk_density_kg_m3"] = r.interior_bulk_density_kg_m3;
  j["fill_height_m"] = r.fill_height_m;
  j["fill"] = h.fill;
  if (h.fill == "drum_bed") {
    const auto& f = r.drum_fill;
    j["drum_bed_fill"] = {{"file", s.drum_bed.file.string()},
                          {"drum_material", s.drum_bed.material()},
                          {"source_grains", f.source_grains},
                          {"cells", f.cells},
                          {"blocks", f.blocks},
                          {"block_edge_m", f.block_edge_m},
                          {"placements", f.placements},
                          {"dropped_at_walls", f.dropped_at_walls},
                          {"dropped_at_seams", f.dropped_at_seams},
                          {"dropped_above_target", f.dropped_above_target},
                          {"target_particles", f.target},
                          {"reached_target", r.initial_particles >= f.target},
                          {"settled_with_cohesion", true}};
  }
  j["discharged_fraction"] = st.discharged_fraction;
  j["discharged_sideways_particles"] = r.discharged_sideways;
  j["steady_rate_kg_s"] = st.steady_rate_kg_s;
  j["beverloo_rose_tanaka_rate_kg_s"] = r.beverloo_rate_kg_s;
  j["beverloo_flat_bottom_rate_kg_s"] = r.beverloo_flat_rate_kg_s;
  j["beverloo_density"] = "interior_bulk_density_kg_m3";
  j["rate_over_beverloo_rose_tanaka"] = r.beverloo_rate_kg_s > 0.0 ? json(st.steady_rate_kg_s / r.beverloo_rate_kg_s) : json(nullptr);
  j["jenike"] = {{"effective_friction_angle_deg", r.jenike.effective_friction_angle_deg},
                 {"wall_friction_angle_deg", r.jenike.wall_friction_angle_deg},
                 {"mass_flow_half_angle_deg", r.jenike.mass_flow_half_angle_deg},
                 {"half_angle_from_vertical_deg", r.jenike.half_angle_from_vertical_deg},
                 {"expected", r.jenike.mass_flow ? "MF" : "FF"}};
  j["stoppages"] = st.stoppages;
  j["restarts"] = st.restarts;
  j["arched_at_end"] = st.arched_at_end;
  j["first_discharge_time_s"] = st.first_discharge_time_s;
  j["wall_to_core_speed_ratio"] = num_or_null(st.wall_to_core_speed_ratio);
  j["stagnant_fraction"] = num_or_null(st.stagnant_fraction);
  j["section_stagnant_fraction"] = num_or_null(st.section_stagnant_fraction);
  j["settle_time_s"] = r.settle_time_s;
  j["discharge_end_time_s"] = r.samples.empty() ? 0.0 : r.samples.back().time_s;
  j["wall_time_s"] = r.wall_time_s;
  return j;
}

void write_outputs(const HopperScenario& s, const HopperRunResult& r, const fs::path& folder, bool quiet) {
  {
    std::ofstream out(folder / "discharge.csv");
    out << "time_s,discharged_mass_kg,flow_rate_kg_s,wall_mean_speed_m_s,core_mean_speed_m_s,stagnant_fraction,"
           "section_stagnant_fraction\n";
    out.precision(9);
    for (std::size_t i = 0; i < r.samples.size(); ++i) {
      const auto& a = r.samples[i];
      double rate = 0.0;
      if (i > 0) rate = (a.discharged_mass_kg - r.samples[i - 1].discharged_mass_kg) / (a.time_s - r.samples[i - 1].time_s);
      out << a.time_s << ',' << a.discharged_mass_kg << ',' << rate << ',' << a.wall_mean_speed_m_s << ','
          << a.core_mean_speed_m_s << ',' << a.stagnant_fraction << ',' << a.section_stagnant_fraction << '\n';
    }
  }
  {
    std::ofstream out(folder / "summary.json");
    out << summary_json(s, r).dump(2) << '\n';
  }
  PlotSpec p;
  p.title = "Hopper discharge: " + s.material.name + " (" + regime_name(r.stats.regime) + ")";
  p.x_label = "time since gate opened [s]";
  p.y_label = "discharged mass [kg]";
  PlotSeries ser;
  ser.title = "discharged mass";
  for (const auto& a : r.samples) { ser.x.push_back(a.time_s); ser.y.push_back(a.discharged_mass_kg); }
  p.series.push_back(ser);
  std::string w = write_plot(folder, "discharge", p);
  if (!w.empty() && !quiet) std::cerr << "warning: " << w << "\n";
  HeatmapSpec hm;
  hm.title = "mean speed while flowing [m/s]";
  hm.x_label = "r [m]";
  hm.y_label = "z [m]";
  hm.value_label = "mean |v| [m/s]";
  hm.log_x = hm.log_y = false;
  hm.annotate = false;
  for (int iz = 0; iz < r.map_nz; ++iz)
    for (int ir = 0; ir < r.map_nr; ++ir) {
      const double val = r.map_mean_speed[static_cast<std::size_t>(iz * r.map_nr + ir)];
      if (!std::isfinite(val)) continue;
      hm.cells.push_back({ir * r.map_dr_m, (ir + 1) * r.map_dr_m, iz * r.map_dz_m, (iz + 1) * r.map_dz_m, val, ""});
    }
  if (!hm.cells.empty()) {
    w = write_heatmap(folder, "velocity_map", hm);
    if (!w.empty() && !quiet) std::cerr << "warning: " << w << "\n";
  }
}

}  // namespace

int run_hopper(const fs::path& scenario_file, const fs::path& out_dir, bool quiet) {
  HopperScenario s;
  try {
    s = load_hopper_scenario(scenario_file);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  try {
    ResultsDir out(out_dir);
    const HopperRunResult r = simulate_hopper(s, s.hopper.vtk_interval_s > 0 ? out.path("vtk") : fs::path{}, quiet);
    write_outputs(s, r, out.staging_dir(), quiet);
    out.commit();
    if (!quiet)
      std::cerr << "hopper: " << regime_name(r.stats.regime) << ", steady rate " << r.stats.steady_rate_kg_s
                << " kg/s (Beverloo/Rose-Tanaka " << r.beverloo_rate_kg_s << " kg/s)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

int run_hopper_matrix(const std::vector<std::string>& materials, const std::vector<double>& angles_deg,
                      const std::vector<double>& orifices_in, const fs::path& base_scenario, const fs::path& out_dir,
                      bool quiet, int seeds) {
  HopperScenario base;
  std::vector<MaterialSpec> mats;
  try {
    if (seeds < 1 || seeds > kMaxHopperMatrixSeeds) {
      std::ostringstream os;
      os << "hopper-matrix: seeds = " << seeds << " is outside the allowed range [1, " << kMaxHopperMatrixSeeds << "]";
      throw std::invalid_argument(os.str());
    }
    base = load_hopper_scenario(base_scenario);
    if (base.hopper.seed > std::numeric_limits<std::int64_t>::max() - (seeds - 1)) {
      std::ostringstream os;
      os << base_scenario.string() << ": hopper.seed = " << base.hopper.seed << " + " << seeds - 1
         << " (the last seed of --seeds " << seeds << ") overflows a 64-bit integer";
      throw std::invalid_argument(os.str());
    }
    if (materials.empty() || angles_deg.empty() || orifices_in.empty())
      throw std::invalid_argument("hopper-matrix: materials, angles and orifices must not be empty");
    for (const auto& m : materials) {
      mats.push_back(load_material_preset(m));
      if (base.hopper.fill == "drum_bed") check_drum_bed_material(base.drum_bed, mats.back(), base.hopper);
    }
    for (double a : angles_deg) { HopperSpec h = base.hopper; h.wall_angle_deg = a; validate(h); }
    for (double o : orifices_in) {
      HopperSpec h = base.hopper;
      h.orifice_over_d = o * h.particle_diameters_per_inch;
      validate(h);
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  // Job j = cell * seeds + k runs cell (m, a, o) with hopper.seed = base seed + k; with one seed the
  // job (and run_<j> folder) numbering is the single-seed matrix's.
  struct Job { std::size_t m, a, o; int k; HopperRunResult r; std::string error; };
  std::vector<Job> jobs;
  for (std::size_t m = 0; m < mats.size(); ++m)
    for (std::size_t a = 0; a < angles_deg.size(); ++a)
      for (std::size_t o = 0; o < orifices_in.size(); ++o)
        for (int k = 0; k < seeds; ++k) jobs.push_back({m, a, o, k, {}, {}});
  const std::size_t n_seeds = static_cast<std::size_t>(seeds);
  auto seed_of = [&](const Job& job) { return base.hopper.seed + job.k; };
  try {
    ResultsDir out(out_dir);
    std::atomic<std::size_t> next{0};
    std::mutex io;
    auto worker = [&] {
      for (std::size_t j; (j = next.fetch_add(1)) < jobs.size();) {
        Job& job = jobs[j];
        HopperScenario s = base;
        s.material = mats[job.m];
        s.hopper.wall_angle_deg = angles_deg[job.a];
        s.hopper.orifice_over_d = orifices_in[job.o] * s.hopper.particle_diameters_per_inch;
        s.hopper.seed = seed_of(job);
        s.dem.threads = 1;
        try {
          job.r = simulate_hopper(s, {}, true);
          const fs::path run_dir = out.staging_dir() / ("run_" + std::to_string(j));
          fs::create_directories(run_dir);
          write_outputs(s, job.r, run_dir, true);
        } catch (const std::exception& e) {
          job.error = e.what();
        }
        if (!quiet) {
          std::lock_guard<std::mutex> lock(io);
          std::cerr << "hopper-matrix: " << mats[job.m].name << " " << angles_deg[job.a] << " deg " << orifices_in[job.o]
                    << " in";
          if (seeds > 1) std::cerr << " seed " << seed_of(job);
          std::cerr << ": " << (job.error.empty() ? regime_code(job.r.stats.regime) : "error: " + job.error) << "\n";
        }
      }
    };
    std::thread t1(worker), t2(worker);
    t1.join();
    t2.join();
    // The flow index is the paper's MEASURED GDR index (Faqih et al. 2006, Table 3) carried by the
    // preset (MaterialSpec::paper_flow_index, -1 = not measured: empty cell), not a simulated one.
    auto flow_index_text = [&](std::size_t m) {
      return mats[m].paper_flow_index >= 0.0 ? format_number(mats[m].paper_flow_index) : std::string();
    };
    std::ofstream csv(out.path("regimes.csv"));
    csv << "run,seed,material,paper_flow_index,wall_angle_deg,orifice_in,orifice_over_d,regime,steady_rate_kg_s,discharged_fraction,wall_to_core_speed_ratio,stagnant_fraction,section_stagnant_fraction,error\n";
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      const Job& b = jobs[j];
      csv << j << ',' << seed_of(b) << ',' << mats[b.m].name << ',' << flow_index_text(b.m) << ',' << angles_deg[b.a] << ','
          << orifices_in[b.o] << ',' << orifices_in[b.o] * base.hopper.particle_diameters_per_inch << ','
          << (b.error.empty() ? regime_code(b.r.stats.regime) : "ERR") << ',' << b.r.stats.steady_rate_kg_s << ','
          << b.r.stats.discharged_fraction << ',' << b.r.stats.wall_to_core_speed_ratio << ',' << b.r.stats.stagnant_fraction
          << ',' << b.r.stats.section_stagnant_fraction << ",\"" << b.error << "\"\n";
    }
    // Per cell: the seeds aggregated (scenarios/hopper/hopper_cells.h), cell = (m * n_angles + a) * n_orifices + o.
    std::vector<HopperCellSummary> cells;
    for (std::size_t c = 0; c * n_seeds < jobs.size(); ++c) {
      std::vector<HopperSeedRun> runs;
      for (std::size_t k = 0; k < n_seeds; ++k) {
        const Job& b = jobs[c * n_seeds + k];
        runs.push_back({b.error.empty(), b.r.stats.regime, b.r.stats.discharged_fraction, b.r.stats.steady_rate_kg_s});
      }
      cells.push_back(summarize_hopper_cell(runs));
    }
    std::ofstream ccsv(out.path("cells.csv"));
    ccsv << "material,paper_flow_index,wall_angle_deg,orifice_in,orifice_over_d,seeds,first_seed,majority_regime,tie,"
            "label,MF,FF,IF,NF,ERR,flowed_fraction,discharged_fraction_mean,discharged_fraction_sd,"
            "steady_rate_mean_kg_s,steady_rate_sd_kg_s\n";
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const Job& b = jobs[c * n_seeds];
      const HopperCellSummary& x = cells[c];
      ccsv << mats[b.m].name << ',' << flow_index_text(b.m) << ',' << angles_deg[b.a] << ',' << orifices_in[b.o] << ','
           << orifices_in[b.o] * base.hopper.particle_diameters_per_inch << ',' << seeds << ',' << base.hopper.seed << ','
           << (x.majority ? regime_code(*x.majority) : "ERR") << ',' << (x.tie ? 1 : 0) << ",\"" << hopper_cell_label(x)
           << "\"," << x.counts[0] << ',' << x.counts[1] << ',' << x.counts[2] << ',' << x.counts[3] << ',' << x.errors
           << ',' << x.flowed_fraction << ',' << x.discharged_fraction_mean << ',' << x.discharged_fraction_sd << ','
           << x.steady_rate_mean_kg_s << ',' << x.steady_rate_sd_kg_s << '\n';
    }
    std::ofstream md(out.path("regimes.md"));
    md << "# Hopper regimes (MF mass flow, FF funnel flow, IF intermittent, NF no flow)\n\n"
          "DEM regimes of `vgdr hopper-matrix` (columns: cone wall angle from the horizontal / orifice; "
          "D/d = orifice_in x " << format_number(base.hopper.particle_diameters_per_inch) << "). The flow index is the "
          "paper's measured GDR flow index (Faqih et al. 2006, Table 3; RSD %, from the material preset's "
          "paper_flow_index), not a simulated one; blank: not measured in the paper.";
    if (seeds > 1)
      md << " Each cell ran " << seeds << " seeds (hopper.seed = " << base.hopper.seed << " .. "
         << base.hopper.seed + seeds - 1 << "): the majority regime with its count, the other regimes seen in "
            "brackets; a tie goes to the less-flowing regime (NF > IF > FF > MF). Per-seed rows: regimes.csv; per "
            "cell: cells.csv.";
    md << "\n\n| material | flow index (paper) |";
    auto header = [&] {
      for (double a : angles_deg)
        for (double o : orifices_in) md << ' ' << a << " deg / " << o << " in |";
      md << "\n|---|---|";
      for (std::size_t i = 0; i < angles_deg.size() * orifices_in.size(); ++i) md << "---|";
      md << '\n';
    };
    header();
    HeatmapSpec hm;
    hm.title = "hopper regime";
    if (seeds > 1) hm.title.append(", majority of ").append(std::to_string(seeds)).append(" seeds");
    hm.title.append(" (0 MF, 1 FF, 2 IF, 3 NF)");
    hm.x_label = "cone wall angle from the horizontal [deg] / orifice [in.]";
    hm.y_label = "material";
    hm.x_tic_rotate_deg = 45.0;
    hm.value_label = "regime";
    hm.log_x = hm.log_y = false;
    hm.value_range = std::make_pair(0.0, 3.0);
    for (std::size_t a = 0; a < angles_deg.size(); ++a)
      for (std::size_t o = 0; o < orifices_in.size(); ++o) {
        hm.x_tics.push_back(double(a * orifices_in.size() + o) + 0.5);
        std::string label = format_number(angles_deg[a]);
        label.append("/").append(format_number(orifices_in[o]));
        hm.x_tic_labels.push_back(label);
      }
    for (std::size_t m = 0; m < mats.size(); ++m) {
      hm.y_tics.push_back(double(m) + 0.5);
      hm.y_tic_labels.push_back(mats[m].name);
    }
    const std::size_t n_cols = angles_deg.size() * orifices_in.size();
    // Wide enough for each cell's text ("NF 3/3, flow 0/3" needs ~110 px at 9 pt).
    const std::size_t px_per_col = seeds > 1 ? 110 : 60;
    hm.width_px = std::max(hm.width_px, static_cast<int>(300 + px_per_col * n_cols));
    for (std::size_t m = 0; m < mats.size(); ++m) {
      md << "| " << mats[m].name << " | " << flow_index_text(m) << " |";
      for (std::size_t col = 0; col < n_cols; ++col) {
        const HopperCellSummary& x = cells[m * n_cols + col];
        md << ' ' << hopper_cell_label(x) << " |";
        // Figure: colour = majority regime; text = its code, with several seeds the majority count
        // and the fraction of seeds that flowed (not NF).
        std::string text = x.majority ? regime_code(*x.majority) : "ERR";
        if (seeds > 1 && x.majority) {
          std::ostringstream t;
          t << ' ' << x.counts[static_cast<std::size_t>(*x.majority)] << '/' << seeds << ", flow "
            << (x.runs - x.errors - x.counts[static_cast<std::size_t>(HopperRegime::no_flow)]) << '/' << seeds;
          text += t.str();
        }
        hm.cells.push_back({double(col), double(col + 1), double(m), double(m + 1),
                            x.majority ? double(static_cast<int>(*x.majority)) : kNaN, text});
      }
      md << '\n';
    }
    if (seeds > 1) {
      md << "\n## Discharged fraction and steady rate over the seeds (mean ± sample SD)\n\n"
            "Each cell: discharged fraction; steady mass flow rate in g/s (least-squares slope between 20 % and 80 % "
            "of the discharged mass; 0 for a run that discharged nothing).\n\n| material | flow index (paper) |";
      header();
      auto pm = [](double mean, double sd, double scale, int digits) {
        std::ostringstream t;
        t.setf(std::ios::fixed);
        t.precision(digits);
        t << mean * scale;
        if (std::isfinite(sd)) t << " ± " << sd * scale;
        return t.str();
      };
      for (std::size_t m = 0; m < mats.size(); ++m) {
        md << "| " << mats[m].name << " | " << flow_index_text(m) << " |";
        for (std::size_t col = 0; col < n_cols; ++col) {
          const HopperCellSummary& x = cells[m * n_cols + col];
          if (x.runs == x.errors) {
            md << " ERR |";
            continue;
          }
          md << ' ' << pm(x.discharged_fraction_mean, x.discharged_fraction_sd, 1.0, 2) << "; "
             << pm(x.steady_rate_mean_kg_s, x.steady_rate_sd_kg_s, 1e3, 1) << " g/s |";
        }
        md << '\n';
      }
    }
    csv.close();
    ccsv.close();
    md.close();
    const std::string w = write_heatmap(out.staging_dir(), "regimes", hm);
    if (!w.empty() && !quiet) std::cerr << "warning: " << w << "\n";
    out.commit();
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  for (const Job& b : jobs)
    if (!b.error.empty()) return 1;
  return 0;
}

}  // namespace vgdr::scenarios
