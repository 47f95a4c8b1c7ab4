// The checkpoint of a GDR run (`vgdr run`, kind gdr): the folder <out>.checkpoint/ holds the engine
// (engine.bin), the rig (rig.txt), the samples so far (samples.bin, truth.bin), the wall poses
// (walls.bin) and the run's own state, GdrCheckpoint, as run.json. GdrCheckpoint is written and read
// through one table of (key, member), so a key cannot be written without being read.
#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "particles/walls.h"

namespace vgdr::scenarios {

// The state of a GDR run's time loop that the engine, rig and sample files do not hold (run.json).
// Times are simulated seconds from the start of the coupled run (after the fill and settle).
struct GdrCheckpoint {
  double time_s = 0.0;                  // simulated time of the checkpoint [s]
  double next_vtk_s = 0.0;              // time of the next VTK snapshot [s]
  int vtk_index = 0;                    // VTK snapshots written so far
  double dilation_sum = 0.0;            // sum of (area / area_settled - 1) over the dilation snapshots
  int dilation_n = 0;                   // dilation snapshots so far
  double next_dilation_s = 0.0;         // time of the next dilation snapshot [s]
  double next_checkpoint_s = 0.0;       // time of the next periodic checkpoint [s]
  double area_settled_m2 = 0.0;         // occupied cross-section area of the settled bed [m^2]
  std::array<double, 3> initial_com_m{};  // centre of mass of the settled bed (world) [m]
  double settle_time_s = 0.0;           // the bed preparation's settle time [s]
  double nominal_fill_fraction = 0.0;   // the bed preparation's nominal fill fraction
  nlohmann::json scenario;              // RunOptions::checkpoint_identity (scenario file, overrides, values)
  // Over every segment so far (the fill and settle not included); absent from checkpoints of older
  // builds (then 0, 0 and 1).
  double simulation_wall_time_s = 0.0;  // [s]
  double simulation_cpu_time_s = 0.0;   // CPU time of all threads [s]
  int segments = 1;                     // process runs that made the run so far
};

// run.json's object: one key per field of `c`.
nlohmann::json gdr_checkpoint_json(const GdrCheckpoint& c);

// The inverse of gdr_checkpoint_json. Throws std::runtime_error naming `source` (the file, for the
// message) and the key when a key of the first checkpoint version is missing or has the wrong type;
// the keys older builds did not write take the defaults above.
GdrCheckpoint gdr_checkpoint_from_json(const nlohmann::json& j, const std::string& source);

// Reads <checkpoint folder>/run.json. Throws std::runtime_error when it cannot be read or parsed.
GdrCheckpoint read_gdr_checkpoint(const std::filesystem::path& run_json);

// A vector of trivially copyable values as its length (uint64) followed by its bytes, and back.
// read_pod_vector throws std::runtime_error naming the file when it is truncated.
template <class T>
void write_pod_vector(std::ostream& o, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::uint64_t n = v.size();
  o.write(reinterpret_cast<const char*>(&n), sizeof n);
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
void read_pod_vector(const std::filesystem::path& file, std::vector<T>& v) {
  std::ifstream in(file, std::ios::binary);
  std::uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw std::runtime_error("truncated checkpoint file " + file.string());
}

// The motion of every wall as 18 numbers each (rotation column-major, translation, angular velocity,
// velocity), for walls.bin, and back. set_wall_motion_values throws std::runtime_error naming `file`
// when the count does not match the walls.
std::vector<double> wall_motion_values(const particles::WallSet& walls);
void set_wall_motion_values(particles::WallSet& walls, const std::vector<double>& values,
                            const std::filesystem::path& file);

// Writes a new checkpoint folder `dir`: `write_files` fills a fresh "<dir>.tmp" (each file with
// write_checked_file, so a full disk stops the run with the previous checkpoint intact), which is
// synced (and `also_sync`, when not empty) and then replaces `dir` so that a kill at any moment
// leaves one complete checkpoint: in `dir`, or between the two renames in "<dir>.old", which
// recover_checkpoint() restores.
void replace_checkpoint_folder(const std::filesystem::path& dir,
                               const std::function<void(const std::filesystem::path& tmp)>& write_files,
                               const std::filesystem::path& also_sync = {});

}  // namespace vgdr::scenarios
