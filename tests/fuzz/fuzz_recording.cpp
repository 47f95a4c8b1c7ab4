// libFuzzer entry point of the recording reader; tests/fuzz/recording_target.h says what it checks.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/recording_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)vgdr::fuzz::recording_one(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
