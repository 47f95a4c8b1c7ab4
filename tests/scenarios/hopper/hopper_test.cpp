// Hopper runs: two short DEM discharges (cohesionless flow, strongly cohesive arch), the former
// escape reproducer, and the `vgdr hopper` / `vgdr hopper-matrix` entry points (results folder, bad
// input, a failed run). The physics' unit tests: tests/particles/hopper/.
#include "scenarios/hopper/hopper.h"
#include "scenarios/studies/farm/run_farm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

namespace vgdr::scenarios {
namespace {
namespace fs = std::filesystem;
namespace ph = particles::hopper;

HopperScenario small_hopper(const std::string& preset, double orifice_over_d) {
  HopperScenario s;
  s.file = "test";
  s.material = load_material_preset(preset);
  s.hopper.wall_angle_deg = 60.0;
  s.hopper.particle_diameter_m = 3e-3;
  s.hopper.orifice_over_d = orifice_over_d;
  s.hopper.top_diameter_over_d = 11.0;
  s.hopper.bin_height_over_d = 4.0;
  s.hopper.discharge_time_s = 1.0;
  s.hopper.max_settle_time_s = 1.0;
  s.dem.threads = 1;
  return s;
}

TEST(HopperRun, CohesionlessBedDischargesAtDOverDSix) {
  const HopperScenario s = small_hopper("glass_beads", 6.0);
  const HopperRunResult r = simulate_hopper(s);
  ASSERT_GT(r.initial_particles, 200u);
  ASSERT_LT(r.initial_particles, 900u);
  EXPECT_NE(r.stats.regime, ph::HopperRegime::no_flow);
  EXPECT_FALSE(r.stats.arched_at_end);
  EXPECT_GT(r.stats.discharged_fraction, 0.9);
  EXPECT_GT(r.stats.steady_rate_kg_s, 0.0);
  // Order of magnitude check against Beverloo (the validation proper is docs/hopper.md's command).
  EXPECT_GT(r.stats.steady_rate_kg_s, 0.3 * r.beverloo_rate_kg_s);
  EXPECT_LT(r.stats.steady_rate_kg_s, 3.0 * r.beverloo_rate_kg_s);
  std::printf("cohesionless: N = %zu, rate %.4g kg/s, Beverloo %.4g kg/s, regime %s, ratio %.3f, stagnant %.3f, "
              "settle %.3f s, wall %.2f s\n",
              r.initial_particles, r.stats.steady_rate_kg_s, r.beverloo_rate_kg_s, ph::regime_code(r.stats.regime),
              r.stats.wall_to_core_speed_ratio, r.stats.stagnant_fraction, r.settle_time_s, r.wall_time_s);
}

TEST(HopperRun, StronglyCohesiveBedArchesAtSmallOrifice) {
  HopperScenario s = small_hopper("glass_beads", 4.0);
  s.material.dem.bond_number = 80.0;
  s.hopper.stall_stop_s = 0.2;
  s.hopper.arch_window_s = 0.15;
  const HopperRunResult r = simulate_hopper(s);
  EXPECT_EQ(r.stats.regime, ph::HopperRegime::no_flow);
  EXPECT_TRUE(r.stats.arched_at_end);
  EXPECT_LT(r.stats.discharged_fraction, 0.2);
  std::printf("cohesive: N = %zu, discharged %.3f, settle %.3f s, wall %.2f s\n", r.initial_particles,
              r.stats.discharged_fraction, r.settle_time_s, r.wall_time_s);
}

// The former "hopper escape" (tests/data/hopper_cohesive_sideways_discharge.toml, K = 52, 45 deg,
// D/d = 6): a cohesive clump that had left through the orifice was flung sideways under the cone and
// out of the domain box at step 33,511, which stopped the run. It is discharged material.
TEST(HopperRun, FormerEscapeReproducerRunsToTheEndAndArches) {
  const HopperScenario s =
      load_hopper_scenario(fs::path(VGDR_SOURCE_DIR) / "tests/data/hopper_cohesive_sideways_discharge.toml");
  // The clump's flight is one chaotic trajectory: since the neighbour rows are ordered by gap (a
  // different force summation order) this bed arches before any clump leaves, so the run no longer
  // shows the sideways discharge itself; the rule is tested exactly in
  // HopperGeometry.DischargedBelowTheRemovalPlaneOrBesideTheVessel. What stays testable here: the
  // reproducer runs to its end (it used to stop with an escaped particle) and classifies the arch.
  HopperScenario short_run = s;
  short_run.hopper.discharge_time_s = 0.25;
  HopperRunResult r;
  ASSERT_NO_THROW(r = simulate_hopper(short_run));
  EXPECT_EQ(r.stats.regime, ph::HopperRegime::no_flow);
  EXPECT_LT(r.stats.discharged_fraction, 0.05);
  // The arch forms before any clump leaves: nothing is removed beside the vessel in this run.
  EXPECT_EQ(r.discharged_sideways, 0u);
  std::printf("former escape: N = %zu, discharged %.4f, sideways %zu\n", r.initial_particles,
              r.stats.discharged_fraction, r.discharged_sideways);
}

fs::path small_scenario_file(const fs::path& dir, const std::string& extra) {
  fs::create_directories(dir);
  const fs::path f = dir / "small.toml";
  std::ofstream(f) << "[hopper]\nwall_angle_deg = 60.0\nparticle_diameter_m = 3e-3\norifice_over_d = 6.0\n"
                      "top_diameter_over_d = 11.0\nbin_height_over_d = 4.0\ndischarge_time_s = 1.0\n"
                      "stall_stop_s = 0.2\n" << extra << "\n[material]\npreset = \"glass_beads\"\n[dem]\nthreads = 1\n";
  return f;
}

TEST(HopperCommand, RunHopperWritesTheResultsFolder) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("vgdr-hopper-run-" + std::to_string(rd()));
  const fs::path f = small_scenario_file(dir, "vtk_interval_s = 0.1");
  ASSERT_NO_THROW(run_hopper(f, dir / "out", true));
  std::ifstream csv(dir / "out" / "discharge.csv");
  std::string line;
  int rows = -1;
  double last_mass = 0.0;
  while (std::getline(csv, line)) {
    if (rows >= 0) last_mass = std::stod(line.substr(line.find(',') + 1));
    ++rows;
  }
  EXPECT_GT(rows, 10);
  std::ifstream js(dir / "out" / "summary.json");
  const std::string text((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"regime\""), std::string::npos);
  EXPECT_EQ(text.find("\"regime\": \"NF\""), std::string::npos) << text;
  EXPECT_GT(last_mass, 0.0);
  EXPECT_TRUE(fs::exists(dir / "out" / "vtk" / "particles_000000.vtk"));
  EXPECT_TRUE(fs::exists(dir / "out" / "discharge.dat"));
  EXPECT_TRUE(fs::exists(dir / "out" / "velocity_map.dat"));
  // A bad scenario is a ScenarioError (the CLI's exit code 2) and leaves no folder.
  const fs::path bad = small_scenario_file(dir / "bad", "removal_depth_over_d = 0.5");
  EXPECT_THROW(run_hopper(bad, dir / "bad_out", true), ScenarioError);
  EXPECT_FALSE(fs::exists(dir / "bad_out"));
  fs::remove_all(dir);
}

// The hopper-matrix farm flags of these tests: no progress lines.
StudyFarmFlags quiet() {
  StudyFarmFlags f;
  f.quiet = true;
  return f;
}

TEST(HopperCommand, MatrixCohesionlessFlowsWhereCohesiveArches) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("vgdr-hopper-matrix-" + std::to_string(rd()));
  const fs::path f = small_scenario_file(dir, "max_particles = 250");
  // 0.5 in -> D/d = 4 (particle_diameters_per_inch = 8). Glass beads (K = 0) flow through it;
  // Avicel PH101 (its preset K, lattice fill) arches: the paper's trend of Table 4 at one hopper.
  const auto farm = make_local_farm(VGDR_BINARY);
  ASSERT_NO_THROW(run_hopper_matrix({"glass_beads", "avicel_ph101"}, {60.0}, {0.5}, f, dir / "m", *farm, quiet()));
  std::ifstream csv(dir / "m" / "regimes.csv");
  std::string header, r0, r1, extra;
  std::getline(csv, header);
  std::getline(csv, r0);
  std::getline(csv, r1);
  EXPECT_FALSE(std::getline(csv, extra));
  // Flow index column = the paper's measured index from the preset (glass beads: not measured, blank).
  const std::string fi = format_number(load_material_preset("avicel_ph101").paper_flow_index);
  ASSERT_LT(load_material_preset("glass_beads").paper_flow_index, 0.0);
  EXPECT_NE(r0.find("glass_beads,,60,0.5,4,"), std::string::npos) << r0;
  EXPECT_EQ(r0.find(",NF,"), std::string::npos) << r0;
  EXPECT_NE(r1.find("avicel_ph101," + fi + ",60,0.5,4,NF,"), std::string::npos) << r1;
  std::ifstream md(dir / "m" / "regimes.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("| avicel_ph101 | " + fi + " | NF |"), std::string::npos) << text;
  EXPECT_NE(text.find("| glass_beads |  | "), std::string::npos) << text;
  EXPECT_NE(text.find("Table 3"), std::string::npos) << text;
  EXPECT_NE(text.find("60 deg / 0.5 in"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(dir / "m" / "regimes.dat"));
  EXPECT_TRUE(fs::exists(dir / "m" / "run_0" / "summary.json"));
  std::printf("%s\n%s\n", r0.c_str(), r1.c_str());
  fs::remove_all(dir);
}

TEST(HopperCommand, MatrixFromAPresetFileMapsInchesByTheKdRule) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("vgdr-hopper-file-" + std::to_string(rd()));
  const fs::path f = small_scenario_file(dir, "max_particles = 250");
  // A preset file outside scenarios/materials (as calibrate writes one), given by its path.
  const fs::path preset = dir / "my_beads.toml";
  fs::copy_file(fs::path(VGDR_SOURCE_DIR) / "scenarios" / "materials" / "glass_beads.toml", preset);
  const auto farm = make_local_farm(VGDR_BINARY);
  ASSERT_NO_THROW(run_hopper_matrix({preset.string()}, {60.0}, {0.5}, f, dir / "m", *farm, quiet(), {1, true}));
  std::ifstream csv(dir / "m" / "regimes.csv");
  std::string header, r0;
  std::getline(csv, header);
  std::getline(csv, r0);
  // 0.5 in = 12.7 mm over 3 mm grains: D/d = 4.2333 (regimes.csv writes 6 digits), not the preset
  // rule's 8 per inch (4).
  EXPECT_NEAR(0.5 * similarity_diameters_per_inch(3e-3), 4.23333333, 1e-8);
  EXPECT_NE(r0.find("glass_beads,,60,0.5,4.23333,"), std::string::npos) << r0;
  fs::remove_all(dir);
}

TEST(HopperCommand, AFailedRunIsAHopperRunFailureAndABadMatrixInputIsInvalid) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("vgdr-hopper-fail-" + std::to_string(rd()));
  // A fill that cannot settle in 10 ms: the run fails (exit code 1), no folder is left.
  const fs::path f = small_scenario_file(dir, "max_settle_time_s = 0.01\nmax_particles = 50");
  try {
    run_hopper(f, dir / "out", true);
    ADD_FAILURE() << "no failure";
  } catch (const HopperRunFailure& e) {
    EXPECT_NE(std::string(e.what()).find("hopper.max_settle_time_s = 0.01"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  // A results folder that cannot be made (its parent is a file) is refused before any work: not a
  // failed run but bad input (exit code 2, as `vgdr run`), naming the folder.
  std::ofstream(dir / "a_file") << "not a folder";
  const fs::path refused = dir / "a_file" / "out";
  try {
    run_hopper(f, refused, true);
    ADD_FAILURE() << "no error";
  } catch (const RunFailure& e) {
    ADD_FAILURE() << "a refused folder counted as a failed run: " << e.what();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(refused.string()), std::string::npos) << e.what();
  }
  // The matrix: an angle out of range and a bad seed count are bad input, before any run.
  const auto farm = make_local_farm(VGDR_BINARY);
  EXPECT_THROW(run_hopper_matrix({"glass_beads"}, {95.0}, {0.5}, f, dir / "m", *farm, quiet()), std::invalid_argument);
  EXPECT_THROW(run_hopper_matrix({"glass_beads"}, {60.0}, {0.5}, f, dir / "m", *farm, quiet(), {kMaxHopperMatrixSeeds + 1}),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "m"));
  // Every cell fails to settle: the folder is written with ERR rows naming the run's error, then
  // HopperRunFailure.
  EXPECT_THROW(run_hopper_matrix({"glass_beads"}, {60.0}, {0.75}, f, dir / "m", *farm, quiet()), HopperRunFailure);
  std::ifstream csv(dir / "m" / "regimes.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  EXPECT_NE(row.find(",ERR,"), std::string::npos) << row;
  EXPECT_NE(row.find("hopper.max_settle_time_s = 0.01"), std::string::npos) << row;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vgdr::scenarios
