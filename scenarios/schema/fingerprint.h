// The 64-bit FNV-1a hash that names a file's or a text's bytes (header-only): the run farm compares
// binaries and scenario files between ranks with it, a run names its rig by it in record.csv.
#pragma once
#include <cstdint>
#include <string_view>

namespace vgdr::scenarios {

inline constexpr std::uint64_t kFnv1aOffsetBasis = 14695981039346656037ull;
inline constexpr std::uint64_t kFnv1aPrime = 1099511628211ull;

// The FNV-1a hash `h` continued over `bytes` (start with kFnv1aOffsetBasis).
inline std::uint64_t fnv1a_update(std::uint64_t h, std::string_view bytes) {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= kFnv1aPrime;
  }
  return h;
}

// The FNV-1a hash of `bytes`.
inline std::uint64_t fnv1a(std::string_view bytes) { return fnv1a_update(kFnv1aOffsetBasis, bytes); }

}  // namespace vgdr::scenarios
