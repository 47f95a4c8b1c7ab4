// A `vgdr run` whose --set items change the material names it as modified in its summary line and
// summary.json, and lists the items there.
#include <gtest/gtest.h>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;

TEST(RunCli, AMaterialChangedBySetIsNamedModifiedWithItsOverrides) {
  TempDir tmp;
  const std::string scen = (fs::path(VGDR_TEST_DATA_DIR) / "tiny_gdr.toml").string();
  const auto r = run_vgdr("run " + scen + " --quiet --set output.vtk_interval_s=0 --set material.mu_s_pp=0.45 "
                          "--set material.mu_d_pp=0.4 --out " + (tmp / "m").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("avicel_ph101 (modified: 2 keys) at 15 rpm: "), std::string::npos) << r.output;
  const auto s = read_json(tmp / "m" / "summary.json");
  EXPECT_EQ(s["material"]["name"], "avicel_ph101 (modified: 2 keys)");
  EXPECT_EQ(s["material"]["set_overrides"],
            nlohmann::json::array({"material.mu_s_pp=0.45", "material.mu_d_pp=0.4"}));
  EXPECT_DOUBLE_EQ(s["material"]["mu_s_pp"].get<double>(), 0.45);
}

}  // namespace
}  // namespace vgdr::testing
