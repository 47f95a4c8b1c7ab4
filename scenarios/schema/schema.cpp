#include "scenarios/schema/schema.h"

#include <utf8/cpp17.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace vgdr::scenarios {

bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  const bool lo_ok = min_inclusive ? v >= min : v > min;
  const bool hi_ok = max_inclusive ? v <= max : v < max;
  return lo_ok && hi_ok;
}

std::string Range::describe() const {
  std::string s = min_inclusive && std::isfinite(min) ? "[" : "(";
  s += format_number(min) + ", " + format_number(max);
  s += max_inclusive && std::isfinite(max) ? "]" : ")";
  return s;
}

bool is_cost_growing_unit(std::string_view unit) { return unit == "s" || unit == "rev" || unit == "Hz"; }

namespace {
void require_upper_bound(const std::string& key, const Range& range, std::string_view unit) {
  if (is_cost_growing_unit(unit) && !std::isfinite(range.max))
    throw std::logic_error("scenario schema: key '" + key + "' (" + std::string(unit) +
                           ") grows the cost of a run with its value and needs a finite upper bound, got " +
                           range.describe());
}
}  // namespace

TableReader::TableReader(const toml::value& table, std::string file, std::string path)
    : table_(&table), file_(std::move(file)), path_(std::move(path)) {}

TableReader::TableReader(std::vector<FieldDoc>* docs, std::string path)
    : file_("(documentation)"), path_(std::move(path)), docs_(docs) {}

std::string TableReader::full_key(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

const toml::value* TableReader::find(std::string_view key) const {
  used_.insert(std::string(key));
  if (documenting() || table_ == nullptr || !table_->is_table()) return nullptr;
  const auto& t = table_->as_table();
  auto it = t.find(std::string(key));
  return it == t.end() ? nullptr : &it->second;
}

bool TableReader::has(std::string_view key) const {
  if (documenting() || table_ == nullptr || !table_->is_table()) return false;
  return table_->as_table().count(std::string(key)) > 0;
}

std::string TableReader::where(std::string_view key) const {
  std::string loc = file_;
  if (!documenting() && table_ != nullptr && table_->is_table()) {
    auto it = table_->as_table().find(std::string(key));
    if (it != table_->as_table().end()) {
      // A value merged in from a preset file keeps that file's name and line.
      const auto where = it->second.location();
      if (where.file_name() != "unknown file" && !where.file_name().empty()) loc = where.file_name();
      loc += ":" + std::to_string(where.line());
    }
  }
  return loc + ": key '" + full_key(key) + "'";
}

void TableReader::fail(std::string_view key, const std::string& what) const {
  throw ScenarioError(where(key) + ": " + what);
}

void TableReader::record(std::string_view key, std::string type, std::string unit, std::string range,
                         std::string default_value, std::string_view description) {
  docs_->push_back(FieldDoc{full_key(key), std::move(type), std::move(unit), std::move(range),
                            std::move(default_value), std::string(description)});
}

namespace {
std::string type_name(const toml::value& v) {
  std::ostringstream os;
  os << v.type();
  return os.str();
}
// Every number a scenario file gives passes here: a finite number, whatever the key's range says
// (TOML's inf and nan are numbers, and a range written (0, inf) must not admit inf).
double as_number(const TableReader& r, std::string_view key, const toml::value& v) {
  if (v.is_integer()) return static_cast<double>(v.as_integer());
  if (!v.is_floating()) r.fail(key, "expected a number, got " + type_name(v));
  const double x = v.as_floating();
  if (!std::isfinite(x)) r.fail(key, "value " + format_number(x) + " is not a finite number");
  return x;
}
}  // namespace

void TableReader::number(std::string_view key, double& field, Range range, std::string_view unit,
                         std::string_view description) {
  require_upper_bound(full_key(key), range, unit);
  if (documenting()) {
    record(key, "number", std::string(unit), range.describe(), format_number(field), description);
    return;
  }
  const toml::value* v = find(key);
  if (!v) return;
  const double x = as_number(*this, key, *v);
  if (!range.contains(x)) {
    fail(key, "value " + format_number(x) + " is outside the allowed range " + range.describe() +
                  (unit.empty() ? "" : " " + std::string(unit)));
  }
  field = x;
}

void TableReader::optional_number(std::string_view key, std::optional<double>& field, Range range,
                                  std::string_view unit, std::string_view description) {
  require_upper_bound(full_key(key), range, unit);
  if (documenting()) {
    record(key, "number (optional)", std::string(unit), range.describe(),
           field ? format_number(*field) : "(unset)", description);
    return;
  }
  double x = field.value_or(0.0);
  if (!find(key)) return;
  number(key, x, range, unit, description);
  field = x;
}

void TableReader::integer(std::string_view key, std::int64_t& field, std::int64_t min, std::int64_t max,
                          std::string_view description) {
  const std::string range = "[" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (documenting()) {
    record(key, "integer", "", range, std::to_string(field), description);
    return;
  }
  const toml::value* v = find(key);
  if (!v) return;
  if (!v->is_integer()) fail(key, "expected an integer, got " + type_name(*v));
  const std::int64_t x = v->as_integer();
  if (x < min || x > max) {
    fail(key, "value " + std::to_string(x) + " is outside the allowed range " + range);
  }
  field = x;
}

void TableReader::integer(std::string_view key, int& field, int min, int max, std::string_view description) {
  std::int64_t x = field;
  integer(key, x, min, max, description);
  field = static_cast<int>(x);
}

void TableReader::boolean(std::string_view key, bool& field, std::string_view description) {
  if (documenting()) {
    record(key, "boolean", "", "true, false", field ? "true" : "false", description);
    return;
  }
  const toml::value* v = find(key);
  if (!v) return;
  if (!v->is_boolean()) fail(key, "expected true or false, got " + type_name(*v));
  field = v->as_boolean();
}

void TableReader::text(std::string_view key, std::string& field, std::string_view description) {
  if (documenting()) {
    record(key, "string", "", "any", "\"" + field + "\"", description);
    return;
  }
  const toml::value* v = find(key);
  if (!v) return;
  if (!v->is_string()) fail(key, "expected a string, got " + type_name(*v));
  field = v->as_string().str;
}

void TableReader::choice(std::string_view key, std::string& field, const std::vector<std::string>& choices,
                         std::string_view description) {
  std::string allowed;
  for (const auto& c : choices) allowed += (allowed.empty() ? "" : ", ") + ("\"" + c + "\"");
  if (documenting()) {
    record(key, "string", "", allowed, "\"" + field + "\"", description);
    return;
  }
  const toml::value* v = find(key);
  if (!v) return;
  if (!v->is_string()) fail(key, "expected a string, got " + type_name(*v));
  const std::string s = v->as_string().str;
  for (const auto& c : choices) {
    if (c == s) {
      field = s;
      return;
    }
  }
  fail(key, "value \"" + s + "\" is not one of " + allowed);
}

void TableReader::number_list(std::string_view key, std::vector<double>& field, Range range,
                              std::string_view unit, std::string_view description) {
  require_upper_bound(full_key(key), range, unit);
  if (documenting()) {
    std::string def = "[";
    for (std::size_t i = 0; i < field.size(); ++i) def += (i ? ", " : "") + format_number(field[i]);
    record(key, "list of numbers", std::string(unit), "each in " + range.describe(), def + "]", description);
    return;
  }
  const toml::value* v = find(key);
  if (!v) return;
  if (!v->is_array()) fail(key, "expected a list of numbers, got " + type_name(*v));
  std::vector<double> out;
  for (const auto& e : v->as_array()) {
    const double x = as_number(*this, key, e);
    if (!range.contains(x)) {
      fail(key, "element " + format_number(x) + " is outside the allowed range " + range.describe());
    }
    out.push_back(x);
  }
  field = std::move(out);
}

void TableReader::point_xz(std::string_view key, double& x, double& z, Range range, std::string_view unit,
                           std::string_view description) {
  if (documenting()) {
    record(key, "[x, z]", std::string(unit), "each in " + range.describe(),
           "[" + format_number(x) + ", " + format_number(z) + "]", description);
    return;
  }
  if (!find(key)) return;
  std::vector<double> v;
  number_list(key, v, range, unit, description);
  if (v.size() != 2) fail(key, "expected a list of two numbers [x, z], got " + std::to_string(v.size()));
  x = v[0];
  z = v[1];
}

TableReader TableReader::table(std::string_view key) {
  if (documenting()) return TableReader(docs_, full_key(key));
  const toml::value* v = find(key);
  if (v == nullptr) {
    TableReader sub(*this);
    sub.owned_ = std::make_shared<toml::value>(toml::table{});
    sub.table_ = sub.owned_.get();
    sub.path_ = full_key(key);
    sub.used_.clear();
    return sub;
  }
  if (!v->is_table()) fail(key, "expected a table [" + full_key(key) + "], got " + type_name(*v));
  return TableReader(*v, file_, full_key(key));
}

std::vector<TableReader> TableReader::table_list(std::string_view key, std::string_view allowed,
                                                 std::string_view current_value, std::string_view description) {
  if (documenting()) {
    record(key, "list of tables", "", std::string(allowed), std::string(current_value), description);
    return {};
  }
  const toml::value* v = find(key);
  std::vector<TableReader> out;
  if (v == nullptr) return out;
  if (!v->is_array()) fail(key, "expected a list of tables, got " + type_name(*v));
  const auto& elements = v->as_array();
  for (std::size_t i = 0; i < elements.size(); ++i) {
    if (!elements[i].is_table())
      fail(key, "element " + std::to_string(i) + ": expected a table { ... }, got " + type_name(elements[i]));
    out.emplace_back(elements[i], file_, full_key(key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

void TableReader::finish() const {
  if (documenting() || table_ == nullptr || !table_->is_table()) return;
  std::set<std::string> unknown;
  for (const auto& [k, v] : table_->as_table()) {
    if (!used_.count(k)) unknown.insert(k);
  }
  if (!unknown.empty()) {
    std::string known;
    for (const auto& k : used_) known += (known.empty() ? "" : ", ") + k;
    fail(*unknown.begin(), "unknown key (known keys here: " + known + ")");
  }
}

toml::value parse_toml_text(const std::string& text, const std::string& name) {
  if (const std::size_t bad = utf8::find_invalid(std::string_view(text)); bad != std::string_view::npos) {
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(bad), '\n');
    throw ScenarioError(name + ":" + std::to_string(line) + ": byte " + std::to_string(bad) +
                        " is not valid UTF-8 (a TOML file must be UTF-8 text)");
  }
  std::istringstream in(text);
  return toml::parse(in, name);
}

toml::value parse_toml_file(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ScenarioError(std::string("cannot read scenario file '") + file + "': cannot open it");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw ScenarioError(std::string("cannot read scenario file '") + file + "'");
  try {
    return parse_toml_text(bytes.str(), file);
  } catch (const toml::syntax_error& e) {
    throw ScenarioError(std::string("scenario file '") + file + "' has a TOML syntax error:\n" + e.what());
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw ScenarioError(std::string("cannot read scenario file '") + file + "': " + e.what());
  }
}

const toml::value* find_dotted(const toml::value& root, const std::string& dotted_key) {
  const toml::value* cur = &root;
  std::string rest = dotted_key;
  while (!rest.empty()) {
    const auto dot = rest.find('.');
    const std::string part = rest.substr(0, dot);
    rest = dot == std::string::npos ? "" : rest.substr(dot + 1);
    if (!cur->is_table()) return nullptr;
    auto it = cur->as_table().find(part);
    if (it == cur->as_table().end()) return nullptr;
    cur = &it->second;
  }
  return cur;
}

std::string locate_key(const toml::value& root, const std::string& file, const std::string& dotted_key) {
  const toml::value* v = find_dotted(root, dotted_key);
  return v ? file + ":" + std::to_string(v->location().line()) : file;
}

}  // namespace vgdr::scenarios
