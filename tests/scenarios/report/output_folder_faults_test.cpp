// A full or read-only output folder: `vgdr run` and `vgdr hopper` fail with a clear error naming the
// folder, an existing results folder stays as it was, and nothing half-written is left that looks
// complete (docs/reliability-faults.md, "Full or read-only output folder"). The file systems are a small tmpfs
// and a tmpfs remounted read-only, inside a private mount namespace (unshare -m) so that nothing is
// left mounted; where that is not permitted the test skips and the manual check in the document applies.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <sstream>
#include <string>
#include <utility>

#include "tests/scenarios/cli_test_util.h"
#include "tests/scenarios/hopper/tiny_hopper.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;

// `p` in single quotes for sh (built by appends: GCC 12 warns falsely on chains of operator+ here).
std::string quoted(const fs::path& p) {
  std::string q("'");
  q.append(p.string()).append("'");
  return q;
}

// Runs `script` with sh in a private mount namespace; its exit status (-1 if it could not start).
int in_mount_namespace(const TempDir& tmp, const std::string& script) {
  const fs::path file = tmp / "script.sh";
  write_text(file, script);
  std::ostringstream cmd;
  cmd << "unshare --mount --propagation private sh " << quoted(file) << " >" << quoted(tmp / "script.log") << " 2>&1";
  const int status = std::system(cmd.str().c_str());
  return status == -1 ? -1 : WEXITSTATUS(status);
}

// Exit status of a script whose mount failed: the test skips.
constexpr int kCannotMount = 97;

// A short tiny run (0.5 s record, band 2-5 Hz), no VTK.
constexpr const char* kShortRun =
    " --quiet --set run.record_duration_s=0.5 --set analysis.band_lo_hz=2 --set output.vtk_interval_s=0";

// The script's "key=value" line for key ("" when absent).
std::string report_value(const std::string& report, const std::string& key) {
  const std::string tag = key + "=";
  const auto at = report.find(tag);
  if (at == std::string::npos) return "";
  const auto end = report.find('\n', at);
  return report.substr(at + tag.size(), end - at - tag.size());
}

// Whether this process may make a private mount namespace (unshare -m needs CAP_SYS_ADMIN).
bool can_unshare_mounts() { return std::system("unshare --mount --propagation private true >/dev/null 2>&1") == 0; }

constexpr const char* kNoNamespace =
    "no private mount namespace here (unshare -m needs CAP_SYS_ADMIN); run the manual check of "
    "docs/reliability-faults.md instead";

TEST(OutputFolderFaults, FullAndReadOnlyFoldersFailClearlyAndLeaveTheExistingResultsUntouched) {
  if (!can_unshare_mounts()) GTEST_SKIP() << kNoNamespace;
  TempDir tmp;
  const fs::path scen = fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml";
  const fs::path good = tmp / "good";
  std::ostringstream make_good;
  make_good << "run " << scen.string() << kShortRun << " --out " << good.string();
  const auto made = run_vgdr(make_good.str());
  ASSERT_EQ(made.exit_code, 0) << made.output;

  // full: a tmpfs that holds the existing results folder and a quarter more, not a second one;
  // ro: a tmpfs with the existing results folder, remounted read-only.
  const fs::path full = tmp / "full", ro = tmp / "ro", report = tmp / "report.txt";
  fs::create_directories(full);
  fs::create_directories(ro);
  std::ostringstream sh;
  sh << "set -u\n"
     << "kb=$(du -sk " << quoted(good) << " | cut -f1)\n"
     << "mount -t tmpfs -o size=$((kb + kb / 4 + 64))k tmpfs " << quoted(full) << " || exit " << kCannotMount << "\n"
     << "mount -t tmpfs -o size=$((2 * kb + 64))k tmpfs " << quoted(ro) << " || exit " << kCannotMount << "\n"
     << "cp -a " << quoted(good) << " " << quoted(full / "res") << " || exit 98\n"
     << "cp -a " << quoted(good) << " " << quoted(ro / "res") << " || exit 98\n"
     << "mount -o remount,ro " << quoted(ro) << " || exit " << kCannotMount << "\n";
  for (const auto& [name, dir] : {std::pair<std::string, fs::path>{"full", full}, {"ro", ro}}) {
    sh << quoted(VGDR_BINARY) << " run " << quoted(scen) << kShortRun << " --out " << quoted(dir / "res") << " >"
       << quoted(tmp / (name + ".log")) << " 2>&1\n"
       << "echo " << name << "_exit=$? >>" << quoted(report) << "\n"
       << "diff -r " << quoted(good) << " " << quoted(dir / "res") << " >/dev/null 2>&1\n"
       << "echo " << name << "_diff=$? >>" << quoted(report) << "\n"
       << "echo " << name << "_entries=$(ls -A " << quoted(dir) << " | tr '\\n' ' ') >>" << quoted(report) << "\n";
  }
  const int status = in_mount_namespace(tmp, sh.str());
  if (status == kCannotMount) {
    GTEST_SKIP() << "cannot mount a tmpfs here (" << read_text(tmp / "script.log")
                 << "); run the manual check of docs/reliability-faults.md instead";
  }
  ASSERT_EQ(status, 0) << read_text(tmp / "script.log");
  const std::string r = read_text(report);
  for (const auto& [name, dir] : {std::pair<std::string, fs::path>{"full", full}, {"ro", ro}}) {
    const std::string log = read_text(tmp / (name + ".log"));
    EXPECT_NE(report_value(r, name + "_exit"), "0") << name << ": " << log;
    EXPECT_NE(log.find("vgdr: error: "), std::string::npos) << name << ": " << log;
    EXPECT_NE(log.find((dir / "res").string()), std::string::npos) << name << ": the error names the folder: " << log;
    EXPECT_EQ(report_value(r, name + "_diff"), "0") << name << ": the existing results folder changed";
    EXPECT_EQ(report_value(r, name + "_entries"), "res")
        << name << ": only the existing results folder is left, no staging folder or moved-aside copy";
  }
  // A full disk is a failed run (1); a read-only folder is refused before any work, as bad input (2).
  EXPECT_EQ(report_value(r, "full_exit"), "1");
  EXPECT_EQ(report_value(r, "ro_exit"), "2");
  const std::string full_log = read_text(tmp / "full.log"), ro_log = read_text(tmp / "ro.log");
  EXPECT_NE(full_log.find("No space left on device"), std::string::npos) << full_log;
  EXPECT_NE(full_log.find("an existing one is kept as it was"), std::string::npos) << full_log;
  EXPECT_NE(ro_log.find("Read-only file system"), std::string::npos) << ro_log;
}

// The hopper's results (discharge.csv, summary.json, the plots' data) are small: a disk with room for
// the existing folder and a quarter would take them, so here the tmpfs is filled to the last block
// (a filler file) and the very first write fails. Before its writers checked their files, this run
// exited 0 and replaced the existing folder with one of empty files (a hopper-matrix then counted the
// run finished and stopped at its empty summary.json).
TEST(OutputFolderFaults, AHopperRunIntoAFullFolderFailsAndLeavesTheExistingResultsUntouched) {
  if (!can_unshare_mounts()) GTEST_SKIP() << kNoNamespace;
  TempDir tmp;
  const fs::path scen = tiny_hopper(tmp), good = tmp / "good", full = tmp / "full", report = tmp / "report.txt";
  const auto made = run_vgdr("hopper " + scen.string() + " --quiet --out " + good.string());
  ASSERT_EQ(made.exit_code, 0) << made.output;
  fs::create_directories(full);
  std::ostringstream sh;
  sh << "set -u\n"
     << "kb=$(du -sk " << quoted(good) << " | cut -f1)\n"
     << "mount -t tmpfs -o size=$((kb + kb / 4 + 64))k tmpfs " << quoted(full) << " || exit " << kCannotMount << "\n"
     << "cp -a " << quoted(good) << " " << quoted(full / "res") << " || exit 98\n"
     << "dd if=/dev/zero of=" << quoted(full / "filler") << " bs=4k >/dev/null 2>&1\n"  // ends when full
     << quoted(VGDR_BINARY) << " hopper " << quoted(scen) << " --quiet --out " << quoted(full / "res") << " >"
     << quoted(tmp / "full.log") << " 2>&1\n"
     << "echo exit=$? >>" << quoted(report) << "\n"
     << "diff -r " << quoted(good) << " " << quoted(full / "res") << " >/dev/null 2>&1\n"
     << "echo diff=$? >>" << quoted(report) << "\n"
     << "echo entries=$(ls -A " << quoted(full) << " | tr '\\n' ' ') >>" << quoted(report) << "\n";
  const int status = in_mount_namespace(tmp, sh.str());
  if (status == kCannotMount) {
    GTEST_SKIP() << "cannot mount a tmpfs here (" << read_text(tmp / "script.log")
                 << "); run the manual check of docs/reliability-faults.md instead";
  }
  ASSERT_EQ(status, 0) << read_text(tmp / "script.log");
  const std::string r = read_text(report), log = read_text(tmp / "full.log");
  EXPECT_EQ(report_value(r, "exit"), "1") << "a failed hopper run: " << log;
  EXPECT_NE(log.find("vgdr: error: results folder '" + (full / "res").string() + "' not written (an existing one is kept "
                     "as it was)"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("No space left on device"), std::string::npos) << log;
  EXPECT_EQ(report_value(r, "diff"), "0") << "the existing results folder changed: " << log;
  EXPECT_EQ(report_value(r, "entries"), "filler res") << "no staging folder or moved-aside copy is left";
}

}  // namespace
}  // namespace vgdr::testing
