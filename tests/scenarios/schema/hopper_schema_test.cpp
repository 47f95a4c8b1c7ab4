// The [hopper] schema: bad values rejected naming file, key and range (by the binder and by
// validate, with the same ranges), the flat-bottom and drum-bed cross-field checks, the enums and the
// SI geometry at the boundary, the example scenario.
#include "scenarios/schema/hopper_schema.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

namespace vgdr::scenarios {
namespace {
namespace fs = std::filesystem;
namespace ph = particles::hopper;

fs::path write_scenario(const std::string& hopper_lines) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("vgdr-hopper-" + std::to_string(rd()));
  fs::create_directories(dir);
  const fs::path f = dir / "h.toml";
  std::ofstream(f) << "[hopper]\n" << hopper_lines << "\n[material]\npreset = \"glass_beads\"\n";
  return f;
}

void expect_rejected(const std::string& lines, const std::string& key) {
  const fs::path f = write_scenario(lines);
  try {
    (void)load_hopper_scenario(f);
    ADD_FAILURE() << "accepted: " << lines;
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("h.toml"), std::string::npos) << e.what();
  }
  fs::remove_all(f.parent_path());
}

TEST(HopperInchRule, SimilarityKeepsTheOrificeInMetres) {
  // 3 mm grains: one inch is 25.4 / 3 = 8.47 grain diameters, so 0.5 in -> D = 12.7 mm = 4.23 d.
  EXPECT_NEAR(similarity_diameters_per_inch(3e-3), 8.4666666666666667, 1e-12);
  EXPECT_NEAR(0.5 * similarity_diameters_per_inch(3e-3) * 3e-3, 0.5 * 0.0254, 1e-15);
  // Halving the grain doubles D/d: the orifice stays 1 in. in metres (K d, the cohesive length, is kept).
  EXPECT_NEAR(similarity_diameters_per_inch(1.5e-3), 2.0 * similarity_diameters_per_inch(3e-3), 1e-12);
  EXPECT_THROW((void)similarity_diameters_per_inch(0.0), std::invalid_argument);
}

TEST(HopperScenarioFile, BadValuesNameTheKey) {
  expect_rejected("wall_angle_deg = 95.0", "hopper.wall_angle_deg");
  expect_rejected("orifice_over_d = -1.0", "hopper.orifice_over_d");
  expect_rejected("orifice_over_d = 10.0\ntop_diameter_over_d = 11.0", "hopper.top_diameter_over_d");
  expect_rejected("vibration_amplitude_m = 1e-4", "hopper.vibration_frequency_Hz");
  expect_rejected("orifce_over_d = 6.0", "orifce_over_d");
}

TEST(HopperScenarioFile, ExampleScenarioLoads) {
  const HopperScenario s = load_hopper_scenario(fs::path(VGDR_SOURCE_DIR) / "scenarios" / "hopper_flow.toml");
  EXPECT_EQ(s.material.name, "glass_beads");
  EXPECT_DOUBLE_EQ(s.hopper.orifice_over_d, 6.0);
}

TEST(HopperSchema, ValidateUsesTheBindersRanges) {
  // The same value is rejected from a file (binder) and from code (validate), naming the same range.
  const fs::path f = write_scenario("removal_depth_over_d = 101.0");
  std::string from_file;
  try {
    (void)load_hopper_scenario(f);
  } catch (const ScenarioError& e) {
    from_file = e.what();
  }
  fs::remove_all(f.parent_path());
  EXPECT_NE(from_file.find("[1, 100]"), std::string::npos) << from_file;
  HopperSpec h;
  h.removal_depth_over_d = 101.0;
  try {
    validate(h);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hopper.removal_depth_over_d = 101 is outside the allowed range [1, 100]"),
              std::string::npos)
        << e.what();
  }
  h = HopperSpec{};
  h.empty_fraction = 1.0;  // open interval (0, 1)
  EXPECT_THROW(validate(h), std::invalid_argument);
  h = HopperSpec{};
  h.max_particles = -1;
  EXPECT_THROW(validate(h), std::invalid_argument);
  EXPECT_NO_THROW(validate(HopperSpec{}));
}

TEST(HopperSchema, EnumsAndGeometryAtTheBoundary) {
  HopperSpec h;
  h.wall_angle_deg = 60.0;
  h.particle_diameter_m = 2e-3;
  h.orifice_over_d = 5.0;
  h.top_diameter_over_d = 15.0;
  h.bin_height_over_d = 3.0;
  h.removal_depth_over_d = 4.0;
  EXPECT_EQ(vessel_kind(h), ph::VesselKind::cone);
  EXPECT_EQ(fill_kind(h), ph::FillKind::lattice);
  const ph::HopperGeometry g = hopper_geometry(h);
  EXPECT_DOUBLE_EQ(g.orifice_diameter_m(), 0.01);
  EXPECT_DOUBLE_EQ(g.top_diameter_m(), 0.03);
  EXPECT_DOUBLE_EQ(g.bin_height_m(), 0.006);
  EXPECT_DOUBLE_EQ(g.removal_plane_z_m(), -0.008);
  EXPECT_NEAR(g.cone_height_m(), 0.01 * std::sqrt(3.0), 1e-15);
  h.fill = "random";
  EXPECT_EQ(fill_kind(h), ph::FillKind::random);
  h.fill = "drum_bed";
  EXPECT_EQ(fill_kind(h), ph::FillKind::drum_bed);
  h.fill = "poured";
  EXPECT_THROW(fill_kind(h), std::invalid_argument);
  h.vessel = "flat_bottom";
  EXPECT_EQ(vessel_kind(h), ph::VesselKind::flat_bottom);
  EXPECT_TRUE(hopper_geometry(h).flat_bottom());
}

TEST(HopperFlatBottom, ValidateNeedsABin) {
  HopperSpec h;
  h.vessel = "flat_bottom";
  h.particle_diameter_m = 3e-3;
  h.orifice_over_d = 6.0;
  h.top_diameter_over_d = 17.0;
  h.bin_height_over_d = 20.0;
  EXPECT_NO_THROW(validate(h));
  h.bin_height_over_d = 0.0;  // a flat bottom needs a bin
  try {
    validate(h);
    ADD_FAILURE() << "accepted a flat bottom without a bin";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hopper.bin_height_over_d = 0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("flat_bottom"), std::string::npos) << e.what();
  }
  h.vessel = "pyramid";
  EXPECT_THROW(validate(h), std::invalid_argument);
}

fs::path scenario_file(const std::string& body) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("vgdr-hopper-val-" + std::to_string(rd()));
  fs::create_directories(dir);
  const fs::path f = dir / "h.toml";
  std::ofstream(f) << body;
  return f;
}

TEST(HopperFlatBottom, ScenarioKeysAreCheckedAndNamed) {
  fs::path f = scenario_file("[hopper]\nvessel = \"flat_bottom\"\nbin_height_over_d = 0.0\n[material]\npreset = \"glass_beads\"\n");
  try {
    (void)load_hopper_scenario(f);
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("hopper.bin_height_over_d"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("h.toml"), std::string::npos) << e.what();
  }
  fs::remove_all(f.parent_path());
  f = scenario_file("[hopper]\nvessel = \"silo\"\n[material]\npreset = \"glass_beads\"\n");
  try {
    (void)load_hopper_scenario(f);
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("vessel"), std::string::npos) << e.what();
  }
  fs::remove_all(f.parent_path());
}

}  // namespace
}  // namespace vgdr::scenarios
