// Reading scenario files: every value is validated where it is read, and the same code that reads a
// section also documents it (docs/scenario-reference.md is generated from it, so it cannot drift).
//
// A TableReader binds TOML keys of one table to fields of a parameter struct. In reading mode it
// checks type and range of each key present, leaves the struct default for keys absent, and
// `finish()` rejects unknown keys. In documenting mode (no table) it records each field's key, type,
// unit, allowed range, default (the struct's current value) and description.
#pragma once
#include "dsp/format.h"
#include <toml.hpp>

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vgdr::scenarios {

// Upper bounds of the inputs whose cost (run time, memory) grows with their value; the scenario
// reference and every error show them, and the command-line flags that stand for such a quantity
// share them (scenarios/cli/flag_checks.h). Chosen so a demanding study fits: hours of simulated
// time, hundreds of conditioning revolutions, particle counts that fit in memory.
inline constexpr double kMaxSimulatedDuration_s = 14400.0;  // 4 h of simulated time per phase
inline constexpr double kMaxRevolutions = 1000.0;           // drum revolutions (5 min at 60 rpm: 300)
inline constexpr double kMaxRate_hz = 1e5;                  // sample rates, frequencies the model resolves
inline constexpr std::int64_t kMaxParticles = 10'000'000;   // DEM particles (bed or hopper fill)
inline constexpr double kMaxRecordSamples = 3e7;            // record_duration_s x sample_rate_hz (4 h at 2 kHz)
inline constexpr int kMaxPeaks = 1000;                      // spectral peaks listed
inline constexpr int kMaxThreads = 1024;                    // DEM threads, parallel child runs
inline constexpr int kMaxSeedsPerSpeed = 1000;              // sweep seeds per speed

// A duration (unit "s"), a number of revolutions ("rev") or a rate ("Hz"): its cost grows with
// its value, so TableReader refuses to bind it without a finite upper bound (std::logic_error, raised
// when the reference is generated: a new key cannot forget its bound).
bool is_cost_growing_unit(std::string_view unit);

// A bad scenario input: the message names the file, line, key, value and the allowed range.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Allowed closed/open interval for a number. Defaults: the whole real line.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_inclusive = true;
  bool max_inclusive = true;

  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), false, true}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), true, true}; }
  static Range positive_up_to(double hi) { return {0.0, hi, false, true}; }
  static Range non_negative_up_to(double hi) { return {0.0, hi, true, true}; }
  static Range closed(double lo, double hi) { return {lo, hi, true, true}; }
  static Range open_closed(double lo, double hi) { return {lo, hi, false, true}; }
  static Range open(double lo, double hi) { return {lo, hi, false, false}; }
  bool contains(double v) const;
  std::string describe() const;  // e.g. "(0, inf)" or "[0.1, 5]"
};

// One documented field (documenting mode).
struct FieldDoc {
  std::string key;  // dotted path, e.g. "rig.load_cell.stiffness_N_m"
  std::string type;
  std::string unit;
  std::string range;
  std::string default_value;
  std::string description;
};

class TableReader {
 public:
  // Reading mode: `table` is the TOML table at dotted path `path` ("" for the root) of `file`.
  TableReader(const toml::value& table, std::string file, std::string path);
  // Documenting mode: records fields into `docs` (section heading `path`).
  TableReader(std::vector<FieldDoc>* docs, std::string path);

  void number(std::string_view key, double& field, Range range, std::string_view unit,
              std::string_view description);
  void integer(std::string_view key, std::int64_t& field, std::int64_t min, std::int64_t max,
               std::string_view description);
  void integer(std::string_view key, int& field, int min, int max, std::string_view description);
  void boolean(std::string_view key, bool& field, std::string_view description);
  void text(std::string_view key, std::string& field, std::string_view description);
  // A string restricted to `choices`.
  void choice(std::string_view key, std::string& field, const std::vector<std::string>& choices,
              std::string_view description);
  // A list of numbers, each within `range`.
  void number_list(std::string_view key, std::vector<double>& field, Range range, std::string_view unit,
                   std::string_view description);
  // A point in the x-z plane as a two-element list [x, z], each element within `range`.
  void point_xz(std::string_view key, double& x, double& z, Range range, std::string_view unit,
                std::string_view description);
  // An optional number: absent keeps std::nullopt.
  void optional_number(std::string_view key, std::optional<double>& field, Range range,
                       std::string_view unit, std::string_view description);

  // Sub-table reader for `key` (absent table: an empty table, every default kept).
  TableReader table(std::string_view key);
  // A list of tables at `key` (e.g. an array of inline tables): one reader per element, its path
  // "key[i]" (absent: none). Documenting mode records the key with `allowed` (the elements' keys and
  // ranges, stated by the caller) and `current_value` (the list as TOML text), and returns none.
  std::vector<TableReader> table_list(std::string_view key, std::string_view allowed, std::string_view current_value,
                                      std::string_view description);
  bool has(std::string_view key) const;

  // Rejects keys that no binding asked for. Call once after all bindings.
  void finish() const;

  // Error helpers naming file, line and key.
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  std::string where(std::string_view key) const;  // "file:line: key 'a.b'"

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  bool documenting() const { return docs_ != nullptr; }

 private:
  const toml::value* find(std::string_view key) const;
  std::string full_key(std::string_view key) const;
  void record(std::string_view key, std::string type, std::string unit, std::string range,
              std::string default_value, std::string_view description);

  std::shared_ptr<toml::value> owned_;  // the empty table used when a sub-table is absent
  const toml::value* table_ = nullptr;
  std::string file_;
  std::string path_;
  std::vector<FieldDoc>* docs_ = nullptr;
  mutable std::set<std::string, std::less<>> used_;
};

// Parses a TOML file; syntax errors become ScenarioError naming the file and line.
toml::value parse_toml_file(const std::string& file);
// Parses TOML text named `name` in messages (a file's contents, a --set item). Text that is not valid
// UTF-8 is refused first, naming the line (TOML must be UTF-8, and toml11 3.7 reads out of bounds on a
// literal string with invalid UTF-8: found by fuzzing, fixed upstream in 3.8).
toml::value parse_toml_text(const std::string& text, const std::string& name);

// Locates a dotted key (e.g. "rig.load_cell.stiffness_N_m") in a parsed file: "file:line" or "file".
std::string locate_key(const toml::value& root, const std::string& file, const std::string& dotted_key);
// The value at a dotted key ("rig.load_cell.stiffness_N_m") in a parsed tree, or nullptr if absent.
const toml::value* find_dotted(const toml::value& root, const std::string& dotted_key);

// Numbers in messages and docs: vgdr::format_number (dsp/format.h).

}  // namespace vgdr::scenarios
