#include "dsp/format.h"
#include "dsp/recording.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace vgdr::dsp {
namespace {
// The cause of the failed open or write that has just happened (errno, reset before it).
std::string io_error_text() { return errno != 0 ? std::strerror(errno) : "I/O error"; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// A metadata key a header line may carry: [A-Za-z0-9_.]+, not the keys Recording holds itself.
bool is_metadata_key(std::string_view key) {
  if (key.empty() || key == "source" || key == "speed_rpm") return false;
  for (char c : key) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.')) return false;
  }
  return true;
}

// Parses the whole of `s` as a double; false when it is not a number.
bool parse_double(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Splits `line` at commas into `fields` (trimmed); reuses the vector's storage.
void split(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(trim(line.substr(start)));
      return;
    }
    fields.push_back(trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

std::optional<LoadUnit> unit_from_column(std::string_view name) {
  if (name == "load_N") return LoadUnit::newton;
  if (name == "load_kg") return LoadUnit::kilogram;
  if (name == "load_lbf") return LoadUnit::pound_force;
  if (name == "load_counts") return LoadUnit::counts;
  return std::nullopt;
}

class Failer {
 public:
  explicit Failer(const std::filesystem::path& path) : path_(path.string()) {}
  explicit Failer(std::string source) : path_(std::move(source)) {}
  [[noreturn]] void at(std::size_t line, const std::string& what) const {
    throw std::runtime_error(path_ + ":" + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void file(const std::string& what) const {
    throw std::runtime_error(path_ + ": " + what);
  }

 private:
  std::string path_;
};

}  // namespace

const char* unit_suffix(LoadUnit unit) {
  switch (unit) {
    case LoadUnit::newton: return "N";
    case LoadUnit::kilogram: return "kg";
    case LoadUnit::pound_force: return "lbf";
    case LoadUnit::counts: return "counts";
  }
  return "?";
}

void validate(const CountsCalibration& c) {
  if (!std::isfinite(c.newtons_per_count) || c.newtons_per_count == 0.0)
    throw std::invalid_argument("counts_calibration.newtons_per_count = " + format_number(c.newtons_per_count) +
                                " must be finite and != 0");
  if (!std::isfinite(c.offset_counts))
    throw std::invalid_argument("counts_calibration.offset_counts = " + format_number(c.offset_counts) +
                                " must be finite");
}

std::vector<double> to_newtons(const Recording& recording,
                               const std::optional<CountsCalibration>& calibration) {
  std::vector<double> out(recording.load.size());
  double scale = 1.0;
  double offset = 0.0;
  switch (recording.unit) {
    case LoadUnit::newton: break;
    case LoadUnit::kilogram: scale = kStandardGravity_m_s2; break;
    case LoadUnit::pound_force: scale = kNewtonsPerPoundForce; break;
    case LoadUnit::counts:
      if (!calibration)
        throw std::invalid_argument(
            "counts_calibration is required to convert a recording in counts (column '" +
            recording.load_column_name + "') to newtons");
      validate(*calibration);
      scale = calibration->newtons_per_count;
      offset = calibration->offset_counts;
      break;
  }
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = (recording.load[i] - offset) * scale;
  return out;
}

void validate(const Recording& r) {
  if (!std::isfinite(r.sample_rate_hz) || r.sample_rate_hz <= 0)
    throw std::invalid_argument("recording.sample_rate_hz = " + format_number(r.sample_rate_hz) +
                                " must be finite and > 0");
  if (!std::isfinite(r.start_time_s))
    throw std::invalid_argument("recording.start_time_s must be finite");
  for (std::size_t i = 0; i < r.load.size(); ++i)
    if (!std::isfinite(r.load[i]))
      throw std::invalid_argument("recording.load[" + std::to_string(i) + "] is not finite");
  for (const auto& [name, values] : r.extra_channels) {
    if (values.size() != r.load.size())
      throw std::invalid_argument("recording.extra_channels['" + name + "'] has " +
                                  std::to_string(values.size()) + " samples, load has " +
                                  std::to_string(r.load.size()));
    if (name.empty() || name.find_first_of(",\n\r#") != std::string::npos)
      throw std::invalid_argument("recording.extra_channels name '" + name +
                                  "' must be non-empty without ',', '#' or line breaks");
  }
}

void validate(const LoadOptions& o) {
  if (o.sample_rate_hz && (!std::isfinite(*o.sample_rate_hz) || *o.sample_rate_hz <= 0))
    throw std::invalid_argument("sample_rate_hz = " + format_number(*o.sample_rate_hz) +
                                " must be finite and > 0");
  if (!std::isfinite(o.min_duration_s) || o.min_duration_s < 0)
    throw std::invalid_argument("min_duration_s = " + format_number(o.min_duration_s) + " must be >= 0");
  if (!std::isfinite(o.max_time_jitter) || o.max_time_jitter <= 0 || o.max_time_jitter >= 1)
    throw std::invalid_argument("max_time_jitter = " + format_number(o.max_time_jitter) +
                                " must be in (0, 1)");
  if (!std::isfinite(o.max_abs_load) || o.max_abs_load <= 0)
    throw_invalid_value("max_abs_load", o.max_abs_load, "finite and > 0");
  if (!std::isfinite(o.max_deviation_mads) || o.max_deviation_mads < 0)
    throw_invalid_value("max_deviation_mads", o.max_deviation_mads, "finite and >= 0 (0: off)");
}

PlausibleLoadRange plausible_load_range(const std::vector<double>& load, const LoadOptions& o) {
  if (load.empty()) throw std::invalid_argument("plausible_load_range: no samples");
  const auto median_of = [](std::vector<double>& v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
  };
  std::vector<double> work(load);
  PlausibleLoadRange r;
  r.median = median_of(work);
  // Halves keep x - median finite for any finite samples.
  for (std::size_t i = 0; i < load.size(); ++i) work[i] = std::abs(0.5 * load[i] - 0.5 * r.median);
  r.mad = 2.0 * median_of(work);
  r.lo = -o.max_abs_load;
  r.hi = o.max_abs_load;
  if (o.max_deviation_mads > 0 && r.mad > 0 && std::isfinite(o.max_deviation_mads * r.mad)) {
    r.lo = std::max(r.lo, r.median - o.max_deviation_mads * r.mad);
    r.hi = std::min(r.hi, r.median + o.max_deviation_mads * r.mad);
  }
  return r;
}

namespace {

// The whole file as text.
std::string read_text(const std::filesystem::path& path, const Failer& fail) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail.file("cannot open file");
  std::string text;
  in.seekg(0, std::ios::end);
  const auto size = in.tellg();
  if (size < 0) fail.file("cannot read file");
  text.resize(static_cast<std::size_t>(size));
  in.seekg(0);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (!in) fail.file("cannot read file");
  return text;
}

// A `# key = value` comment line (without the '#'): sets rec.speed_rpm for `speed_rpm`, adds other
// keys (except source) to rec.metadata; comments without '=' are ignored.
void parse_comment(std::string_view body, std::size_t line_no, const Failer& fail, Recording& rec) {
  body = trim(body);
  const std::size_t eq = body.find('=');
  if (eq == std::string_view::npos) return;
  const std::string_view key = trim(body.substr(0, eq));
  if (key != "speed_rpm") {
    if (is_metadata_key(key)) rec.metadata.emplace_back(std::string(key), std::string(trim(body.substr(eq + 1))));
    return;
  }
  double v = 0;
  const std::string_view value = trim(body.substr(eq + 1));
  if (!parse_double(value, v) || !std::isfinite(v))
    fail.at(line_no, "speed_rpm comment value is not a finite number: '" + std::string(value) + "'");
  rec.speed_rpm = v;
}

// Which column holds what, from the header row or the first data row of a headerless file.
struct CsvLayout {
  std::vector<std::string> names;  // column names (header) or synthesised (headerless)
  int time_col = -1;
  int load_col = -1;
  std::vector<int> extra_cols;
  std::size_t expected_fields = 0;
};

// The header row: names the columns, picks the load column and its unit, and adds one extra
// channel to rec per remaining column.
CsvLayout layout_from_header(const std::vector<std::string_view>& fields, std::size_t line_no,
                             const LoadOptions& options, const Failer& fail, Recording& rec) {
  CsvLayout lay;
  for (std::size_t c = 0; c < fields.size(); ++c) {
    const std::string name(fields[c]);
    if (name.empty()) fail.at(line_no, "header column " + std::to_string(c + 1) + " has no name");
    for (const auto& prev : lay.names)
      if (prev == name) fail.at(line_no, "duplicate header column '" + name + "'");
    lay.names.push_back(name);
  }
  std::vector<int> load_candidates;
  for (std::size_t c = 0; c < lay.names.size(); ++c) {
    if (lay.names[c] == "time_s") lay.time_col = static_cast<int>(c);
    else if (options.load_column.empty() ? lay.names[c].rfind("load_", 0) == 0
                                         : lay.names[c] == options.load_column)
      load_candidates.push_back(static_cast<int>(c));
  }
  if (load_candidates.empty())
    fail.at(line_no, options.load_column.empty()
                         ? "header has no load column (expected one of load_N, load_kg, load_lbf, load_counts)"
                         : "header has no column named '" + options.load_column + "' (load_column)");
  if (load_candidates.size() > 1) {
    std::string list;
    for (int c : load_candidates) list += (list.empty() ? "" : ", ") + lay.names[c];
    fail.at(line_no, "header has several load columns (" + list + "); choose one with load_column");
  }
  lay.load_col = load_candidates[0];
  auto unit = unit_from_column(lay.names[lay.load_col]);
  if (!unit && !options.load_column.empty()) unit = options.default_unit;
  if (!unit)
    fail.at(line_no, "cannot tell the unit of load column '" + lay.names[lay.load_col] +
                         "' (name it load_N, load_kg, load_lbf or load_counts)");
  rec.unit = *unit;
  rec.load_column_name = lay.names[lay.load_col];
  for (std::size_t c = 0; c < lay.names.size(); ++c)
    if (static_cast<int>(c) != lay.time_col && static_cast<int>(c) != lay.load_col) {
      lay.extra_cols.push_back(static_cast<int>(c));
      rec.extra_channels.emplace_back(lay.names[c], std::vector<double>{});
    }
  lay.expected_fields = lay.names.size();
  return lay;
}

// A file without header: (time_s, load) or (load), in options.default_unit.
CsvLayout headerless_layout(const std::vector<std::string_view>& fields, std::size_t line_no,
                            const LoadOptions& options, const Failer& fail, Recording& rec) {
  if (fields.size() > 2)
    fail.at(line_no, "a file without header must have 1 (load) or 2 (time_s, load) columns, found " +
                         std::to_string(fields.size()));
  CsvLayout lay;
  rec.unit = options.default_unit;
  rec.load_column_name = std::string("load_") + unit_suffix(rec.unit);
  if (fields.size() == 2) {
    lay.time_col = 0;
    lay.load_col = 1;
    lay.names = {"time_s", rec.load_column_name};
  } else {
    lay.load_col = 0;
    lay.names = {rec.load_column_name};
  }
  lay.expected_fields = fields.size();
  return lay;
}

// The samples as read (time_s empty without a time column), with the line each sample came from.
struct TimeColumn {
  std::vector<double> time_s;
  std::vector<std::uint32_t> line_of_sample;
};

// Refuses the first load sample outside plausible_load_range, naming its line.
void check_plausible(const Recording& rec, const TimeColumn& rows, const LoadOptions& options, const Failer& fail) {
  const PlausibleLoadRange p = plausible_load_range(rec.load, options);
  for (std::size_t i = 0; i < rec.load.size(); ++i) {
    const double x = rec.load[i];
    if (x >= p.lo && x <= p.hi) continue;
    const std::string unit = unit_suffix(rec.unit);
    const bool mad_rule = options.max_deviation_mads > 0 && p.mad > 0;
    const std::string why =
        (mad_rule ? "median " + format_number(p.median, 6) + " " + unit + " +- max_deviation_mads = " +
                        format_number(options.max_deviation_mads) + " x MAD " + format_number(p.mad, 6) + " " + unit +
                        ", and "
                  : std::string()) +
        "|load| <= max_abs_load = " + format_number(options.max_abs_load) +
        (mad_rule ? "" : "; the MAD rule is off: max_deviation_mads = 0 or MAD = 0");
    fail.at(rows.line_of_sample[i],
            rec.load_column_name + " = " + format_number(x) + " must be in the plausible range [" + format_number(p.lo, 6) +
                ", " + format_number(p.hi, 6) + "] " + unit + " (" + why +
                "): a load cell cannot read it; a corrupt sample? (vgdr analyze --max-deviation-mads, --max-abs-load; "
                "docs/reliability.md)");
  }
}

// One data row: every field a finite number, time increasing; appends to rec and time.
void parse_data_row(const std::vector<std::string_view>& fields, std::size_t line_no, const CsvLayout& lay,
                    const Failer& fail, Recording& rec, TimeColumn& time) {
  if (fields.size() != lay.expected_fields)
    fail.at(line_no, "expected " + std::to_string(lay.expected_fields) + " fields, found " +
                         std::to_string(fields.size()));
  for (std::size_t c = 0; c < fields.size(); ++c) {
    double v = 0;
    if (!parse_double(fields[c], v))
      fail.at(line_no, "field " + std::to_string(c + 1) + " (" + lay.names[c] + ") is not a number: '" +
                           std::string(fields[c]) + "'");
    if (!std::isfinite(v))
      fail.at(line_no, "field " + std::to_string(c + 1) + " (" + lay.names[c] + ") is not finite: '" +
                           std::string(fields[c]) + "'");
    if (static_cast<int>(c) == lay.time_col) {
      if (!time.time_s.empty() && !(v > time.time_s.back()))
        fail.at(line_no, "time_s is not increasing: " + format_number(v) + " after " + format_number(time.time_s.back()));
      time.time_s.push_back(v);
    } else if (static_cast<int>(c) == lay.load_col) {
      rec.load.push_back(v);
    }
  }
  time.line_of_sample.push_back(static_cast<std::uint32_t>(line_no));
  for (std::size_t e = 0; e < lay.extra_cols.size(); ++e) {
    double v = 0;
    parse_double(fields[lay.extra_cols[e]], v);  // already checked above
    rec.extra_channels[e].second.push_back(v);
  }
}

// Sample rate and start time from a time column of n >= 1 samples (check_time_axis), its errors
// located at the line of the offending sample.
void timing_from_time_column(const TimeColumn& time, const LoadOptions& options, const Failer& fail,
                             Recording& rec) {
  const TimeAxisCheck check = check_time_axis(time.time_s, options);
  if (check.error.empty()) {
    rec.sample_rate_hz = check.axis.sample_rate_hz;
    rec.start_time_s = check.axis.start_time_s;
    return;
  }
  if (check.error_sample) fail.at(time.line_of_sample[*check.error_sample], check.error);
  fail.file(check.error);
}

}  // namespace

TimeAxisCheck check_time_axis(std::span<const double> t, const LoadOptions& options) {
  TimeAxisCheck c;
  const std::size_t n = t.size();
  if (n == 0) {
    c.error = "no samples";
    return c;
  }
  c.axis.start_time_s = t.front();
  if (n < 2) {
    if (!options.sample_rate_hz) c.error = "a single sample gives no sample rate";
    else c.axis.sample_rate_hz = *options.sample_rate_hz;
    return c;
  }
  std::vector<double> steps(n - 1);
  for (std::size_t i = 1; i < n; ++i) steps[i - 1] = t[i] - t[i - 1];
  auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  const double ref_step = *mid;
  for (std::size_t i = 1; i < n; ++i) {
    const double step = t[i] - t[i - 1];
    const double dev = std::abs(step - ref_step) / ref_step;
    if (dev > options.max_time_jitter) {
      c.error = "irregular time step " + format_number(step) + " s (median step " + format_number(ref_step) +
                " s, relative deviation " + format_number(dev) +
                " > max_time_jitter = " + format_number(options.max_time_jitter) + ")";
      c.error_sample = i;
      return c;
    }
  }
  c.axis.sample_rate_hz = static_cast<double>(n - 1) / (t.back() - t.front());
  if (options.sample_rate_hz && std::abs(*options.sample_rate_hz - c.axis.sample_rate_hz) > 1e-6 * c.axis.sample_rate_hz)
    c.error = "sample rate from time_s (" + format_number(c.axis.sample_rate_hz) +
              " Hz) disagrees with sample_rate_hz = " + format_number(*options.sample_rate_hz) + " Hz";
  return c;
}

TimeAxis time_axis(std::span<const double> time_s, const LoadOptions& options) {
  validate(options);
  const TimeAxisCheck c = check_time_axis(time_s, options);
  if (c.error.empty()) return c.axis;
  if (c.error_sample) throw std::invalid_argument("time_s[" + std::to_string(*c.error_sample) + "]: " + c.error);
  throw std::invalid_argument("time_s: " + c.error);
}

Recording load_recording(const std::filesystem::path& path, const LoadOptions& options) {
  validate(options);
  return parse_recording(read_text(path, Failer(path)), path.string(), options);
}

Recording parse_recording(std::string_view text, const std::string& source, const LoadOptions& options) {
  validate(options);
  const Failer fail(source);
  Recording rec;
  rec.source = source;
  std::vector<std::string_view> fields;
  std::optional<CsvLayout> layout;
  TimeColumn time;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  const std::string_view all = text;
  while (pos < all.size()) {
    std::size_t eol = all.find('\n', pos);
    if (eol == std::string_view::npos) eol = all.size();
    const std::string_view line = trim(all.substr(pos, eol - pos));
    pos = eol + 1;
    ++line_no;
    if (line.empty()) continue;
    if (line.front() == '#') {
      parse_comment(line.substr(1), line_no, fail, rec);
      continue;
    }
    split(line, fields);
    if (!layout) {
      double probe = 0;
      if (!parse_double(fields[0], probe)) {
        layout = layout_from_header(fields, line_no, options, fail, rec);
        continue;
      }
      layout = headerless_layout(fields, line_no, options, fail, rec);
    }
    parse_data_row(fields, line_no, *layout, fail, rec, time);
  }
  const std::size_t n = rec.load.size();
  if (n == 0) fail.file("no data rows");
  check_plausible(rec, time, options, fail);
  if (layout->time_col >= 0) {
    timing_from_time_column(time, options, fail, rec);
  } else {
    if (!options.sample_rate_hz)
      fail.file("file has no time_s column: a sample rate is required (sample_rate_hz / --sample-rate)");
    rec.sample_rate_hz = *options.sample_rate_hz;
  }
  const double duration = static_cast<double>(n) / rec.sample_rate_hz;
  if (duration * (1.0 + kRecordDurationRelativeTolerance) < options.min_duration_s)
    fail.file("record too short: " + std::to_string(n) + " samples at " + format_number(rec.sample_rate_hz) +
              " Hz = " + format_number(duration) + " s < min_duration_s = " + format_number(options.min_duration_s) + " s");
  return rec;
}

void write_recording_csv(const std::filesystem::path& path, const Recording& r) {
  validate(r);
  for (const auto& ch : r.extra_channels)
    if (ch.first == "time_s" || ch.first.rfind("load_", 0) == 0)
      throw std::invalid_argument("recording.extra_channels name '" + ch.first +
                                  "' cannot be written: time_s and load_* are reserved column names");
  std::string out;
  out.reserve(r.load.size() * (24 * (2 + r.extra_channels.size())) + 256);
  out += "# vgdr recording\n";
  if (!r.source.empty() && r.source.find_first_of("\n\r") == std::string::npos)
    out += "# source = " + r.source + "\n";
  if (r.speed_rpm) out += "# speed_rpm = " + format_number(*r.speed_rpm) + "\n";
  for (const auto& [key, value] : r.metadata) {
    if (!is_metadata_key(key) || value.find_first_of("\n\r") != std::string::npos)
      throw std::invalid_argument("recording.metadata '" + key +
                                  "' cannot be written: keys are [A-Za-z0-9_.]+ (not source or speed_rpm), "
                                  "values one line");
    out += "# " + key + " = " + value + "\n";
  }
  out += "time_s,";
  out += std::string("load_") + unit_suffix(r.unit);
  for (const auto& ch : r.extra_channels) out += "," + ch.first;
  out += '\n';
  char buf[32];
  auto put = [&](double v) {
    auto res = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, res.ptr);
  };
  for (std::size_t i = 0; i < r.load.size(); ++i) {
    put(r.start_time_s + static_cast<double>(i) / r.sample_rate_hz);
    out += ',';
    put(r.load[i]);
    for (const auto& ch : r.extra_channels) {
      out += ',';
      put(ch.second[i]);
    }
    out += '\n';
  }
  errno = 0;  // what a failed open or write sets names the cause (e.g. no space left)
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error(path.string() + ": cannot open for writing: " + io_error_text());
  f.write(out.data(), static_cast<std::streamsize>(out.size()));
  f.close();  // flushes: a full disk may show only here
  if (!f) throw std::runtime_error(path.string() + ": write failed: " + io_error_text());
}

}  // namespace vgdr::dsp
