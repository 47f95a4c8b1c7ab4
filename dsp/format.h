// Number formatting for dsp error messages and warnings (internal).
#pragma once
#include <charconv>
#include <string>

namespace vgdr::dsp::detail {

// Shortest round-trip form when precision == 0, else `precision` significant digits.
inline std::string fmt(double v, int precision = 0) {
  char buf[32];
  auto r = precision > 0 ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision)
                         : std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace vgdr::dsp::detail
