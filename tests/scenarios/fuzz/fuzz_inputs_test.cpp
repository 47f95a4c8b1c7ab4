// Replays the fuzz targets' seed corpus (tests/fuzz/corpus/TARGET) and every input a fuzzer found
// (tests/data/fuzz/TARGET, kept as regression tests) through the very functions the libFuzzer targets
// call (tests/fuzz/*_target.h): no crash, no sanitizer report, no NaN result, and every refusal names
// the input it refuses. docs/reliability.md lists the findings.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "tests/fuzz/recording_target.h"
#include "tests/fuzz/scenario_target.h"
#include "tests/fuzz/stl_target.h"
#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;

// The files of the seed corpus and the kept findings of `target`, sorted.
std::vector<fs::path> inputs_of(const std::string& target) {
  std::vector<fs::path> files;
  for (const fs::path& dir : {fs::path(VGDR_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / target,
                             fs::path(VGDR_TEST_DATA_DIR) / "fuzz" / target}) {
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Runs every input of `target` through `one`; each refusal must contain `source`. Returns the
// refusals by file name.
std::map<std::string, std::string> replay(const std::string& target, const std::function<std::string(std::string_view)>& one,
                                          const std::string& source) {
  const std::vector<fs::path> files = inputs_of(target);
  EXPECT_GT(files.size(), 3u) << "the seed corpus of " << target << " is missing";
  std::map<std::string, std::string> refusals;
  for (const fs::path& f : files) {
    const std::string refusal = one(read_text(f));
    if (refusal.empty()) continue;
    EXPECT_NE(refusal.find(source), std::string::npos) << f << ": " << refusal;
    refusals[f.filename().string()] = refusal;
  }
  return refusals;
}

TEST(FuzzInputs, RecordingReader) {
  const auto refusals = replay("recording", fuzz::recording_one, fuzz::kRecordingSource);
  // The recording: one sample of 1e308 N is refused, naming its line, not analysed to NaN.
  ASSERT_TRUE(refusals.count("absurd_sample.csv"));
  EXPECT_NE(refusals.at("absurd_sample.csv").find("fuzz.csv:102: load_N = 1e+308 must be in the plausible range"),
            std::string::npos)
      << refusals.at("absurd_sample.csv");
  EXPECT_FALSE(refusals.count("time_load_N.csv")) << refusals.at("time_load_N.csv");
}

TEST(FuzzInputs, StlReader) {
  const auto refusals = replay("stl", fuzz::stl_one, std::string("STL file '") + fuzz::kStlSource + "'");
  EXPECT_FALSE(refusals.count("cube_binary.stl")) << refusals.at("cube_binary.stl");
}

TEST(FuzzInputs, ScenarioReader) {
  const auto refusals = replay("scenario", fuzz::scenario_one, "fuzz.toml");
  EXPECT_FALSE(refusals.count("tiny_gdr.toml")) << refusals.at("tiny_gdr.toml");
  EXPECT_FALSE(refusals.count("hopper_flow.toml")) << refusals.at("hopper_flow.toml");
}

}  // namespace
}  // namespace vgdr::testing
