// The hopper fill from a drum-discharged bed: the bed file of `vgdr run` (bed_final.csv) written and
// read back, bad files rejected naming file/key/value, and a short end-to-end `vgdr hopper` from
// tests/data/drum_bed_avicel_ph101.csv. The block transfer itself: tests/particles/hopper/drum_bed_transfer_test.cpp.
#include "scenarios/hopper/hopper.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::scenarios {
namespace {
namespace fs = std::filesystem;
using vgdr::testing::TempDir;
using vgdr::testing::write_text;

// The committed drum bed: `vgdr run --set run.record_duration_s=1.0 --set analysis.band_lo_hz=1.0
// --set output.vtk_interval_s=0` (the default experiment, Avicel PH101, 3 mm, shortened to 2 s of
// drum time; 1080 grains).
const fs::path kBedFile = fs::path(VGDR_TEST_DATA_DIR) / "drum_bed_avicel_ph101.csv";

std::string error_of(const fs::path& scenario) {
  try {
    (void)load_hopper_scenario(scenario);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(DrumBedFile, WrittenAndReadBack) {
  particles::ParticleState p;
  p.add(Eigen::Vector3d(0.01, -0.002, -0.03), 0.0015, 1500.0, Eigen::Vector3d(1, 2, 3));
  p.add(Eigen::Vector3d(-0.0123456789, 0.0041, 0.001), 0.0015, 1500.0);
  DrumBedHeader h;
  h.material = "avicel_ph101";
  h.drum_diameter_m = 0.09;
  h.drum_length_m = 0.01;
  h.time_s = 2.0;
  TempDir tmp;
  write_text(tmp / "bed.csv", drum_bed_csv_text(p, h));
  const DrumBed bed = read_drum_bed_csv(tmp / "bed.csv");
  ASSERT_EQ(bed.grains.size(), 2u);
  EXPECT_EQ(bed.material(), "avicel_ph101");
  EXPECT_EQ(bed.meta.at("drum_axis"), "+y");
  EXPECT_EQ(bed.meta.at("drum_diameter_m"), "0.09");
  EXPECT_NEAR(bed.grains[1].x_m, -0.0123456789, 1e-13);
  EXPECT_NEAR(bed.grains[0].z_m, -0.03, 1e-13);
  EXPECT_DOUBLE_EQ(bed.grains[0].radius_m, 0.0015);
}

TEST(DrumBedFile, BadFilesAreRejectedNamingFileAndLine) {
  TempDir tmp;
  auto message = [&](const std::string& name, const std::string& text) {
    write_text(tmp / name, text);
    try {
      (void)read_drum_bed_csv(tmp / name);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  std::string m = message("cols.csv", "# material = x\nx,y,z,r\n0,0,0,0.0015\n");
  EXPECT_NE(m.find("cols.csv:2"), std::string::npos) << m;
  EXPECT_NE(m.find("x_m,y_m,z_m,radius_m"), std::string::npos) << m;
  m = message("three.csv", "x_m,y_m,z_m,radius_m\n0,0,0.0015\n");
  EXPECT_NE(m.find("three.csv:2"), std::string::npos) << m;
  EXPECT_NE(m.find("expected 4 values"), std::string::npos) << m;
  m = message("five.csv", "x_m,y_m,z_m,radius_m\n0,0,0,0.0015\n0,0,0,0.0015,7\n");
  EXPECT_NE(m.find("five.csv:3"), std::string::npos) << m;
  m = message("nan.csv", "x_m,y_m,z_m,radius_m\n0,abc,0,0.0015\n");
  EXPECT_NE(m.find("nan.csv:2"), std::string::npos) << m;
  EXPECT_NE(m.find("\"abc\""), std::string::npos) << m;
  m = message("radius.csv", "x_m,y_m,z_m,radius_m\n0,0,0,-0.0015\n");
  EXPECT_NE(m.find("radius_m = -0.0015"), std::string::npos) << m;
  m = message("empty.csv", "x_m,y_m,z_m,radius_m\n");
  EXPECT_NE(m.find("no particles"), std::string::npos) << m;
  try {
    (void)read_drum_bed_csv(tmp / "missing.csv");
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.csv: cannot open"), std::string::npos) << e.what();
  }
}

// A hopper scenario with the drum-bed fill in `dir`, bed file `bed` (relative to it).
fs::path drum_bed_scenario(const fs::path& dir, const std::string& bed, const std::string& extra = "",
                           const std::string& material = "avicel_ph101") {
  const fs::path f = dir / "hop.toml";
  std::ostringstream os;
  os << "[hopper]\nwall_angle_deg = 60.0\nparticle_diameter_m = 3e-3\norifice_over_d = 6.0\n"
        "top_diameter_over_d = 11.0\nbin_height_over_d = 4.0\nfill = \"drum_bed\"\ndrum_bed_file = \""
     << bed << "\"\n" << extra << "\n[material]\npreset = \"" << material << "\"\n[dem]\nthreads = 1\n";
  write_text(f, os.str());
  return f;
}

TEST(DrumBedFill, ScenarioRejectsMissingWrongAndMismatchedBeds) {
  TempDir tmp;
  fs::copy_file(kBedFile, tmp / "bed.csv");
  // Accepted: the committed bed (3 mm Avicel PH101) into a 3 mm Avicel PH101 hopper.
  const HopperScenario ok = load_hopper_scenario(drum_bed_scenario(tmp.path(), "bed.csv"));
  EXPECT_EQ(ok.drum_bed.grains.size(), 1080u);
  EXPECT_EQ(ok.drum_bed.material(), "avicel_ph101");
  // Missing file: names the scenario file and line, the key, its value and the resolved path.
  std::string m = error_of(drum_bed_scenario(tmp.path(), "no_such_bed.csv"));
  EXPECT_NE(m.find("hop.toml:8"), std::string::npos) << m;
  EXPECT_NE(m.find("hopper.drum_bed_file = \"no_such_bed.csv\""), std::string::npos) << m;
  EXPECT_NE(m.find((tmp / "no_such_bed.csv").string() + ": cannot open"), std::string::npos) << m;
  // Wrong columns.
  write_text(tmp / "cols.csv", "x,y,z\n0,0,0\n");
  m = error_of(drum_bed_scenario(tmp.path(), "cols.csv"));
  EXPECT_NE(m.find("hopper.drum_bed_file = \"cols.csv\""), std::string::npos) << m;
  EXPECT_NE(m.find("cols.csv:1: expected the header line x_m,y_m,z_m,radius_m"), std::string::npos) << m;
  // Wrong diameter: both values named.
  const fs::path f4 = drum_bed_scenario(tmp.path(), "bed.csv");
  {
    std::ifstream in(f4);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("particle_diameter_m = 3e-3"), 26, "particle_diameter_m = 4e-3");
    write_text(f4, text);
  }
  m = error_of(f4);
  EXPECT_NE(m.find("grain diameters 0.003 m"), std::string::npos) << m;
  EXPECT_NE(m.find("hopper.particle_diameter_m = 0.004"), std::string::npos) << m;
  EXPECT_NE(m.find("hopper.drum_bed_file = \"bed.csv\""), std::string::npos) << m;
  // A polydisperse bed is rejected too (one grain 2 % larger).
  {
    std::ifstream in(kBedFile);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto pos = text.find(",0.0015\n");
    text.replace(pos, 8, ",0.00153\n");
    write_text(tmp / "poly.csv", text);
  }
  m = error_of(drum_bed_scenario(tmp.path(), "poly.csv"));
  EXPECT_NE(m.find("grain diameters 0.003 .. 0.00306 m"), std::string::npos) << m;
  // Another material than the drum run's.
  m = error_of(drum_bed_scenario(tmp.path(), "bed.csv", "", "avicel_ph102"));
  EXPECT_NE(m.find("\"avicel_ph101\""), std::string::npos) << m;
  EXPECT_NE(m.find("\"avicel_ph102\""), std::string::npos) << m;
  // fill = drum_bed needs the file key.
  write_text(tmp / "nofile.toml", "[hopper]\nfill = \"drum_bed\"\n[material]\npreset = \"avicel_ph101\"\n");
  m = error_of(tmp / "nofile.toml");
  EXPECT_NE(m.find("hopper.drum_bed_file is required"), std::string::npos) << m;
  // Blocks wider than half the top diameter.
  m = error_of(drum_bed_scenario(tmp.path(), "bed.csv", "drum_bed_block_over_d = 6.0"));
  EXPECT_NE(m.find("hopper.drum_bed_block_over_d = 6"), std::string::npos) << m;
}

}  // namespace
}  // namespace vgdr::scenarios

namespace vgdr::testing {
namespace {
namespace fs = std::filesystem;

// End to end: `vgdr hopper` from the committed drum bed, short discharge.
TEST(DrumBedFillCli, HopperRunFromADrumBedFile) {
  TempDir tmp;
  fs::copy_file(fs::path(VGDR_TEST_DATA_DIR) / "drum_bed_avicel_ph101.csv", tmp / "bed.csv");
  write_text(tmp / "hop.toml",
             "[hopper]\nwall_angle_deg = 75.0\nparticle_diameter_m = 3e-3\norifice_over_d = 8.0\n"
             "top_diameter_over_d = 12.0\nbin_height_over_d = 4.0\nfill = \"drum_bed\"\ndrum_bed_file = \"bed.csv\"\n"
             "max_particles = 300\ndischarge_time_s = 0.3\nstall_stop_s = 0.2\n"
             "[material]\npreset = \"avicel_ph101\"\n[dem]\nthreads = 1\n");
  const auto r = run_vgdr("hopper " + (tmp / "hop.toml").string() + " --quiet --out " + (tmp / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = read_json(tmp / "out" / "summary.json");
  EXPECT_EQ(s["fill"], "drum_bed");
  EXPECT_EQ(s["particles"].get<int>(), 300);
  EXPECT_EQ(s["drum_bed_fill"]["target_particles"].get<int>(), 300);
  EXPECT_TRUE(s["drum_bed_fill"]["reached_target"].get<bool>());
  EXPECT_TRUE(s["drum_bed_fill"]["settled_with_cohesion"].get<bool>());
  EXPECT_EQ(s["drum_bed_fill"]["drum_material"], "avicel_ph101");
  EXPECT_EQ(s["drum_bed_fill"]["source_grains"].get<int>(), 1080);
  EXPECT_GT(s["bulk_density_kg_m3"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(tmp / "out" / "discharge.csv"));
  std::printf("drum-bed hopper: %s, discharged %.3f, bulk density %.0f (interior %.0f) kg/m^3, wall %.1f s\n",
              s["regime"].get<std::string>().c_str(), s["discharged_fraction"].get<double>(),
              s["bulk_density_kg_m3"].get<double>(), s["interior_bulk_density_kg_m3"].get<double>(),
              s["wall_time_s"].get<double>());
}

}  // namespace
}  // namespace vgdr::testing
