// A load-cell record: a uniformly sampled load signal plus metadata. One type serves both a real
// load-cell file and a simulated record (whose truth channels go in extra_channels).
#pragma once
#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dsp/units.h"

namespace vgdr::dsp {

// Unit of Recording::load. `kilogram` means the instrument reports a mass-equivalent reading
// (kilogram-force: N = kg * g0); `counts` are raw ADC counts and need a CountsCalibration.
enum class LoadUnit { newton, kilogram, pound_force, counts };

// "N", "kg", "lbf", "counts": the suffix used in the CSV column name load_<suffix>.
const char* unit_suffix(LoadUnit unit);

struct Recording {
  double sample_rate_hz = 0.0;  // > 0, uniform sampling
  double start_time_s = 0.0;    // time of load[0]
  std::vector<double> load;     // the load-cell signal, in `unit`
  LoadUnit unit = LoadUnit::newton;
  std::string load_column_name = "load_N";  // column name in the file it came from / goes to
  std::optional<double> speed_rpm;          // drum speed, when known
  // Further channels (e.g. simulation truth: bed centre of mass), each the same length as load.
  std::vector<std::pair<std::string, std::vector<double>>> extra_channels;
  std::string source;  // provenance: a file path or a description of the simulation
  // Further "# key = value" header lines (keys other than source and speed_rpm), in file order: what
  // the instrument or the simulation says about the record, e.g. "rig", "bed_mass_kg" (docs/dsp.md).
  std::vector<std::pair<std::string, std::string>> metadata;

  double duration_s() const { return sample_rate_hz > 0 ? load.size() / sample_rate_hz : 0.0; }
};

// Linear calibration of raw counts: load_N = (counts - offset_counts) * newtons_per_count.
struct CountsCalibration {
  double newtons_per_count = 0.0;  // [N/count], finite and != 0
  double offset_counts = 0.0;      // [counts] reading at zero load, finite
};
void validate(const CountsCalibration& calibration);

// The load signal in newtons. Throws std::invalid_argument when unit == counts and no calibration
// is given (message names `counts_calibration`).
std::vector<double> to_newtons(const Recording& recording,
                               const std::optional<CountsCalibration>& calibration = std::nullopt);

// Checks a Recording's invariants (rate > 0 and finite, extra channels as long as load, all values
// finite); throws std::invalid_argument naming the field.
void validate(const Recording& recording);

// Relative slack of every "record at least T long" check: a sample rate read back from a text time
// column as (n - 1) / (t_last - t_first) carries that column's rounding (~1e-15 relative), so a record
// of exactly T must not come out a hair short.
inline constexpr double kRecordDurationRelativeTolerance = 1e-9;

struct LoadOptions {
  // [Hz] Required for one-column files and for header files without a time_s column; if the file
  // has a time column as well, both must agree to 1e-6 relative.
  std::optional<double> sample_rate_hz;
  // [s] Minimum record length n / fs; default: one period of the default low band edge 0.1 Hz.
  double min_duration_s = 10.0;
  // Allowed deviation of each time step from the median step, relative to the median step.
  double max_time_jitter = 1e-3;
  // Which column is the load when a header has several load_* columns; empty: the only one.
  std::string load_column;
  // Unit of the load column when its name does not tell it: headerless files, or a load_column
  // not named load_N / load_kg / load_lbf / load_counts.
  LoadUnit default_unit = LoadUnit::newton;
  // Plausibility of the load samples, in the load column's unit (docs/reliability.md). A sample is
  // refused, naming its line, when |x| > max_abs_load (> 0; the default bounds every sum and power
  // of the analysis far below overflow and is beyond any load cell or ADC), or when
  // |x - median| > max_deviation_mads * MAD, MAD = median |x - median| of the record (>= 0; 0 turns
  // this rule off, and so does MAD = 0, a record more than half constant).
  double max_abs_load = 1e12;
  double max_deviation_mads = 1e3;
};
void validate(const LoadOptions& options);

// The time axis of uniformly sampled data: rate [Hz] and time of the first sample [s].
struct TimeAxis {
  double sample_rate_hz = 0.0;
  double start_time_s = 0.0;
};
// The time axis of samples taken at `time_s` [s], as load_recording reads a time_s column: the rate
// is (n - 1) / (t[n-1] - t[0]); every step must lie within options.max_time_jitter (relative) of the
// median step, and the rate must agree with options.sample_rate_hz (when set) to 1e-6 relative; a
// single sample needs options.sample_rate_hz. `error` is empty when the axis is good, else says why,
// with `error_sample` the index of the sample whose step is irregular.
struct TimeAxisCheck {
  TimeAxis axis;
  std::string error;
  std::optional<std::size_t> error_sample;
};
TimeAxisCheck check_time_axis(std::span<const double> time_s, const LoadOptions& options);
// The same, throwing std::invalid_argument "time_s[i]: <error>" (or "time_s: <error>").
TimeAxis time_axis(std::span<const double> time_s, const LoadOptions& options);
// The load values a record's samples may take under `options`: [lo, hi] with the median and MAD it
// was derived from. Precondition: load not empty (throws std::invalid_argument).
struct PlausibleLoadRange {
  double lo = 0.0;
  double hi = 0.0;
  double median = 0.0;
  double mad = 0.0;  // median absolute deviation from the median (not scaled to an SD)
};
PlausibleLoadRange plausible_load_range(const std::vector<double>& load, const LoadOptions& options);

// Loads a CSV recording (format: docs/dsp.md). Throws std::runtime_error whose message starts
// with "<path>:<line>: " for errors tied to a line, "<path>: " otherwise.
Recording load_recording(const std::filesystem::path& path, const LoadOptions& options = {});
// The same from the file's text; `source` stands for the path in messages and Recording::source.
Recording parse_recording(std::string_view text, const std::string& source, const LoadOptions& options = {});

// Writes `recording` as a CSV with header (time_s, load_<unit suffix>, extra channels), a
// "# speed_rpm = ..." comment when the speed is set and one "# key = value" line per metadata item. Values are written in shortest round-trip
// form, so load_recording(path) gives back identical samples. Throws std::runtime_error on I/O
// failure and std::invalid_argument when validate(recording) fails, an extra channel is named
// time_s or load_* (reserved column names), or a metadata key is not [A-Za-z0-9_.]+ (or is source or
// speed_rpm) or its value holds a line break.
void write_recording_csv(const std::filesystem::path& path, const Recording& recording);

}  // namespace vgdr::dsp
