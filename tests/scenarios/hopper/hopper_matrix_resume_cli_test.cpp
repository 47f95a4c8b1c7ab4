// `vgdr hopper-matrix --resume`: a matrix stopped by SIGTERM keeps its finished runs in
// ".<out>.partial", a changed request is refused, and the resumed matrix writes the tables of an
// uninterrupted one (tiny glass-bead hoppers, about a second per run).
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <string>
#include <thread>

#include "tests/scenarios/cli_test_util.h"
#include "tests/scenarios/hopper/tiny_hopper.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;


TEST(HopperMatrixResume, AStoppedMatrixKeepsItsFinishedRunsRefusesAChangedRequestAndResumesToTheSameTables) {
  TempDir tmp;
  const std::string grid = "hopper-matrix --materials glass_beads --angles 45,60,75 --orifices-in 0.75,1 --jobs 1 "
                           "--scenario " + tiny_hopper(tmp).string();
  const auto whole = run_vgdr(grid + " --quiet --out " + (tmp / "whole").string());
  ASSERT_EQ(whole.exit_code, 0) << whole.output;

  const fs::path out = tmp / "m", partial = tmp / ".m.partial", pid_file = tmp / "pid";
  CommandResult stopped;
  std::thread job([&] {
    stopped = run_command("sh -c '" + std::string(VGDR_BINARY) + " " + grid + " --quiet --out " + out.string() +
                          " & echo $! > " + pid_file.string() + "; wait $!'");
  });
  for (int i = 0; i < 6000 && !fs::exists(partial / "run_1" / "summary.json"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(partial / "run_1" / "summary.json")) << "run_1 never finished";
  ::kill(std::stoi(read_text(pid_file)), SIGTERM);
  job.join();
  ASSERT_EQ(stopped.exit_code, 1) << stopped.output;
  EXPECT_NE(stopped.output.find("--resume"), std::string::npos) << stopped.output;
  EXPECT_FALSE(fs::exists(out));
  ASSERT_TRUE(fs::exists(partial / "run_0" / "summary.json"));

  // A fresh matrix refuses the staging folder; a changed request is refused naming what changed; a
  // folder that cannot be made is refused. All three before any run, as bad input (2; a stopped or
  // failed matrix is 1).
  const auto fresh = run_vgdr(grid + " --quiet --out " + out.string());
  EXPECT_EQ(fresh.exit_code, 2) << fresh.output;
  EXPECT_NE(fresh.output.find(".m.partial"), std::string::npos) << fresh.output;
  const auto changed = run_vgdr(grid + " --seeds 2 --resume --quiet --out " + out.string());
  EXPECT_EQ(changed.exit_code, 2) << changed.output;
  EXPECT_NE(changed.output.find("seeds"), std::string::npos) << changed.output;
  write_text(tmp / "a_file", "not a folder");
  const auto refused = run_vgdr(grid + " --quiet --out " + (tmp / "a_file" / "m").string());
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("cannot create parent folder"), std::string::npos) << refused.output;

  const auto resumed = run_vgdr(grid + " --resume --out " + out.string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("run_0 finished already: kept"), std::string::npos) << resumed.output;
  EXPECT_NE(resumed.output.find("run_1 finished already: kept"), std::string::npos) << resumed.output;
  for (const char* f : {"regimes.csv", "cells.csv", "regimes.md"}) {
    EXPECT_FALSE(read_text(out / f).empty()) << f;
    EXPECT_EQ(read_text(out / f), read_text(tmp / "whole" / f)) << f;
  }
  EXPECT_FALSE(fs::exists(partial));
}

}  // namespace
}  // namespace vgdr::testing
