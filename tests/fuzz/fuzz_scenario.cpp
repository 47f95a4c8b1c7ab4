// libFuzzer entry point of the scenario reader; tests/fuzz/scenario_target.h says what it checks.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/scenario_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)vgdr::fuzz::scenario_one(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
