// Number formatting for coupling error messages (internal). precision 0: the shortest form that
// reads back as the same double (1.25e-05, 0.0005), like scenarios::format_number, for values the
// user gave; else that many significant digits, for derived values (0.2413, not 0.24130000000000001).
#pragma once
#include <charconv>
#include <string>

namespace vgdr::coupling::detail {

inline std::string fmt(double v, int precision = 0) {
  char buf[32];
  const auto r = precision > 0 ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision)
                               : std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace vgdr::coupling::detail
