// Atomic results folders and checked file writes (scenarios/report/results_dir.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "tests/scenarios/cli_test_util.h"
#include "scenarios/report/results_dir.h"

namespace vgdr::scenarios {
namespace {
namespace fs = std::filesystem;
using vgdr::testing::read_text;
using vgdr::testing::TempDir;
using vgdr::testing::write_text;

TEST(ResultsDir, CommitReplacesTheOldResultsAndAnAbandonedOneLeavesThemUntouched) {
  TempDir tmp;
  {
    ResultsDir out(tmp / "r");
    write_text(out.path("a.txt"), "first");
    EXPECT_FALSE(fs::exists(tmp / "r")) << "nothing appears before commit()";
    out.commit();
  }
  EXPECT_EQ(read_text(tmp / "r" / "a.txt"), "first");
  {
    ResultsDir out(tmp / "r");
    write_text(out.path("a.txt"), "second, never committed");
  }
  EXPECT_EQ(read_text(tmp / "r" / "a.txt"), "first");
  {
    ResultsDir out(tmp / "r");
    write_text(out.path("b.txt"), "third");
    out.commit();
  }
  EXPECT_FALSE(fs::exists(tmp / "r" / "a.txt")) << "the old folder is replaced, not merged";
  EXPECT_EQ(read_text(tmp / "r" / "b.txt"), "third");
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(tmp.path())) ++entries;
  EXPECT_EQ(entries, 1u) << "no staging or old folders left beside the results";
}

TEST(ResultsDir, TrailingSeparatorNamesTheFolderItself) {
  TempDir tmp;
  for (int round = 0; round < 2; ++round) {  // the second commit replaces an existing folder
    ResultsDir out(tmp.path() / "r" / "");
    EXPECT_EQ(out.final_dir().filename(), "r");
    EXPECT_EQ(out.staging_dir().parent_path(), fs::absolute(tmp.path()));
    write_text(out.path("a.txt"), "x");
    out.commit();
    EXPECT_EQ(read_text(tmp / "r" / "a.txt"), "x");
  }
  EXPECT_EQ(partial_dir_for(tmp.path() / "r" / ""), partial_dir_for(tmp.path() / "r"));
}

// Both writers, for a write that fails at once (64 KiB) and one that fails only at the final flush
// (one byte, still in the stream's buffer when the writer returns).
TEST(CheckedWrite, AFailedWriteIsAnErrorNamingTheFileAndTheCause) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  using Writer = void (*)(const fs::path&, const std::function<void(std::ostream&)>&);
  for (const auto& [name, writer] : {std::pair<const char*, Writer>{"write_staged_file", write_staged_file},
                                     {"write_checked_file", write_checked_file}}) {
    for (const std::size_t bytes : {std::size_t{1}, std::size_t{1} << 16}) {
      try {
        writer("/dev/full", [&](std::ostream& o) { o << std::string(bytes, 'x'); });
        ADD_FAILURE() << name << ": a write of " << bytes << " bytes to a full device did not throw";
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << name << ": " << e.what();
        EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << name << ": " << e.what();
      }
    }
  }
}

// A run started again or resumed after a kill removes the staging folders the killed ones left beside
// its results folder, not its own, not another results folder's, not the results.
TEST(ResultsDir, AbandonedStagingFoldersOfOneResultsFolderAreRemoved) {
  TempDir tmp;
  for (const char* d : {".r.tmp-11-22", ".r.tmp-33-44", ".r.tmp-55-66", ".rr.tmp-11-22", "r", ".r.partial"}) {
    fs::create_directories(tmp / d);
  }
  write_text(tmp / ".r.tmp-11-22" / "record.csv", "half");
  remove_abandoned_staging_folders(tmp / "r", tmp / ".r.tmp-55-66");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(tmp.path())) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{".r.partial", ".r.tmp-55-66", ".rr.tmp-11-22", "r"}));
}

TEST(CheckedWrite, WritesAndAtomicWriteLeavesNoTemporaryOnFailure) {
  TempDir tmp;
  write_checked_file(tmp / "c.bin", [](std::ostream& o) { o << "checked"; });
  EXPECT_EQ(read_text(tmp / "c.bin"), "checked");
  write_file_atomically(tmp / "a.txt", "atomic");
  EXPECT_EQ(read_text(tmp / "a.txt"), "atomic");
  EXPECT_THROW(write_file_atomically(tmp / "missing" / "a.txt", "x"), std::runtime_error);
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(tmp.path())) ++entries;
  EXPECT_EQ(entries, 2u);
  EXPECT_THROW(sync_path(tmp / "missing"), std::runtime_error);
}

}  // namespace
}  // namespace vgdr::scenarios
