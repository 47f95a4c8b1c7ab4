// `vgdr sweep`: requests whose runs would share a folder are refused before anything is written, and
// the spread over seeds is reported as not measured (null, empty CSV field) with one seed.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;

std::string tiny_scenario() { return (fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml").string(); }

// The rows of a CSV file without its header, each split at the commas (empty fields kept).
std::vector<std::vector<std::string>> csv_rows(const fs::path& file) {
  std::istringstream in(read_text(file));
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> fields{""};
    for (char c : line) {
      if (c == ',') {
        fields.emplace_back();
      } else {
        fields.back() += c;
      }
    }
    rows.push_back(fields);
  }
  return rows;
}

// Runs `sweep <tiny> <flags> --out <tmp>/s` and expects a refusal naming `expected` with nothing written.
void expect_refused_before_anything_is_written(const std::string& flags, const std::string& expected) {
  TempDir tmp;
  const auto r = run_vgdr("sweep " + tiny_scenario() + " " + flags + " --quiet --out " + (tmp / "s").string());
  EXPECT_NE(r.exit_code, 0) << flags;
  EXPECT_NE(r.output.find(expected), std::string::npos) << flags << "\n" << r.output;
  EXPECT_TRUE(fs::is_empty(tmp.path())) << flags << ": nothing is written (no results or staging folder)";
}

TEST(SweepCli, RunsThatWouldShareAFolderAreRefusedBeforeAnythingIsWritten) {
  expect_refused_before_anything_is_written("--rpm 5,5", "--rpm 5 is given more than once");
  expect_refused_before_anything_is_written("--rpm 10,10 --seeds 3", "--rpm 10 is given more than once");
  // The folder tag is rpm%04.1f: 5 and 5.04 would both be ..._rpm05.0_seed5.
  expect_refused_before_anything_is_written("--rpm 5,10,5.04",
                                            "--rpm: 5 and 5.04 both give the run folder tag \"rpm05.0\"");
  expect_refused_before_anything_is_written("--rpm 15 --materials glass_beads,avicel_ph101,glass_beads",
                                            "--materials glass_beads is given more than once");
  expect_refused_before_anything_is_written("--rpm 15 --jobs -1", "--jobs");
}

TEST(SweepCli, OneSeedReportsTheSpreadAsNotMeasured) {
  TempDir tmp;
  const auto r = run_vgdr("sweep " + tiny_scenario() + " --rpm 5,10,15,20 --jobs 2 --quiet " +
                          "--set output.vtk_interval_s=0 --out " + (tmp / "s").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("avicel_ph101: flow index"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("n = 1 (spread between beds not measured)"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("+-"), std::string::npos) << r.output;

  const auto j = read_json(tmp / "s" / "sweep.json");
  EXPECT_EQ(j["seeds"].get<int>(), 1);
  const auto& m = j["materials"]["avicel_ph101"];
  ASSERT_TRUE(m["flow_index"].is_number()) << m.dump();
  EXPECT_TRUE(m["flow_index_sd"].is_null()) << m.dump();
  EXPECT_EQ(m["flow_index_seeds"].get<int>(), 1);
  // The 1.2 s records hold one 1 s block of the 1 Hz band edge: no record-length SE.
  EXPECT_TRUE(m["flow_index_record_se"].is_null()) << m.dump();
  ASSERT_EQ(m["speeds"].size(), 4u);
  for (const auto& s : m["speeds"]) {
    EXPECT_EQ(s["runs"].get<int>(), 1);
    EXPECT_TRUE(s["rsd_percent_mean"].is_number()) << s.dump();
    EXPECT_TRUE(s["rsd_percent_sd"].is_null()) << s.dump();
    EXPECT_TRUE(s["sd_sd"].is_null()) << s.dump();
  }
  const auto rows = csv_rows(tmp / "s" / "sweep.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 6u) << i;
    EXPECT_DOUBLE_EQ(std::stod(rows[i][1]), m["speeds"][i]["speed_rpm"].get<double>());
    EXPECT_DOUBLE_EQ(std::stod(rows[i][2]), m["speeds"][i]["rsd_percent_mean"].get<double>());
    EXPECT_EQ(rows[i][3], "") << "rsd_percent_sd not measured";
    EXPECT_EQ(rows[i][5], "") << "sd_sd not measured";
  }
}

TEST(SweepCli, TwoSeedsGiveAMeasuredSpread) {
  TempDir tmp;
  const auto r = run_vgdr("sweep " + tiny_scenario() + " --rpm 30 --seeds 2 --jobs 2 --quiet " +
                          "--set output.vtk_interval_s=0 --set run.record_duration_s=2 --out " + (tmp / "s").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(tmp / "s" / "sweep.json");
  EXPECT_EQ(j["seeds"].get<int>(), 2);
  const auto& m = j["materials"]["avicel_ph101"];
  EXPECT_TRUE(m["flow_index"].is_null());
  EXPECT_NE(m["flow_index_note"].get<std::string>().find("needs 5, 10, 15 and 20 rpm"), std::string::npos) << m.dump();
  ASSERT_EQ(m["speeds"].size(), 1u);
  const auto& s = m["speeds"][0];
  EXPECT_EQ(s["runs"].get<int>(), 2);
  ASSERT_TRUE(s["rsd_percent_sd"].is_number()) << s.dump();
  ASSERT_TRUE(s["sd_sd"].is_number()) << s.dump();
  EXPECT_TRUE(std::isfinite(s["rsd_percent_sd"].get<double>()));
  EXPECT_GE(s["rsd_percent_sd"].get<double>(), 0.0);
  // 2 s records hold two 1 s blocks: each run has a record-length SE, the speed their root sum square / 2.
  double se_sq = 0.0;
  for (const char* run : {"avicel_ph101_rpm30.0_seed5", "avicel_ph101_rpm30.0_seed6"}) {
    const auto summary = read_json(tmp / "s" / run / "summary.json");
    ASSERT_TRUE(summary["rsd_se_percent"].is_number()) << run;
    EXPECT_EQ(summary["rsd_se"]["blocks"].get<int>(), 2) << run;
    se_sq += std::pow(summary["rsd_se_percent"].get<double>(), 2);
  }
  ASSERT_TRUE(s["rsd_percent_record_se"].is_number()) << s.dump();
  EXPECT_NEAR(s["rsd_percent_record_se"].get<double>(), std::sqrt(se_sq) / 2.0, 1e-12);
  const auto rows = csv_rows(tmp / "s" / "sweep.csv");
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_EQ(rows[0].size(), 6u);
  EXPECT_DOUBLE_EQ(std::stod(rows[0][3]), s["rsd_percent_sd"].get<double>());
  EXPECT_DOUBLE_EQ(std::stod(rows[0][5]), s["sd_sd"].get<double>());
}

}  // namespace
}  // namespace vgdr::testing
