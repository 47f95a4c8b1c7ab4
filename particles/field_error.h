// Validation messages of particles/ (internal). Wall geometry: "field = value is invalid; allowed:
// range"; material and engine: "prefix.field = value is invalid: must be range".
#pragma once
#include <sstream>
#include <stdexcept>
#include <string>

namespace vgdr::particles::detail {

// A double in full precision, for messages.
inline std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

[[noreturn]] inline void bad(const std::string& field, const std::string& value, const std::string& allowed) {
  throw std::invalid_argument(field + " = " + value + " is invalid; allowed: " + allowed);
}

// Throws std::invalid_argument "<prefix>.<field> = <v> is invalid: must be <allowed>", v in full precision.
[[noreturn]] inline void fail(const char* prefix, const char* field, double v, const std::string& allowed) {
  throw std::invalid_argument(std::string(prefix) + '.' + field + " = " + num(v) + " is invalid: must be " + allowed);
}

}  // namespace vgdr::particles::detail
