// Validation messages of particles/ (internal), in the libraries' one form
// "<field> = <value> must be <allowed>" (dsp/format.h).
#pragma once
#include <stdexcept>
#include <string>

#include "dsp/format.h"

namespace vgdr::particles::detail {

// For values that are not one double (an id, "non-finite", a triangle): "<field> = <value> must be <allowed>".
[[noreturn]] inline void bad(const std::string& field, const std::string& value, const std::string& allowed) {
  throw std::invalid_argument(field + " = " + value + " must be " + allowed);
}

// "<prefix>.<field> = <v> must be <allowed>".
[[noreturn]] inline void fail(const char* prefix, const char* field, double v, const std::string& allowed) {
  throw_invalid_value(std::string(prefix) + '.' + field, v, allowed);
}

}  // namespace vgdr::particles::detail
