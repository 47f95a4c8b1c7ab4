// How vgdr writes a number into a message, a report or a CSV field, and the one form of the error
// for an invalid value that the libraries throw (header-only, no dependencies, so particles/, rig/
// and coupling/ include it too). The scenario layer adds file, line and key in front
// (scenarios/schema/schema.h).
#pragma once
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

namespace vgdr {

// significant_digits == 0: the shortest text that reads back as the same double (1.25e-05,
// 0.0005, 2000), for values a user gave; else that many significant digits in the shorter of
// fixed and scientific notation (0.2413, not 0.24130000000000001), for derived values.
// Non-finite values: "nan", "inf", "-inf".
inline std::string format_number(double v, int significant_digits = 0) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  const auto r = significant_digits > 0
                     ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, significant_digits)
                     : std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Fixed notation with `decimals` digits after the point (12.35 for 12.345, 2); non-finite values as
// format_number.
inline std::string format_fixed(double v, int decimals) {
  if (!std::isfinite(v)) return format_number(v);
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  return std::string(buf, r.ptr);
}

// The library error for a value outside its allowed range: std::invalid_argument
// "<field> = <value> must be <allowed>" (e.g. "drum.depth_m = -0.1 must be finite and > 0").
[[noreturn]] inline void throw_invalid_value(std::string_view field, double value, std::string_view allowed) {
  throw std::invalid_argument(std::string(field) + " = " + format_number(value) + " must be " + std::string(allowed));
}

}  // namespace vgdr
