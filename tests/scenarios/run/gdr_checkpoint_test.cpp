// The GDR run's checkpoint state (run.json): written and read through one key table.
#include "scenarios/run/gdr_checkpoint.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <sstream>

namespace vgdr::scenarios {
namespace {

GdrCheckpoint every_field_set() {
  GdrCheckpoint c;
  c.time_s = 1.25;
  c.next_vtk_s = 1.5;
  c.vtk_index = 7;
  c.dilation_sum = 0.1 + 0.2;  // not exactly representable in decimal: the round trip must be exact
  c.dilation_n = 3;
  c.next_dilation_s = 1.8;
  c.next_checkpoint_s = 2.0;
  c.area_settled_m2 = 1.0 / 3.0;
  c.initial_com_m = {1e-3, -2.5e-17, -0.0123456789012345};
  c.settle_time_s = 0.6;
  c.nominal_fill_fraction = 0.41;
  c.scenario = {{"file", "/x/tiny.toml"}, {"rpm", 15.0}, {"scenario_values", "run.seed = 1\n"}};
  c.simulation_wall_time_s = 12.5;
  c.simulation_cpu_time_s = 24.75;
  c.segments = 2;
  return c;
}

void expect_equal(const GdrCheckpoint& a, const GdrCheckpoint& b) {
  EXPECT_EQ(a.time_s, b.time_s);
  EXPECT_EQ(a.next_vtk_s, b.next_vtk_s);
  EXPECT_EQ(a.vtk_index, b.vtk_index);
  EXPECT_EQ(a.dilation_sum, b.dilation_sum);
  EXPECT_EQ(a.dilation_n, b.dilation_n);
  EXPECT_EQ(a.next_dilation_s, b.next_dilation_s);
  EXPECT_EQ(a.next_checkpoint_s, b.next_checkpoint_s);
  EXPECT_EQ(a.area_settled_m2, b.area_settled_m2);
  EXPECT_EQ(a.initial_com_m, b.initial_com_m);
  EXPECT_EQ(a.settle_time_s, b.settle_time_s);
  EXPECT_EQ(a.nominal_fill_fraction, b.nominal_fill_fraction);
  EXPECT_EQ(a.scenario, b.scenario);
  EXPECT_EQ(a.simulation_wall_time_s, b.simulation_wall_time_s);
  EXPECT_EQ(a.simulation_cpu_time_s, b.simulation_cpu_time_s);
  EXPECT_EQ(a.segments, b.segments);
}

TEST(GdrCheckpoint, RoundTripThroughTheRunJsonTextIsExact) {
  const GdrCheckpoint c = every_field_set();
  // As the run writes it (dump(2)) and reads it back (parse).
  const std::string text = gdr_checkpoint_json(c).dump(2);
  const GdrCheckpoint back = gdr_checkpoint_from_json(nlohmann::json::parse(text), "run.json");
  expect_equal(c, back);
  EXPECT_EQ(gdr_checkpoint_json(back).dump(2), text);
}

TEST(GdrCheckpoint, WritesTheKeysOfTheRunJsonFormat) {
  const nlohmann::json j = gdr_checkpoint_json(every_field_set());
  for (const char* key : {"time_s", "next_vtk_s", "vtk_index", "dilation_sum", "dilation_n", "next_dilation_s",
                          "next_checkpoint_s", "area_settled_m2", "initial_com_m", "settle_time_s",
                          "nominal_fill_fraction", "scenario", "simulation_wall_time_s", "simulation_cpu_time_s",
                          "segments"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j.size(), 15u) << j.dump();
  EXPECT_EQ(j["initial_com_m"].size(), 3u);
  EXPECT_EQ(j["scenario"]["file"], "/x/tiny.toml");
}

TEST(GdrCheckpoint, KeysOfOlderBuildsDefault) {
  nlohmann::json j = gdr_checkpoint_json(every_field_set());
  for (const char* key : {"scenario", "simulation_wall_time_s", "simulation_cpu_time_s", "segments"}) j.erase(key);
  const GdrCheckpoint c = gdr_checkpoint_from_json(j, "run.json");
  EXPECT_EQ(c.simulation_wall_time_s, 0.0);
  EXPECT_EQ(c.simulation_cpu_time_s, 0.0);
  EXPECT_EQ(c.segments, 1);
  EXPECT_TRUE(c.scenario.is_null());
  EXPECT_EQ(c.vtk_index, 7);
}

TEST(GdrCheckpoint, AMissingOrMistypedKeyIsNamed) {
  nlohmann::json j = gdr_checkpoint_json(every_field_set());
  j.erase("area_settled_m2");
  try {
    gdr_checkpoint_from_json(j, "ck/run.json");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ck/run.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("area_settled_m2"), std::string::npos) << e.what();
  }
  j = gdr_checkpoint_json(every_field_set());
  j["vtk_index"] = "seven";
  try {
    gdr_checkpoint_from_json(j, "ck/run.json");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("vtk_index"), std::string::npos) << e.what();
  }
}

TEST(GdrCheckpoint, PodVectorsRoundTrip) {
  const std::vector<double> v{1.0, -0.0, 1e-300, 3.5};
  std::stringstream s;
  write_pod_vector(s, v);
  const auto dir = std::filesystem::temp_directory_path() / ("vgdr_pod_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "v.bin", std::ios::binary);
    f << s.str();
  }
  std::vector<double> back;
  read_pod_vector(dir / "v.bin", back);
  EXPECT_EQ(back, v);
  {
    std::ofstream f(dir / "short.bin", std::ios::binary);
    f << s.str().substr(0, 20);
  }
  EXPECT_THROW(read_pod_vector(dir / "short.bin", back), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vgdr::scenarios
