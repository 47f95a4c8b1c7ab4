// Scenario text must be UTF-8: checked before toml11 sees it (toml11 3.7 read out of bounds on a
// literal string with invalid UTF-8; the scenario fuzz target found it, tests/data/fuzz/scenario/).
#include <gtest/gtest.h>

#include <functional>

#include "scenarios/schema/scenario.h"
#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;
using scenarios::ScenarioError;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(TomlUtf8, TheFuzzFindingIsRefusedNamingFileLineAndByte) {
  const std::string file = std::string(VGDR_TEST_DATA_DIR) + "/fuzz/scenario/literal_string_invalid_utf8.toml";
  const std::string m = error_of([&] { scenarios::read_scenario(file); });
  EXPECT_NE(m.find(file + ":2: byte 139 is not valid UTF-8 (a TOML file must be UTF-8 text)"), std::string::npos) << m;
}

TEST(TomlUtf8, ValidUtf8IsReadAndInvalidIsRefusedInFilesAndSetItems) {
  TempDir tmp;
  const fs::path ok = tmp / "ok.toml";
  write_text(ok, "[run]\nname = 'Pr\xc3\xbc" "fung \xe2\x80\x93 15 rpm'\n");
  EXPECT_EQ(scenarios::read_scenario(ok).run.name, "Pr\xc3\xbc" "fung \xe2\x80\x93 15 rpm");
  const fs::path bad = tmp / "bad.toml";
  write_text(bad, "[run]\nspeed_rpm = 10\nname = 'a\xff'\n");
  EXPECT_NE(error_of([&] { scenarios::read_scenario(bad); }).find("bad.toml:3: byte 30 is not valid UTF-8"),
            std::string::npos);
  const std::string set = error_of([&] { scenarios::read_scenario(ok, {"run.name='b\xc3'"}); });
  EXPECT_NE(set.find("--set run.name='b\xc3'"), std::string::npos) << set;
  EXPECT_NE(set.find("is not valid UTF-8"), std::string::npos) << set;
}

}  // namespace
}  // namespace vgdr::testing
