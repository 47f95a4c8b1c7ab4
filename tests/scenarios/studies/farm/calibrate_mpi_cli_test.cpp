// `mpirun -np 2 vgdr calibrate ...`: a calibration through the run farm over two real Open MPI ranks
// (oversubscribed on CI's two cores) on the tiny calibration bed, with the fewest runs the command
// allows (two K values x two speeds, one seed, no refined batch; ~15 s on 2 cores): it finishes, the
// preset it writes holds a K inside the design range, and calibration.json lists every run as
// finished (a folder with its summary, started once, some on the second rank).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;

#ifdef VGDR_MPIEXEC
TEST(CalibrateMpi, TwoRanksCalibrateATinyTargetAndFinishEveryRun) {
  TempDir tmp;
  const fs::path out = tmp / "cal";
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);  // the launcher refuses root without the two variables
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const double k_lo = 1.0, k_hi = 12.0;
  const std::string scenario = std::string(VGDR_TEST_DATA_DIR) + "/tiny_calibration.toml";
  // Targets inside what the tiny bed gives over K = 1..12 (measured: 0.6 -> 1.2 % at 5 rpm, 1.0 -> 3.5 %
  // at 10 rpm, seed 5), so the fit lies inside the range.
  const auto r = run_command(std::string(VGDR_MPIEXEC) + " --oversubscribe -np 2 " + VGDR_BINARY + " calibrate " +
                             scenario + " --target-rsd 5:0.9,10:2.2 --k-range " + std::to_string(k_lo) + ":" +
                             std::to_string(k_hi) + " --design-points 2 --refine-points 0 --seeds 1 --quiet --out " +
                             out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string preset = read_text(out / "calibrated_material.toml");
  const std::size_t at = preset.find("\nbond_number = ");
  ASSERT_NE(at, std::string::npos) << preset;
  const double K = std::stod(preset.substr(at + std::string("\nbond_number = ").size()));
  EXPECT_GE(K, k_lo) << preset;
  EXPECT_LE(K, k_hi) << preset;
  const auto j = read_json(out / "calibration.json");
  EXPECT_DOUBLE_EQ(j["fitted"]["bond_number"]["best"].get<double>(), K);
  ASSERT_EQ(j["runs"].size(), 4u) << j["runs"].dump();
  int on_second_rank = 0;
  for (const auto& run : j["runs"]) {
    const std::string name = run["run"].get<std::string>();
    EXPECT_TRUE(run["rsd_percent"].is_number() && std::isfinite(run["rsd_percent"].get<double>())) << run.dump();
    EXPECT_TRUE(fs::exists(out / name / "summary.json")) << name;
    // The farm's start line, once per run; the second rank ran some of them.
    const std::string log = read_text(out / (name + ".log"));
    const std::string start = "vgdr farm: run " + name + " started on rank ";
    EXPECT_EQ(log.rfind(start, 0), 0u) << log;
    EXPECT_EQ(log.find(start, 1), std::string::npos) << "started twice: " << log;
    on_second_rank += log.rfind(start + "1 ", 0) == 0;
  }
  EXPECT_GE(on_second_rank, 1) << "every run ran on rank 0";
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"].dump();
}
#endif

}  // namespace
}  // namespace vgdr::testing
