// Validation messages of the wall geometry (internal): "field = value is invalid; allowed: range".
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

}  // namespace vgdr::particles::detail
