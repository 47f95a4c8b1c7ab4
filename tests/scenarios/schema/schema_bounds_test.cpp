// The cost bounds of the scenario schema: every duration, revolution count, rate and particle count
// has a finite upper bound, shown in the error and the reference; the schema refuses to declare such
// a key without one; a --set material change is reported as a modified material.
#include <gtest/gtest.h>

#include <stdexcept>

#include "scenarios/schema/scenario.h"
#include "scenarios/schema/schema.h"
#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;
using scenarios::read_scenario;
using scenarios::ScenarioError;

std::string error_of(const std::string& toml, const std::vector<std::string>& set = {}) {
  TempDir tmp;
  const fs::path f = tmp / "s.toml";
  write_text(f, toml);
  try {
    read_scenario(f, set);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioBounds, CostGrowingKeysRefuseValuesAboveTheirBoundNamingIt) {
  const struct {
    const char* toml;
    const char* key;
    const char* range;
  } cases[] = {
      {"[run]\nrecord_duration_s = 1e9\n", "run.record_duration_s", "(0, 14400] s"},
      {"[run]\nconditioning_revolutions = 1e6\n", "run.conditioning_revolutions", "[0, 1000] rev"},
      {"[bed]\nmax_settle_time_s = 1e5\n", "bed.max_settle_time_s", "(0.05, 14400] s"},
      {"[rig.adc]\nsample_rate_hz = 1e300\n", "rig.adc.sample_rate_hz", "(0, 1e+05] Hz"},
      {"[output]\ncheckpoint_interval_s = 1e7\n", "output.checkpoint_interval_s", "[0, 14400] s"},
      {"[analysis]\nn_peaks = 5000\n", "analysis.n_peaks", "[1, 1000]"},
  };
  for (const auto& c : cases) {
    const std::string m = error_of(c.toml);
    EXPECT_NE(m.find("s.toml:2: key '" + std::string(c.key) + "'"), std::string::npos) << m;
    EXPECT_NE(m.find(c.range), std::string::npos) << c.range << " in " << m;
  }
  // The same bound for a --set value, located at the flag.
  const std::string m = error_of("", {"run.record_duration_s=20000"});
  EXPECT_NE(m.find("--set run.record_duration_s=20000: key 'run.record_duration_s'"), std::string::npos) << m;
  EXPECT_NE(m.find("(0, 14400] s"), std::string::npos) << m;
}

TEST(ScenarioBounds, ABedOfTooManyParticlesAndATooLongRecordAreRefused) {
  const std::string bed = error_of("[bed]\ndiameter_m = 1e-5\nmin_diameter_m = 1e-5\n");
  EXPECT_NE(bed.find("s.toml:2: [bed] the fill needs about"), std::string::npos) << bed;
  EXPECT_NE(bed.find("more than the most a bed may hold, 1e+07"), std::string::npos) << bed;
  const std::string rec = error_of("[run]\nrecord_duration_s = 14400\n[rig.adc]\nsample_rate_hz = 1e4\n");
  EXPECT_NE(rec.find("s.toml:2: key 'run.record_duration_s'"), std::string::npos) << rec;
  EXPECT_NE(rec.find("makes 1.44e+08 samples; allowed: record_duration_s x sample_rate_hz <= 3e+07"),
            std::string::npos)
      << rec;
}

// A duration, revolution count or rate declared without a finite upper bound is a schema error (the
// reference generation binds every key, so a new key cannot forget its bound).
TEST(ScenarioBounds, TheSchemaRefusesACostGrowingKeyWithoutAnUpperBound) {
  std::vector<scenarios::FieldDoc> docs;
  scenarios::TableReader t(&docs, "run");
  double x = 1.0;
  EXPECT_THROW(t.number("duration_s", x, scenarios::Range::positive(), "s", ""), std::logic_error);
  EXPECT_THROW(t.number("turns", x, scenarios::Range::non_negative(), "rev", ""), std::logic_error);
  std::optional<double> f;
  EXPECT_THROW(t.optional_number("rate_hz", f, scenarios::Range::positive(), "Hz", ""), std::logic_error);
  EXPECT_NO_THROW(t.number("duration_s", x, scenarios::Range::positive_up_to(10.0), "s", ""));
  EXPECT_NO_THROW(t.number("stiffness_N_m", x, scenarios::Range::positive(), "N/m", ""));
  EXPECT_NO_THROW(scenarios::scenario_reference_markdown());
}

TEST(ScenarioBounds, TheReferenceStatesTheBounds) {
  const std::string md = scenarios::scenario_reference_markdown();
  EXPECT_NE(md.find("| `record_duration_s` | number | s | (0, 14400] |"), std::string::npos);
  EXPECT_NE(md.find("| `conditioning_revolutions` | number | rev | [0, 1000] |"), std::string::npos);
  EXPECT_NE(md.find("particle counts at most 1e+07"), std::string::npos);
}

TEST(ModifiedMaterial, SetItemsOnTheMaterialAreKeptAndNamedInTheLabel) {
  TempDir tmp;
  const fs::path f = tmp / "s.toml";
  write_text(f, "[material]\npreset = \"avicel_ph101\"\n[dem]\nallow_unsafe_timestep = true\n");
  const auto plain = read_scenario(f, {"run.seed=3"});
  EXPECT_TRUE(plain.material.set_overrides.empty());
  EXPECT_EQ(scenarios::material_label(plain.material), "avicel_ph101");
  const std::vector<std::string> set = {"material.mu_s_pp=0.4", "run.seed=3", " material.restitution=0.6"};
  const auto changed = read_scenario(f, set);
  EXPECT_EQ(changed.material.set_overrides, (std::vector<std::string>{set[0], set[2]}));
  EXPECT_EQ(scenarios::material_label(changed.material), "avicel_ph101 (modified: 2 keys)");
  scenarios::MaterialSpec one;
  one.name = "glass_beads";
  one.set_overrides = {"material.bond_number=1"};
  EXPECT_EQ(scenarios::material_label(one), "glass_beads (modified: 1 key)");
}

}  // namespace
}  // namespace vgdr::testing
