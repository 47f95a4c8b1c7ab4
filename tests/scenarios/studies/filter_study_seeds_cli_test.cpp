// `vgdr filter-study --seeds`: the runs per seed, the summary over seeds in the results folder, and
// the staged protocol (stopped with checkpoints, the report of the runs finished so far, a changed
// request refused, resumed to the end), on tests/data/tiny_gdr.toml (four tiny runs).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kTiny = fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml";

std::vector<std::string> lines_of(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(FilterStudySeeds, TwoSeedsStoppedReportedSoFarRefusedWhenChangedResumedAndSummarised) {
  TempDir tmp;
  const fs::path out = tmp / "fs";
  // 2.5 s records: every band of the default grid holds an FFT bin (0.4 Hz apart).
  const std::string args = "filter-study " + kTiny.string() +
                           " --no-controls --rpm 10,15 --jobs 2 --quiet --set run.record_duration_s=2.5 --out " +
                           out.string();
  const auto stopped = run_vgdr(args + " --seeds 2 --stop-at-s 0.4");
  ASSERT_EQ(stopped.exit_code, 3) << stopped.output;
  EXPECT_FALSE(fs::exists(out));
  const fs::path partial = tmp / ".fs.partial";
  EXPECT_TRUE(fs::exists(partial / "filter_study_request.json")) << stopped.output;
  EXPECT_FALSE(fs::is_empty(partial / "runs")) << "the stopped runs keep their checkpoints";
  // The report of the runs finished so far: none yet, then one (finished by hand, as the farm would).
  const std::string report = " --seeds 2 --report-finished " + (tmp / "so_far").string();
  const auto nothing = run_vgdr("filter-study " + kTiny.string() + " --no-controls --rpm 10,15 --quiet --seeds 2 "
                                "--report-finished " + (tmp / "x").string() + " --out " + (tmp / "elsewhere").string());
  EXPECT_NE(nothing.exit_code, 0);
  EXPECT_THAT(nothing.output, HasSubstr("no study to report on"));
  const auto none_yet = run_vgdr(args + report);
  EXPECT_NE(none_yet.exit_code, 0);
  EXPECT_THAT(none_yet.output, HasSubstr("none of the 4 runs in " + partial.string() + " has finished yet"));
  const auto one = run_vgdr("run --resume " + (partial / "runs" / "avicel_ph101_rpm10_seed5").string() + " --quiet");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const auto so_far = run_vgdr(args + report);
  ASSERT_EQ(so_far.exit_code, 0) << so_far.output;
  EXPECT_THAT(so_far.output, HasSubstr("report of the 1 finished runs of 4"));
  EXPECT_THAT(read_text(tmp / "so_far" / "seeds.md"), HasSubstr("| avicel_ph101 | 10 | 1 |"));
  EXPECT_FALSE(fs::exists(partial / "seeds.md")) << "the study's staging folder is only read";
  EXPECT_FALSE(fs::exists(out));
  const auto other = run_vgdr(args + " --seeds 3 --report-finished " + (tmp / "other").string());
  EXPECT_NE(other.exit_code, 0);
  EXPECT_THAT(other.output, HasSubstr("--report-finished " + (tmp / "other").string() + ": the filter study in"));
  EXPECT_FALSE(fs::exists(tmp / "other"));

  const auto changed = run_vgdr(args + " --seeds 3 --resume");
  EXPECT_NE(changed.exit_code, 0);
  EXPECT_THAT(changed.output, HasSubstr("seeds")) << changed.output;
  const auto done = run_vgdr(args + " --seeds 2 --resume");
  ASSERT_EQ(done.exit_code, 0) << done.output;
  for (const char* run : {"avicel_ph101_rpm10_seed5", "avicel_ph101_rpm10_seed6", "avicel_ph101_rpm15_seed5",
                          "avicel_ph101_rpm15_seed6"})
    EXPECT_TRUE(fs::exists(out / "runs" / run / "record.csv")) << run;
  // Once finished, the report again from its results folder (with this binary's analysis).
  const auto after = run_vgdr(args + " --seeds 2 --report-finished " + (tmp / "again").string());
  ASSERT_EQ(after.exit_code, 0) << after.output;
  EXPECT_THAT(after.output, HasSubstr("report of the 4 finished runs of 4"));
  EXPECT_EQ(read_text(tmp / "again" / "seed_groups.csv"), read_text(out / "seed_groups.csv"));
  const auto onto_itself = run_vgdr(args + " --seeds 2 --report-finished " + out.string());
  EXPECT_NE(onto_itself.exit_code, 0);
  EXPECT_THAT(onto_itself.output, HasSubstr("that is the study's own results folder"));
  EXPECT_TRUE(fs::exists(out / "runs" / "avicel_ph101_rpm10_seed5" / "record.csv")) << "the study is kept";
  // Two speeds x two filters, each over both seeds.
  const std::vector<std::string> groups = lines_of(out / "seed_groups.csv");
  ASSERT_EQ(groups.size(), 5u);
  EXPECT_EQ(groups[1].rfind("avicel_ph101,10,brickwall,2,", 0), 0u) << groups[1];
  EXPECT_EQ(groups[4].rfind("avicel_ph101,15,butterworth,2,", 0), 0u) << groups[4];
  const std::string md = read_text(out / "seeds.md");
  EXPECT_THAT(md, HasSubstr("## brickwall: the paper band and the best band per material and speed"));
  EXPECT_THAT(md, HasSubstr("| avicel_ph101 | 10 | 2 |"));
  EXPECT_THAT(md, HasSubstr("## The drum-locked lines in the paper band"));
  EXPECT_THAT(md, HasSubstr("no seed has all four flow-index speeds"));
  EXPECT_THAT(md, HasSubstr("4 runs, "));  // the cost section, from the runs' timing
  EXPECT_TRUE(fs::exists(out / "heatmap_rpm10_brickwall_score.dat"));
  EXPECT_TRUE(fs::exists(out / "heatmap_rpm15_butterworth_score.gp"));
  // The runs' labels carry their seeds.
  EXPECT_THAT(read_text(out / "runs.csv"), HasSubstr("avicel_ph101 15 rpm seed 6"));
}

// What the study keeps of each finished run in place of its record (filter_evaluation.json): a study
// folder holding only its request and its runs' summary.json and filter_evaluation.json (what
// docs/tools/study_snapshot.py keeps through the loss of a machine) resumes to the same report, bytes
// for bytes; a run with neither its record nor its evaluation is an error that says what to do.
TEST(FilterStudySeeds, AStudyWhoseRecordsAreGoneReportsTheSameFromItsRunsEvaluations) {
  TempDir tmp;
  const std::string args = "filter-study " + kTiny.string() + " --rpm 10 --jobs 2 --quiet --set run.record_duration_s=2.5";
  const auto done = run_vgdr(args + " --out " + (tmp / "fs").string());
  ASSERT_EQ(done.exit_code, 0) << done.output;
  const fs::path restored = tmp / ".restored.partial";
  fs::create_directories(restored);
  fs::copy_file(tmp / "fs" / "filter_study_request.json", restored / "filter_study_request.json");
  std::size_t runs = 0;
  for (const auto& run : fs::directory_iterator(tmp / "fs" / "runs")) {
    if (!run.is_directory()) continue;  // the runs' logs beside their folders
    ASSERT_TRUE(fs::exists(run.path() / "filter_evaluation.json")) << run.path();
    const fs::path to = restored / "runs" / run.path().filename();
    fs::create_directories(to);
    for (const char* kept : {"summary.json", "filter_evaluation.json"}) fs::copy_file(run.path() / kept, to / kept);
    ++runs;
  }
  EXPECT_EQ(runs, 3u) << "the tiny preset, the empty drum and the glass beads";
  const auto again = run_vgdr(args + " --resume --out " + (tmp / "restored").string());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_FALSE(fs::exists(tmp / "restored" / "runs" / "empty_drum_rpm10" / "record.csv")) << "nothing ran again";
  for (const char* file : {"seeds.md", "seed_groups.csv", "report.md", "runs.csv"})
    EXPECT_EQ(read_text(tmp / "restored" / file), read_text(tmp / "fs" / file)) << file;
  // Neither record nor evaluation: refused, naming the run and the way out.
  fs::remove(tmp / "restored" / "runs" / "glass_beads_rpm10" / "filter_evaluation.json");
  const auto lost = run_vgdr(args + " --out " + (tmp / "restored").string() + " --report-finished " +
                             (tmp / "so_far").string());
  EXPECT_NE(lost.exit_code, 0);
  EXPECT_THAT(lost.output, HasSubstr("glass_beads_rpm10 has finished but holds neither its record.csv"));
  EXPECT_THAT(lost.output, HasSubstr("delete the run's folder"));
}

}  // namespace
}  // namespace vgdr::testing
