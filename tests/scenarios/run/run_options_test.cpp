// RunOptions for a caller in the same process (the Python module): the progress callback, the stop
// request (with a checkpoint when the run checkpoints), the final bed and record, on the tiny coupled
// scenario.
#include "scenarios/run/run_command.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <vector>

#include "dsp/recording.h"
#include "scenarios/run/drum_bed.h"
#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;
using scenarios::RunOptions;

const fs::path kTiny = fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml";

TEST(RunOptions, ProgressReachesTheEndAndTheFinalBedAndRecordAreTheFiles) {
  TempDir tmp;
  const scenarios::Scenario sc = scenarios::read_scenario(kTiny, {"output.vtk_interval_s=0"});
  RunOptions o;
  o.quiet = true;
  std::vector<double> times;
  double end_s = 0.0;
  o.progress = [&](double t, double end) {
    times.push_back(t);
    end_s = end;
  };
  particles::ParticleState bed;
  o.final_particles = &bed;
  dsp::Recording record;
  o.final_record = &record;
  ASSERT_EQ(scenarios::run_scenario(sc, tmp / "res", o), 0);
  dsp::write_recording_csv(tmp / "again.csv", record);
  EXPECT_EQ(read_text(tmp / "again.csv"), read_text(tmp / "res" / "record.csv"));
  ASSERT_GE(times.size(), 2u);
  for (std::size_t i = 1; i < times.size(); ++i) EXPECT_GT(times[i], times[i - 1]);
  EXPECT_DOUBLE_EQ(times.back(), end_s);
  const scenarios::DrumBed file = scenarios::read_drum_bed_csv(tmp / "res" / "bed_final.csv");
  ASSERT_EQ(bed.size(), file.grains.size());
  constexpr double kFileDigits = 1e-9;  // bed_final.csv has 10 significant digits
  for (std::size_t i = 0; i < bed.size(); ++i) {
    EXPECT_NEAR(bed.x[i], file.grains[i].x_m, kFileDigits * std::abs(bed.x[i]) + 1e-15);
    EXPECT_NEAR(bed.radius[i], file.grains[i].radius_m, kFileDigits * bed.radius[i]);
  }
}

// Stops at the first progress call: exit code kRunInterruptedExitCode and no results folder; a
// checkpoint only when the run checkpoints.
void expect_stop(const std::vector<std::string>& set, bool checkpoint_expected) {
  TempDir tmp;
  const scenarios::Scenario sc = scenarios::read_scenario(kTiny, set);
  RunOptions o;
  o.quiet = true;
  std::atomic<bool> stop{false};
  o.stop_requested = &stop;
  o.progress = [&](double, double) { stop = true; };
  EXPECT_EQ(scenarios::run_scenario(sc, tmp / "res", o), scenarios::kRunInterruptedExitCode);
  EXPECT_FALSE(fs::exists(tmp / "res"));
  EXPECT_EQ(fs::exists(scenarios::checkpoint_folder(tmp / "res") / "run.json"), checkpoint_expected);
}

TEST(RunOptions, AStopRequestStopsTheRunWithACheckpointWhenItCheckpoints) {
  expect_stop({"output.checkpoint_interval_s=10"}, true);
  expect_stop({}, false);
}

}  // namespace
}  // namespace vgdr::testing
