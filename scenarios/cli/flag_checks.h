// The checks every numeric command-line flag gets, applied to a whole CLI11 app in one call
// (main.cpp calls it once, after declaring every subcommand), so a new flag cannot forget them:
// - every FLOAT option (double, optional<double>, each element of a list) refuses nan and inf;
// - every UINT option refuses a negative value (CLI11 would wrap "-1" to 2^64 - 1);
// - the flags whose cost grows with their value (flag_bounds) refuse values above their bound.
// A refusal is CLI11's ValidationError "--flag: value V must be ALLOWED", naming the flag.
#pragma once
#include <CLI/CLI.hpp>

#include <span>
#include <string>
#include <string_view>

namespace vgdr::scenarios {

// An upper (and lower) bound of one flag of one subcommand.
struct FlagBound {
  std::string_view subcommand;  // e.g. "demo-recording"
  std::string_view flag;        // e.g. "--duration-s"
  double min;
  double max;
  std::string_view unit;        // "" for counts
};
// The bounded flags (closed ranges); their bounds are the scenario schema's (scenarios/schema/schema.h).
std::span<const FlagBound> flag_bounds();

// The message for `text` as the value of a flag: "" when it is acceptable, else what is wrong.
// `type_name` is CLI11's (FLOAT, INT, UINT, TEXT, ...); `bound` may be null.
std::string check_flag_value(const std::string& text, std::string_view type_name, const FlagBound* bound);

// Adds check_flag_value to every option of `app` and of its subcommands, recursively.
void add_numeric_flag_checks(CLI::App& app);

}  // namespace vgdr::scenarios
