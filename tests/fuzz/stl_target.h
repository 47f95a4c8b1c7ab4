// What the STL (particles::parse_stl) fuzz target does with one input, written once: its libFuzzer entry point
// (tests/fuzz/fuzz_stl.cpp) and the regression test that replays every kept input
// (tests/scenarios/fuzz/fuzz_inputs_test.cpp) call this same function. It returns the reader's refusal
// message for an input it refuses (every refusal must be a std::exception naming the input), or ""
// for an input it accepts; anything else (a crash, a sanitizer report, an abort) is a finding.
#pragma once
#include <string>
#include <string_view>

#include "particles/mesh.h"

namespace vgdr::fuzz {

inline constexpr const char* kStlSource = "fuzz.stl";

// The STL reader (particles::parse_stl) on `bytes`, with and without welding.
inline std::string stl_one(std::string_view bytes) {
  std::string refusal;
  for (double weld_m : {1e-7, 0.0}) {
    particles::StlLoadOptions options;
    options.weld_tolerance_m = weld_m;
    try {
      (void)particles::parse_stl(bytes, kStlSource, options);
    } catch (const std::exception& e) {
      refusal = e.what();
    }
  }
  return refusal;
}

}  // namespace vgdr::fuzz
