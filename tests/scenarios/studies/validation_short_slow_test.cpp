// Short versions of the validation scenarios of docs/validation.md ("Short validation tests"): the
// tiny 4 mm bed of tests/data/tiny_gdr.toml (about 285 grains, 9 cm drum, bench-scale rig) with a 3 s
// record and a 0.5-5 Hz band, two seeds per point. The thresholds keep a margin to what was measured
// on both seeds (values in the comments; Release build, 2026-12-14); the full-size studies are the
// documented commands of docs/validation.md.
#include <gtest/gtest.h>

#include <cmath>
#include <future>
#include <initializer_list>
#include <string>
#include <vector>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;

const std::string kShort =
    " --quiet --set output.vtk_interval_s=0 --set run.record_duration_s=3 --set analysis.band_lo_hz=0.5";

std::string tiny() { return (fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml").string(); }

// Joins the parts (appends: GCC 12 warns falsely on chains of std::string operator+).
std::string cat(std::initializer_list<std::string> parts) {
  std::string s;
  for (const auto& p : parts) s.append(p);
  return s;
}

// Runs the given vgdr command lines two at a time; their results in the same order.
std::vector<CommandResult> run_two_at_a_time(const std::vector<std::string>& commands) {
  std::vector<CommandResult> results;
  for (std::size_t i = 0; i < commands.size(); i += 2) {
    std::vector<std::future<CommandResult>> running;
    for (std::size_t k = i; k < std::min(i + 2, commands.size()); ++k) {
      running.push_back(std::async(std::launch::async, [&commands, k] { return run_vgdr(commands[k]); }));
    }
    for (auto& r : running) results.push_back(r.get());
  }
  return results;
}

// The same; fails the test for any non-zero exit.
void run_all(const std::vector<std::string>& commands) {
  const std::vector<CommandResult> results = run_two_at_a_time(commands);
  for (std::size_t k = 0; k < results.size(); ++k) {
    ASSERT_EQ(results[k].exit_code, 0) << commands[k] << "\n" << results[k].output;
  }
}

// SD of the band-passed load-cell signal [N] of a run.
double band_sd_N(const fs::path& run) { return read_json(run / "summary.json")["filtered"]["sd"].get<double>(); }

// K sweep (docs/validation.md, "Calibration of the Bond number"; full version: `vgdr bond-sweep
// scenarios/default.toml --bond-numbers 0,3,6,9,12,15`): without cohesion the bed slumps in small
// steps (continuous regime), with it in discrete avalanches whose size grows with K; the load-cell RSD
// and its in-band power grow with K; the empty drum and the cohesionless bed give far less in-band power.
TEST(ValidationShort, BondNumberSetsTheRegimeTheAvalancheSizeAndTheInBandPower) {
  TempDir tmp;
  std::vector<std::string> commands;
  for (const int seed : {1, 2}) {
    commands.push_back(cat({"bond-sweep ", tiny(), kShort, " --set run.seed=", std::to_string(seed),
                            " --bond-numbers 0,6,12 --jobs 2 --out ", (tmp / cat({"bs", std::to_string(seed)})).string()}));
  }
  run_all(commands);
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  run_all({cat({"run ", tiny(), kShort, " --kind empty_cylinder --out ", (tmp / "empty").string()})});
  ASSERT_FALSE(::testing::Test::HasFatalFailure());

  double rsd[3] = {0, 0, 0}, drop6 = 0.0, drop12 = 0.0;
  for (const int seed : {1, 2}) {
    const auto j = read_json(tmp / cat({"bs", std::to_string(seed)}) / "bond_sweep.json");
    ASSERT_EQ(j["runs"].size(), 3u);
    const auto& runs = j["runs"];
    // Regime by the mean COM-angle drop (BondRegimeRule: < 10 deg continuous, 10-45 deg discrete,
    // > 45 deg system-size). Measured drops (2026-12-23, the bed placed in the rig's start pose):
    // K = 0: 10.8 / 11.3 deg, K = 6: 20.9 / 23.2 deg, K = 12: 32.9 / 30.7 deg (seeds 1 / 2). The rule
    // was set on the default scale (1,080 x 3 mm), where the cohesionless bed slumps by 3.2-3.6 deg
    // (5 runs, with and without the start-up jolt; docs/reliability-faults.md); this 285-grain bed, a
    // few grains deep, slumps by about 11 deg and sits on the continuous/discrete boundary (with the
    // jolt that compacted it, 5-7 deg). So here K = 0 is checked by size, not by label: clearly smaller
    // than the discrete avalanches of K = 6 (below, and under 15 deg).
    const double d0 = runs[0]["avalanche_mean_drop_deg"], d6 = runs[1]["avalanche_mean_drop_deg"],
                 d12 = runs[2]["avalanche_mean_drop_deg"];
    EXPECT_LT(d0, 15.0) << "seed " << seed;
    EXPECT_EQ(runs[1]["regime"], "discrete avalanches") << "seed " << seed;
    EXPECT_NE(runs[2]["regime"], "continuous") << "seed " << seed;  // discrete or system-size
    EXPECT_GT(d6, 1.5 * d0) << "seed " << seed;
    EXPECT_GT(d12, d6) << "seed " << seed;
    drop6 += 0.5 * d6;
    drop12 += 0.5 * d12;
    for (int k = 0; k < 3; ++k) rsd[k] += 0.5 * runs[k]["rsd_percent"].get<double>();
  }
  // The avalanche size grows with K: 1.44x from K = 6 to 12 in the seed mean (1.57x / 1.32x per seed).
  EXPECT_GT(drop12, 1.2 * drop6);
  // RSD [%], mean of the seeds: measured 2.17 (K = 0), 3.54 (K = 6), 4.62 (K = 12).
  EXPECT_LT(rsd[0], 0.7 * rsd[1]);
  EXPECT_LT(rsd[0], 0.7 * rsd[2]);
  // The step from K = 6 to 12: 1.30x in the seed mean (1.28x / 1.33x per seed).
  EXPECT_GT(rsd[2], 1.1 * rsd[1]);
  // In-band power (SD^2) against the most cohesive bed, seed 1: the cohesionless bed 0.24 of it
  // (SD 3.04e-3 vs 6.16e-3 N), the empty drum 0.009 (SD 7.1e-4 N, g = 9.81).
  const double sd_cohesive = band_sd_N(tmp / "bs1" / "K012.0");
  const double sd_glass = band_sd_N(tmp / "bs1" / "K000.0");
  const double sd_empty = band_sd_N(tmp / "empty");
  EXPECT_LT(sd_glass * sd_glass, 0.4 * sd_cohesive * sd_cohesive);
  EXPECT_LT(sd_empty * sd_empty, 0.1 * sd_cohesive * sd_cohesive);
  EXPECT_LT(sd_empty, sd_glass);
}

// RSD rises with the drum speed (docs/validation.md, the flow-index sweeps: 5 -> 20 rpm roughly
// doubles it for every cohesive preset). Measured on the tiny bed (Avicel PH101): 2.81 / 2.39 % at
// 5 rpm, 4.61 / 4.65 % at 20 rpm (seeds 1 / 2).
TEST(ValidationShort, RsdRisesWithSpeed) {
  TempDir tmp;
  std::vector<std::string> commands;
  for (const int rpm : {5, 20}) {
    for (const int seed : {1, 2}) {
      commands.push_back(cat({"run ", tiny(), kShort, " --rpm ", std::to_string(rpm), " --seed ", std::to_string(seed),
                              " --out ", (tmp / cat({"r", std::to_string(rpm), "s", std::to_string(seed)})).string()}));
    }
  }
  run_all(commands);
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  const auto rsd = [&](int rpm) {
    double sum = 0.0;
    for (const int seed : {1, 2}) {
      sum += read_json(tmp / cat({"r", std::to_string(rpm), "s", std::to_string(seed)}) / "summary.json")["rsd_percent"]
                 .get<double>();
    }
    return 0.5 * sum;
  };
  EXPECT_GT(rsd(20), 1.3 * rsd(5)) << "5 rpm: " << rsd(5) << " %, 20 rpm: " << rsd(20) << " %";
}

// Wall slip (docs/validation.md, "Wall slip"): a bed on a frictionless drum wall is not carried up:
// it lags the turning drum, its kinetic energy stays far below that of rigid rotation with the drum,
// and the run says so on stderr and in summary.json. The same bed with the preset's wall friction is
// carried (ratio > 1) and gets no such warning. Measured (seed 5): 0.003 frictionless, 1.30 with the
// preset's mu_pw 0.5 / 0.4. The direct measure agrees: the particles touching the mantle turn at
// 0.001 x the drum's speed on the frictionless wall (every contact sliding) and at 0.66 x with friction
// (22 % of the contacts sliding).
TEST(ValidationShort, ABedOnAFrictionlessWallSlipsAndTheRunSaysSo) {
  TempDir tmp;
  const std::string slip = cat({"run ", tiny(), kShort, " --set material.mu_s_pw=0 --set material.mu_d_pw=0 --out ",
                                (tmp / "slip").string()});
  const std::string carried = cat({"run ", tiny(), kShort, " --out ", (tmp / "carried").string()});
  const std::vector<CommandResult> results = run_two_at_a_time({slip, carried});
  const CommandResult& rs = results[0];
  const CommandResult& rc = results[1];
  ASSERT_EQ(rs.exit_code, 0) << rs.output;
  ASSERT_EQ(rc.exit_code, 0) << rc.output;
  const auto truth_slip = read_json(tmp / "slip" / "summary.json")["truth"];
  const auto truth_carried = read_json(tmp / "carried" / "summary.json")["truth"];
  EXPECT_LT(truth_slip["kinetic_energy_over_solid_body"].get<double>(), 0.5);
  EXPECT_GT(truth_carried["kinetic_energy_over_solid_body"].get<double>(), 1.0);
  EXPECT_NE(rs.output.find("the bed slips on the drum wall"), std::string::npos) << rs.output;
  EXPECT_EQ(rc.output.find("the bed slips on the drum wall"), std::string::npos) << rc.output;
  EXPECT_LT(std::abs(truth_slip["wall_layer_speed_over_drum"].get<double>()), 0.1);
  EXPECT_GT(truth_slip["wall_layer_sliding_fraction"].get<double>(), 0.99);
  EXPECT_GT(truth_carried["wall_layer_speed_over_drum"].get<double>(), 0.6);
  EXPECT_LT(truth_carried["wall_layer_sliding_fraction"].get<double>(), 0.3);
  EXPECT_NE(rs.output.find("the bed slides on the drum wall"), std::string::npos) << rs.output;
  EXPECT_EQ(rc.output.find("the bed slides on the drum wall"), std::string::npos) << rc.output;
}

}  // namespace
}  // namespace vgdr::testing
