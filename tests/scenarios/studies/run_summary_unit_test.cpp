// RunSummary (scenarios/studies/run_summary.h): a finished run's summary.json as the studies read it.
// Its numbers and strings are read by key path; a missing, null, non-numeric or damaged entry is an
// error that names the file and the key, and an optional entry that is absent or null is nothing.
#include "scenarios/studies/run_summary.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::scenarios {
namespace {
namespace fs = std::filesystem;

const char* const kSummary = R"({
  "rsd_percent": 4.25, "rsd_se_percent": null, "signal_unit": "N",
  "bed": {"particles": 1080, "dilation_percent": 12.5},
  "timing": {"simulation_cpu_time_s": 812.0},
  "material": "regular_lactose"
})";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(RunSummary, ReadsNumbersAndStringsByKeyPath) {
  const RunSummary s(kSummary, "runs/a/summary.json");
  EXPECT_EQ(s.number({"rsd_percent"}), 4.25);
  EXPECT_EQ(s.number({"bed", "dilation_percent"}), 12.5);
  EXPECT_EQ(s.number({"bed", "particles"}), 1080.0);
  EXPECT_EQ(s.text({"signal_unit"}), "N");
  EXPECT_EQ(s.optional_number({"timing", "simulation_cpu_time_s"}), 812.0);
  EXPECT_TRUE(s.has({"bed"}));
  EXPECT_FALSE(s.has({"rig"}));
}

TEST(RunSummary, AnAbsentOrNullOptionalEntryIsNothing) {
  const RunSummary s(kSummary, "runs/a/summary.json");
  EXPECT_FALSE(s.optional_number({"rsd_se_percent"}).has_value());             // null by design
  EXPECT_FALSE(s.optional_number({"timing", "simulation_wall_time_s"}).has_value());  // older summaries
  EXPECT_FALSE(s.optional_number({"rig", "mode_frequency_hz"}).has_value());   // a parent absent
  EXPECT_FALSE(s.has({"rsd_se_percent"}));
}

TEST(RunSummary, AMissingOrWrongEntryNamesTheFileAndTheKey) {
  const RunSummary s(kSummary, "runs/a/summary.json");
  EXPECT_EQ(error_of([&] { s.number({"rig", "mode_frequency_hz"}); }),
            "runs/a/summary.json: rig.mode_frequency_hz: missing");
  EXPECT_EQ(error_of([&] { s.number({"rsd_se_percent"}); }), "runs/a/summary.json: rsd_se_percent: missing");
  EXPECT_EQ(error_of([&] { s.number({"material"}); }),
            "runs/a/summary.json: material: not a number (\"regular_lactose\")");
  EXPECT_EQ(error_of([&] { s.optional_number({"material"}); }),
            "runs/a/summary.json: material: not a number (\"regular_lactose\")");
  EXPECT_EQ(error_of([&] { s.number({"material", "x"}); }), "runs/a/summary.json: material.x: missing");
  EXPECT_EQ(error_of([&] { s.text({"rsd_percent"}); }), "runs/a/summary.json: rsd_percent: not a string (4.25)");
}

TEST(RunSummary, ADamagedOrAbsentFileIsAnErrorNamingIt) {
  const testing::TempDir tmp;
  const fs::path& dir = tmp.path();
  EXPECT_EQ(error_of([&] { RunSummary::read(dir); }), (dir / "summary.json").string() + ": cannot be read");
  testing::write_text(dir / "summary.json", R"({"rsd_percent": 4.2, "bed": {"dil)");  // cut off mid-write
  const std::string truncated = error_of([&] { RunSummary::read(dir); });
  EXPECT_EQ(truncated.rfind((dir / "summary.json").string() + ": not valid JSON (", 0), 0u) << truncated;
  EXPECT_NE(truncated.find("--resume"), std::string::npos) << truncated;
  testing::write_text(dir / "summary.json", R"({"rsd_percent": 1e999})");  // beyond double
  EXPECT_EQ(error_of([&] { RunSummary::read(dir); }).rfind((dir / "summary.json").string() + ": not valid JSON (", 0), 0u);
  testing::write_text(dir / "summary.json", "[1, 2]");
  EXPECT_EQ(error_of([&] { RunSummary::read(dir); }), (dir / "summary.json").string() + ": not a JSON object");
  testing::write_text(dir / "summary.json", kSummary);
  EXPECT_EQ(RunSummary::read(dir).number({"rsd_percent"}), 4.25);
  EXPECT_EQ(RunSummary::read(dir).file(), dir / "summary.json");
}

}  // namespace
}  // namespace vgdr::scenarios
