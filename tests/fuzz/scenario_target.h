// What the scenario fuzz target does with one input, written once: its libFuzzer entry point
// (tests/fuzz/fuzz_scenario.cpp) and the regression test that replays every kept input
// (tests/scenarios/fuzz/fuzz_inputs_test.cpp) call this same function. It returns the reader's refusal
// message for an input it refuses (every refusal must be a std::exception naming the input), or ""
// for an input it accepts; anything else (a crash, a sanitizer report, an abort) is a finding.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "scenarios/schema/hopper_schema.h"
#include "scenarios/schema/scenario.h"

namespace vgdr::fuzz {

// The scenario reader (TOML, presets, schema, every cross-field check) on `text` written to a file
// in this process's own temporary folder: read_scenario, or load_hopper_scenario for a [hopper] file.
inline std::string scenario_one(std::string_view text) {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("vgdr-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::filesystem::path file = dir / "fuzz.toml";
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
  }
  try {
    const toml::value root = scenarios::parse_toml_file(file.string());
    if (root.is_table() && root.contains("hopper")) {
      (void)scenarios::load_hopper_scenario(file);
    } else {
      (void)scenarios::scenario_values_text(scenarios::read_scenario(file));
    }
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace vgdr::fuzz
