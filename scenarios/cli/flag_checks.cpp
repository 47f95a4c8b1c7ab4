#include "scenarios/cli/flag_checks.h"

#include "scenarios/studies/calibrate.h"

#include <cmath>

#include "dsp/format.h"
#include "scenarios/schema/schema.h"

namespace vgdr::scenarios {

std::span<const FlagBound> flag_bounds() {
  static constexpr FlagBound kBounds[] = {
      {"demo-recording", "--duration-s", 0.0, kMaxSimulatedDuration_s, "s"},
      {"analyze", "--peaks", 1.0, kMaxPeaks, ""},
      {"flow-index", "--peaks", 1.0, kMaxPeaks, ""},
      {"sweep", "--seeds", 1.0, kMaxSeedsPerSpeed, ""},
      {"sweep", "--jobs", 0.0, kMaxThreads, ""},
      {"bond-sweep", "--jobs", 0.0, kMaxThreads, ""},
      {"filter-study", "--jobs", 0.0, kMaxThreads, ""},
      {"filter-study", "--seeds", 1.0, kMaxSeedsPerSpeed, ""},
      {"calibrate", "--jobs", 0.0, kMaxThreads, ""},
      {"calibrate", "--seeds", 1.0, kMaxCalibrationSeeds, ""},
      {"calibrate", "--design-points", kMinDesignPoints, kMaxCalibrationPoints, ""},
      {"calibrate", "--refine-points", 0.0, kMaxCalibrationPoints, ""},
      {"calibrate", "--mu-points", kMinMuPoints, kMaxCalibrationPoints, ""},
  };
  return kBounds;
}

std::string check_flag_value(const std::string& text, std::string_view type_name, const FlagBound* bound) {
  const bool is_float = type_name == "FLOAT";
  const bool is_uint = type_name == "UINT";
  if (!is_float && !is_uint && type_name != "INT") return {};
  double v = 0.0;
  if (!CLI::detail::lexical_cast(text, v)) return {};  // CLI11's own conversion reports it
  if (!std::isfinite(v)) return "value " + text + " must be a finite number";
  if (is_uint && text.find('-') != std::string::npos) return "value " + text + " must be >= 0";
  if (bound && !(v >= bound->min && v <= bound->max)) {
    std::string allowed = "in [" + format_number(bound->min) + ", " + format_number(bound->max) + "]";
    if (!bound->unit.empty()) allowed += " " + std::string(bound->unit);
    return "value " + text + " must be " + allowed;
  }
  return {};
}

void add_numeric_flag_checks(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands({})) add_numeric_flag_checks(*sub);
  for (CLI::Option* option : app.get_options()) {
    // CLI11 appends each validator's description after a ':' ("FLOAT:NUMBER > 0").
    const std::string full = option->get_type_name();
    const std::string type = full.substr(0, full.find(':'));
    if (type != "FLOAT" && type != "UINT" && type != "INT") continue;
    const FlagBound* bound = nullptr;
    for (const FlagBound& b : flag_bounds())
      if (b.subcommand == app.get_name() && option->check_name(std::string(b.flag))) bound = &b;
    option->check(CLI::Validator([type, bound](std::string& v) { return check_flag_value(v, type, bound); },
                                 ""));
  }
}

}  // namespace vgdr::scenarios
