// Every numeric flag of every subcommand refuses nan and inf (and negative counts, and values above
// the cost bounds) naming the flag: the checks (scenarios/cli/flag_checks.h) and the vgdr command.
#include "scenarios/cli/flag_checks.h"

#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;
using scenarios::add_numeric_flag_checks;
using scenarios::check_flag_value;

TEST(FlagChecks, NonFiniteNegativeCountsAndBoundsAreRefused) {
  EXPECT_EQ(check_flag_value("2.5", "FLOAT", nullptr), "");
  EXPECT_EQ(check_flag_value("inf", "FLOAT", nullptr), "value inf must be a finite number");
  EXPECT_EQ(check_flag_value("-inf", "FLOAT", nullptr), "value -inf must be a finite number");
  EXPECT_EQ(check_flag_value("nan", "FLOAT", nullptr), "value nan must be a finite number");
  EXPECT_EQ(check_flag_value("-1", "UINT", nullptr), "value -1 must be >= 0");
  EXPECT_EQ(check_flag_value("inf", "TEXT", nullptr), "");  // a name, not a number
  const scenarios::FlagBound bound{"demo-recording", "--duration-s", 0.0, 100.0, "s"};
  EXPECT_EQ(check_flag_value("1e9", "FLOAT", &bound), "value 1e9 must be in [0, 100] s");
  EXPECT_EQ(check_flag_value("100", "FLOAT", &bound), "");
}

TEST(FlagChecks, EveryNumericOptionOfEverySubcommandGetsThem) {
  CLI::App app;
  auto* sub = app.add_subcommand("demo-recording");
  double x = 0.0;
  std::optional<double> maybe;
  std::vector<double> list;
  std::size_t count = 0;
  sub->add_option("--x", x);
  sub->add_option("--maybe", maybe);
  sub->add_option("--list", list)->delimiter(',');
  sub->add_option("--count", count);
  sub->add_option("--duration-s", x);
  add_numeric_flag_checks(app);
  const auto refusal = [&](std::vector<std::string> args) -> std::string {
    std::vector<const char*> argv = {"vgdr", "demo-recording"};
    for (const auto& a : args) argv.push_back(a.c_str());
    try {
      app.parse(static_cast<int>(argv.size()), argv.data());
    } catch (const CLI::ParseError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refusal({"--x", "1.5", "--list", "1,2", "--count", "3", "--duration-s", "60"}), "");
  EXPECT_EQ(refusal({"--x", "inf"}), "--x: value inf must be a finite number");
  EXPECT_EQ(refusal({"--maybe", "nan"}), "--maybe: value nan must be a finite number");
  EXPECT_EQ(refusal({"--list", "1,nan,3"}), "--list: value nan must be a finite number");
  EXPECT_EQ(refusal({"--count", "-1"}), "--count: value -1 must be >= 0");
  EXPECT_EQ(refusal({"--duration-s", "1e9"}), "--duration-s: value 1e9 must be in [0, 14400] s");
}

// The vgdr command: one numeric flag of each subcommand given inf or nan, refused before any work
// with the flag named (exit code 2 or CLI11's parse error code, never 0).
TEST(FlagChecks, TheVgdrCommandRefusesNonFiniteFlagsOfEverySubcommand) {
  TempDir tmp;
  const std::string scen = (fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml").string();
  const std::string rec = (tmp / "rec.csv").string();
  ASSERT_EQ(run_vgdr("demo-recording " + rec + " --duration-s 20").exit_code, 0);
  const struct {
    std::string args;
    std::string flag;
  } cases[] = {
      {"analyze " + rec + " --bed-mass-kg inf", "--bed-mass-kg"},
      {"analyze " + rec + " --max-abs-load nan", "--max-abs-load"},
      {"analyze " + rec + " --peaks -1", "--peaks"},
      {"flow-index " + rec + " --rpm 5,nan", "--rpm"},
      {"demo-recording " + (tmp / "d.csv").string() + " --rpm inf", "--rpm"},
      {"demo-recording " + (tmp / "d.csv").string() + " --duration-s 1e9", "--duration-s"},
      {"run " + scen + " --rpm inf", "--rpm"},
      {"run " + scen + " --stop-at-s nan", "--stop-at-s"},
      {"sweep " + scen + " --rpm 5,inf", "--rpm"},
      {"sweep " + scen + " --seeds 100000", "--seeds"},
      {"bond-sweep " + scen + " --bond-numbers 1,nan", "--bond-numbers"},
      {"filter-study " + scen + " --vibration-scale inf", "--vibration-scale"},
      {"filter-study " + scen + " --frame-mode-hz nan", "--frame-mode-hz"},
      {"hopper-matrix --angles 45,inf", "--angles"},
      {"hopper-matrix --orifices-in nan", "--orifices-in"},
  };
  for (const auto& c : cases) {
    const bool has_out = !c.args.starts_with("demo-recording");
    const auto r = run_vgdr(c.args + (has_out ? " --out " + (tmp / "out").string() : std::string()));
    EXPECT_NE(r.exit_code, 0) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.flag + ": value "), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(tmp / "out")) << c.args;
  }
}

}  // namespace
}  // namespace vgdr::testing
