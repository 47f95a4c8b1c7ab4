#include "scenarios/schema/scenario.h"

#include <algorithm>
#include <cctype>
#include <numbers>
#include <sstream>

#include "coupling/exchange.h"
#include "particles/timestep.h"
#include "scenarios/schema/hopper_schema.h"
#include "scenarios/schema/rig_schema.h"

namespace vgdr::scenarios {
namespace {

void bind_run(TableReader t, RunSection& r) {
  t.choice("kind", r.kind, {"gdr", "empty_cylinder"},
           "gdr: cohesive DEM bed coupled to the rig; empty_cylinder: the rig alone, no powder");
  t.text("name", r.name, "free text recorded in the summary");
  t.integer("seed", r.seed, 0, std::numeric_limits<std::int64_t>::max(),
            "seed of every random source (same seed, same result)");
  t.number("speed_rpm", r.speed_rpm, Range::open_closed(0.0, 60.0), "rpm", "drum speed set point");
  t.number("conditioning_revolutions", r.conditioning_revolutions, Range::non_negative_up_to(kMaxRevolutions), "rev",
           "drum revolutions run before recording starts (the paper waits 5 min)");
  t.number("record_duration_s", r.record_duration_s, Range::positive_up_to(kMaxSimulatedDuration_s), "s", "recorded length (paper: 100 s)");
  t.optional_number("counterweight_preload_fraction", r.counterweight_preload_fraction, Range::open(0.0, 1.0), "",
                    "gdr: choose the counterweight mass after filling so the static preload is this fraction "
                    "of the load-cell range (empty_cylinder: the same for the empty drum)");
  t.finish();
}

void bind_analysis(TableReader t, AnalysisSection& a) {
  t.number("band_lo_hz", a.band_lo_hz, Range::positive_up_to(kMaxRate_hz), "Hz", "low edge of the pass band (paper: 0.1 Hz)");
  t.number("band_hi_hz", a.band_hi_hz, Range::positive_up_to(kMaxRate_hz), "Hz", "high edge of the pass band (paper: 5 Hz)");
  t.choice("filter", a.filter, {"brick-wall", "butterworth"},
           "brick-wall: zero FFT bins outside the band (paper); butterworth: zero-phase IIR");
  t.integer("butterworth_order", a.butterworth_order, 1, 20, "Butterworth prototype order");
  t.choice("spectrum", a.spectrum, {"periodogram", "welch"}, "power spectrum estimate");
  t.optional_number("density_kg_m3", a.density_kg_m3, Range::positive(), "kg/m^3",
                    "bulk density: analyse weight/(density g) as a volume signal, as the paper");
  t.integer("n_peaks", a.n_peaks, 1, kMaxPeaks, "spectral peaks listed in the summary");
  t.finish();
}

void bind_output(TableReader t, OutputSection& o) {
  t.number("vtk_interval_s", o.vtk_interval_s, Range::non_negative_up_to(kMaxSimulatedDuration_s), "s",
           "simulated time between VTK snapshots of particles and walls (0 = none)");
  t.number("checkpoint_interval_s", o.checkpoint_interval_s, Range::non_negative_up_to(kMaxSimulatedDuration_s), "s",
           "simulated time between checkpoints (0 = none)");
  t.integer("plot_max_points", o.plot_max_points, 100, 10'000'000, "points per time-series plot (min/max decimated)");
  t.finish();
}

// Binds every section; `root` is a reader of the whole file or a documenting reader.
void bind_all(TableReader& root, Scenario& s) {
  bind_run(root.table("run"), s.run);
  bind_analysis(root.table("analysis"), s.analysis);
  bind_rig(root.table("rig"), s.rig);
  bind_output(root.table("output"), s.output);
  bind_material(root.table("material"), s.material);
  bind_drum(root.table("drum"), s.drum);
  bind_bed(root.table("bed"), s.bed);
  bind_dem(root.table("dem"), s.dem);
  s.rig.gravity_m_s2 = s.dem.gravity_m_s2;  // one g for the scenario: the rig takes dem.gravity_m_s2
  bind_coupling(root.table("coupling"), s.coupling);
  root.finish();
}

// "file:line" of a dotted key, or the value's own origin when it was merged in from a preset file
// ("preset.toml:line") or set on the command line ("--set key=value", no line).
std::string locate(const toml::value& root, const std::string& file, const std::string& dotted_key) {
  const std::string where = locate_key(root, file, dotted_key);
  const toml::value* cur = find_dotted(root, dotted_key);
  if (!cur) return where;
  const std::string origin = cur->location().file_name();
  if (origin.rfind("--set ", 0) == 0) return origin;
  if (origin.empty() || origin == "unknown file" || origin == file) return where;
  return origin + ":" + std::to_string(cur->location().line());
}

// Maps a module's validation message (which names a field like "load_cell.stiffness_N_m") back to
// the file and line of that key under `section`.
[[noreturn]] void rethrow_located(const std::invalid_argument& e, const toml::value& root, const std::string& file,
                                  const std::string& section) {
  const std::string msg = e.what();
  // The first word that looks like a field name ("load_cell.stiffness_N_m", "timestep_s").
  std::string field;
  std::string word;
  for (std::size_t i = 0; i <= msg.size() && field.empty(); ++i) {
    const char c = i < msg.size() ? msg[i] : ' ';
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.') {
      word += c;
      continue;
    }
    while (!word.empty() && word.back() == '.') word.pop_back();
    if (!word.empty() && std::islower(static_cast<unsigned char>(word[0])) &&
        word.find_first_of("._") != std::string::npos) {
      field = word;
    }
    word.clear();
  }
  if (!field.empty()) {
    // Field names may or may not repeat the section ("material.restitution" under [material]).
    std::string where = locate(root, file, section + "." + field);
    if (where == file) where = locate(root, file, field);
    if (where == file) where = locate(root, file, section);
    throw ScenarioError(where + ": [" + section + "] " + msg);
  }
  throw ScenarioError(file + ": [" + section + "] " + msg);
}

void validate_analysis(const AnalysisSection& a, const toml::value& root, const std::string& file) {
  if (!(a.band_hi_hz > a.band_lo_hz)) {
    throw ScenarioError(locate(root, file, "analysis.band_hi_hz") + ": key 'analysis.band_hi_hz': value " +
                        format_number(a.band_hi_hz) + " must be greater than analysis.band_lo_hz = " +
                        format_number(a.band_lo_hz));
  }
}
// The DEM sections, checked by the particles module and the coupling (mapped back to key lines).
void validate_bed_sections(const Scenario& s, const toml::value& root, const std::string& file) {
  try {
    particles::validate(s.material.dem);
  } catch (const std::invalid_argument& e) {
    rethrow_located(e, root, file, "material");
  }
  try {
    particles::validate(bed_preparation_params(s.bed, s.drum, static_cast<std::uint64_t>(s.run.seed)));
  } catch (const std::invalid_argument& e) {
    rethrow_located(e, root, file, "bed");
  }
  if (const double n = particles::particle_count_estimate(
          bed_preparation_params(s.bed, s.drum, static_cast<std::uint64_t>(s.run.seed)));
      !(n <= static_cast<double>(kMaxParticles))) {
    throw ScenarioError(locate(root, file, "bed.diameter_m") + ": [bed] the fill needs about " + format_number(n, 3) +
                        " particles (bed.fill_fraction x bed.packing_fraction x drum volume / particle volume), "
                        "more than the most a bed may hold, " + format_number(static_cast<double>(kMaxParticles)) +
                        ": use larger particles, a smaller drum or a lower fill");
  }
  try {
    particles::validate(dem_params(s.dem));
  } catch (const std::invalid_argument& e) {
    rethrow_located(e, root, file, "dem");
  }
  {  // The time step against the critical step of the lightest particle (the engine checks it again).
    const auto prep = bed_preparation_params(s.bed, s.drum, 1);
    const double d_min = particles::min_diameter(prep.sizes);
    const double m_min = s.material.dem.density_kg_m3 * std::numbers::pi / 6.0 * d_min * d_min * d_min;
    const double K2 = particles::unloading_stiffness(s.material.dem.K1_N_m, s.material.dem.restitution);
    const double safe = s.dem.timestep_safety_fraction * particles::critical_timestep(s.material.dem.K1_N_m, K2, m_min);
    if (s.dem.timestep_s > safe && !s.dem.allow_unsafe_timestep) {
      throw ScenarioError(locate(root, file, "dem.timestep_s") + ": key 'dem.timestep_s': value " +
                          format_number(s.dem.timestep_s) + " s exceeds the safe step " + format_number(safe) +
                          " s (timestep_safety_fraction x critical step for the lightest particle, " +
                          format_number(m_min) + " kg, K1 = " + format_number(s.material.dem.K1_N_m) +
                          " N/m); lower it or set dem.allow_unsafe_timestep = true");
    }
  }
  try {
    coupling::validate(s.coupling, s.dem.timestep_s, s.rig.adc.sample_rate_hz);
  } catch (const std::invalid_argument& e) {
    rethrow_located(e, root, file, "coupling");
  }
  try {
    coupling::match_bed_to_rig(0.5 * s.drum.diameter_m, s.drum.length_m, s.drum.periodic, s.rig);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(locate(root, file, "drum") + ": [drum] vs [rig.drum]: " + e.what());
  }
}
}  // namespace

dsp::AnalysisOptions analysis_options(const AnalysisSection& a) {
  dsp::AnalysisOptions o;
  o.band_lo_hz = a.band_lo_hz;
  o.band_hi_hz = a.band_hi_hz;
  o.filter = a.filter == "butterworth" ? dsp::FilterKind::butterworth : dsp::FilterKind::brickwall;
  o.butterworth.order = a.butterworth_order;
  o.spectrum_method = a.spectrum == "welch" ? dsp::SpectrumMethod::welch : dsp::SpectrumMethod::periodogram;
  o.density_kg_m3 = a.density_kg_m3;
  o.n_peaks = static_cast<std::size_t>(a.n_peaks);
  return o;
}

Scenario default_scenario() {
  Scenario s;
  s.file = "(built-in defaults)";
  return s;
}

std::filesystem::path default_scenario_file() {
  return std::filesystem::path(VGDR_SOURCE_DIR) / "scenarios" / "default.toml";
}

Scenario read_scenario(const std::filesystem::path& path) { return read_scenario(path, {}); }

namespace {
bool is_bare_key_part(const std::string& part) {
  if (part.empty()) return false;
  for (char c : part) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}

std::vector<std::string> split_dotted(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

// Keys of which exactly one may be set: a --set of one removes the other from the file's tree.
constexpr std::pair<const char*, const char*> kExclusiveKeys[] = {
    {"rig.load_cell.stiffness_N_m", "rig.load_cell.target_mode_frequency_hz"},
};

void erase_dotted(toml::value& root, const std::vector<std::string>& parts) {
  toml::value* cur = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!cur->is_table() || !cur->as_table().count(parts[i])) return;
    cur = &cur->as_table().at(parts[i]);
  }
  if (cur->is_table()) cur->as_table().erase(parts.back());
}

// The --set items whose key is in [material] ("material.KEY=VALUE", spaces allowed around the key).
std::vector<std::string> material_set_items(const std::vector<std::string>& items) {
  std::vector<std::string> out;
  for (const std::string& item : items) {
    const auto start = item.find_first_not_of(" \t");
    if (start != std::string::npos && item.compare(start, 9, "material.") == 0) out.push_back(item);
  }
  return out;
}

// The name under which a --set value is located ("--set key=value").
std::string set_origin(const std::string& item) { return "--set " + item; }

Scenario read_scenario_tree(const std::filesystem::path& path, const std::vector<std::string>* set_overrides);
}  // namespace

void apply_set_overrides(toml::value& root, const std::vector<std::string>& sets) {
  std::vector<std::string> keys;
  for (const std::string& item : sets) {
    const std::string flag = set_origin(item);
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      throw ScenarioError(flag + ": expected section.key=value, e.g. --set rig.load_cell.stiffness_N_m=2.5e5");
    }
    std::string key = item.substr(0, eq);
    while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
    while (!key.empty() && std::isspace(static_cast<unsigned char>(key.front()))) key.erase(key.begin());
    if (item.find_first_of("\n\r") != std::string::npos) {
      throw ScenarioError(flag + ": one key=value per --set (no line breaks)");
    }
    const std::vector<std::string> parts = split_dotted(key);
    for (const auto& part : parts) {
      if (!is_bare_key_part(part)) {
        throw ScenarioError(flag + ": '" + key + "' is not a dotted scenario key (letters, digits, _ and - between "
                            "dots; see docs/scenario-reference.md)");
      }
    }
    if (parts.back() == "preset") {
      throw ScenarioError(flag + ": presets cannot be changed with --set (they are expanded first); use --material "
                          "NAME or edit the scenario file");
    }
    // Parse "key = value" as a TOML document: the value and the tables on its path carry the flag
    // as their file name.
    toml::value doc;
    try {
      doc = parse_toml_text(key + " = " + item.substr(eq + 1) + "\n", flag);
    } catch (const std::exception& e) {
      throw ScenarioError(flag + ": '" + item.substr(eq + 1) + "' is not a TOML value (numbers 2.5e5, booleans "
                          "true, strings in quotes \"butterworth\", lists [1, 2]):\n" + e.what());
    }
    toml::value* cur = &root;
    const toml::value* src = &doc;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const toml::value& next = src->as_table().at(parts[i]);
      auto& table = cur->as_table();
      const bool last = i + 1 == parts.size();
      if (!last && table.count(parts[i]) && table.at(parts[i]).is_table()) {
        cur = &table.at(parts[i]);
        src = &next;
        continue;
      }
      table[parts[i]] = next;  // the value, or the rest of the path as new tables
      break;
    }
    keys.push_back(key);
  }
  for (const auto& [a, b] : kExclusiveKeys) {
    const bool has_a = std::find(keys.begin(), keys.end(), a) != keys.end();
    const bool has_b = std::find(keys.begin(), keys.end(), b) != keys.end();
    if (has_a && !has_b) erase_dotted(root, split_dotted(b));
    if (has_b && !has_a) erase_dotted(root, split_dotted(a));
  }
}

Scenario read_scenario(const std::filesystem::path& path, const std::vector<std::string>& set_overrides) {
  try {
    return read_scenario_tree(path, &set_overrides);
  } catch (const ScenarioError& e) {
    // TableReader locates a value as "origin:line"; a --set value has no line worth showing.
    std::string msg = e.what();
    for (const auto& item : set_overrides) {
      const std::string with_line = set_origin(item) + ":1:";
      for (auto pos = msg.find(with_line); pos != std::string::npos; pos = msg.find(with_line, pos)) {
        msg.replace(pos, with_line.size(), set_origin(item) + ":");
      }
    }
    throw ScenarioError(msg);
  }
}

namespace {
Scenario read_scenario_tree(const std::filesystem::path& path, const std::vector<std::string>* set_overrides) {
  const std::string file = path.string();
  toml::value root = parse_toml_file(file);
  expand_presets(root, path);
  if (set_overrides) apply_set_overrides(root, *set_overrides);
  Scenario s = default_scenario();
  s.file = file;
  TableReader reader(root, file, "");
  bind_all(reader, s);
  if (set_overrides) s.material.set_overrides = material_set_items(*set_overrides);
  s.rig.drive.speed_rpm = s.run.speed_rpm;
  validate_analysis(s.analysis, root, file);
  // The analysis needs at least one period of the low band edge: refuse before simulating, not after.
  if (s.run.record_duration_s * s.analysis.band_lo_hz < 1.0) {
    throw ScenarioError(locate(root, file, "run.record_duration_s") + ": key 'run.record_duration_s': value " +
                        format_number(s.run.record_duration_s) + " s is shorter than one period (" +
                        format_number(1.0 / s.analysis.band_lo_hz) + " s) of analysis.band_lo_hz = " +
                        format_number(s.analysis.band_lo_hz) + " Hz; allowed: >= 1 / band_lo_hz");
  }
  if (const double samples = s.run.record_duration_s * s.rig.adc.sample_rate_hz; samples > kMaxRecordSamples) {
    throw ScenarioError(locate(root, file, "run.record_duration_s") + ": key 'run.record_duration_s': value " +
                        format_number(s.run.record_duration_s) + " s at rig.adc.sample_rate_hz = " +
                        format_number(s.rig.adc.sample_rate_hz) + " Hz makes " + format_number(samples, 3) +
                        " samples; allowed: record_duration_s x sample_rate_hz <= " + format_number(kMaxRecordSamples));
  }
  try {
    rig::validate(s.rig);
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).find("speed_rpm") != std::string::npos) {
      throw ScenarioError(locate(root, file, "run.speed_rpm") + ": key 'run.speed_rpm': " + e.what());
    }
    rethrow_located(e, root, file, "rig");
  }
  if (s.run.kind == "gdr") validate_bed_sections(s, root, file);
  try {
    dsp::validate(analysis_options(s.analysis));
  } catch (const std::invalid_argument& e) {
    rethrow_located(e, root, file, "analysis");
  }
  return s;
}
}  // namespace

std::string scenario_values_text(const Scenario& s) {
  std::vector<FieldDoc> fields;
  Scenario copy = s;  // the documenting reader records each field's current value, changes nothing
  TableReader reader(&fields, "");
  bind_all(reader, copy);
  std::string text;
  for (const auto& f : fields) text.append(f.key).append(" = ").append(f.default_value).append("\n");
  return text;
}

bool is_documentary_key(std::string_view key) {
  static constexpr std::string_view kDocumentary[] = {
      "run.name",         "material.name",           "material.description",     "material.preset",
      "rig.preset",       "material.paper_bond_number", "material.paper_flow_index",
      "material.paper_hopper_regimes"};
  return std::find(std::begin(kDocumentary), std::end(kDocumentary), key) != std::end(kDocumentary);
}

std::string scenario_physics_text(const Scenario& s, std::span<const std::string_view> also_without) {
  std::istringstream lines(scenario_values_text(s));
  std::string text;
  for (std::string line; std::getline(lines, line);) {
    const std::string_view key = std::string_view(line).substr(0, line.find(" = "));
    if (!is_documentary_key(key) && std::find(also_without.begin(), also_without.end(), key) == also_without.end())
      text.append(line).append("\n");
  }
  return text;
}

std::string scenario_reference_markdown() {
  std::vector<FieldDoc> docs;
  Scenario s = default_scenario();
  TableReader reader(&docs, "");
  bind_all(reader, s);
  {
    // Hopper scenarios (`vgdr hopper`) read [hopper] beside [material] and [dem].
    TableReader hopper_reader(&docs, "");
    HopperSpec h;
    bind_hopper(hopper_reader.table("hopper"), h);
    hopper_reader.finish();
  }
  std::ostringstream md;
  md << "# Scenario file reference\n\n"
        "Generated by `vgdr scenario-reference` from the code that reads scenario files; a test checks\n"
        "that this file matches, so it cannot drift. Every key is optional: an absent key keeps the\n"
        "default shown. Unknown keys, wrong types and out-of-range values are errors naming the file,\n"
        "line, key, value and allowed range. Every number must be finite: `inf` and `nan` are refused\n"
        "for every key, also where a range is written open to inf. Units are SI (rpm only for drum speeds).\n"
        "Keys whose cost grows with their value have a finite upper bound: every duration (s) at most "
     << format_number(kMaxSimulatedDuration_s) << " s,\nrevolutions at most " << format_number(kMaxRevolutions)
     << ", rates and frequencies at most " << format_number(kMaxRate_hz) << " Hz, particle counts at most "
     << format_number(static_cast<double>(kMaxParticles))
     << "\n(a drum bed's count, fill x packing x drum volume / particle volume, too), and a record at most "
     << format_number(kMaxRecordSamples) << "\nsamples (run.record_duration_s x rig.adc.sample_rate_hz).\n";
  std::string section = "\x01";
  for (const auto& d : docs) {
    const auto dot = d.key.rfind('.');
    const std::string sec = dot == std::string::npos ? "" : d.key.substr(0, dot);
    if (sec != section) {
      section = sec;
      md << "\n## [" << (sec.empty() ? "top level" : sec) << "]\n\n"
         << "| key | type | unit | allowed | default | description |\n|---|---|---|---|---|---|\n";
    }
    const std::string key = dot == std::string::npos ? d.key : d.key.substr(dot + 1);
    md << "| `" << key << "` | " << d.type << " | " << d.unit << " | " << d.range << " | `" << d.default_value
       << "` | " << d.description << " |\n";
  }
  return md.str();
}

}  // namespace vgdr::scenarios
