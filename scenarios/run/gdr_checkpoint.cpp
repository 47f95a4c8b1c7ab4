#include "scenarios/run/gdr_checkpoint.h"

#include <Eigen/Core>
#include <variant>

#include "scenarios/report/results_dir.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The one list of run.json's keys: each names a member of GdrCheckpoint; `since_first` keys are
// required when reading, the others were added later and default when absent.
using Member = std::variant<double GdrCheckpoint::*, int GdrCheckpoint::*, std::array<double, 3> GdrCheckpoint::*,
                            json GdrCheckpoint::*>;
struct Key {
  const char* name;
  Member member;
  bool since_first;
};
const Key kKeys[] = {
    {"time_s", &GdrCheckpoint::time_s, true},
    {"next_vtk_s", &GdrCheckpoint::next_vtk_s, true},
    {"vtk_index", &GdrCheckpoint::vtk_index, true},
    {"dilation_sum", &GdrCheckpoint::dilation_sum, true},
    {"dilation_n", &GdrCheckpoint::dilation_n, true},
    {"next_dilation_s", &GdrCheckpoint::next_dilation_s, true},
    {"next_checkpoint_s", &GdrCheckpoint::next_checkpoint_s, true},
    {"area_settled_m2", &GdrCheckpoint::area_settled_m2, true},
    {"initial_com_m", &GdrCheckpoint::initial_com_m, true},
    {"settle_time_s", &GdrCheckpoint::settle_time_s, true},
    {"nominal_fill_fraction", &GdrCheckpoint::nominal_fill_fraction, true},
    {"scenario", &GdrCheckpoint::scenario, false},
    {"simulation_wall_time_s", &GdrCheckpoint::simulation_wall_time_s, false},
    {"simulation_cpu_time_s", &GdrCheckpoint::simulation_cpu_time_s, false},
    {"segments", &GdrCheckpoint::segments, false},
};

constexpr std::size_t kValuesPerMotion = 18;

}  // namespace

json gdr_checkpoint_json(const GdrCheckpoint& c) {
  json j = json::object();
  for (const Key& k : kKeys) std::visit([&](auto member) { j[k.name] = c.*member; }, k.member);
  return j;
}

GdrCheckpoint gdr_checkpoint_from_json(const json& j, const std::string& source) {
  GdrCheckpoint c;
  for (const Key& k : kKeys) {
    if (!j.contains(k.name)) {
      if (!k.since_first) continue;
      throw std::runtime_error("checkpoint " + source + " lacks the key \"" + k.name + "\"");
    }
    std::visit(
        [&](auto member) {
          using T = std::remove_reference_t<decltype(c.*member)>;
          try {
            c.*member = j.at(k.name).template get<T>();
          } catch (const json::exception& e) {
            throw std::runtime_error("checkpoint " + source + ": key \"" + k.name + "\" = " + j.at(k.name).dump() +
                                     " has the wrong type (" + e.what() + ")");
          }
        },
        k.member);
  }
  return c;
}

GdrCheckpoint read_gdr_checkpoint(const fs::path& run_json) {
  std::ifstream in(run_json);
  if (!in) throw std::runtime_error("cannot read the checkpoint " + run_json.string());
  return gdr_checkpoint_from_json(json::parse(in), run_json.string());
}

std::vector<double> wall_motion_values(const particles::WallSet& walls) {
  std::vector<double> v;
  for (std::uint32_t w = 0; w < walls.wall_count(); ++w) {
    const particles::RigidMotion& m = walls.motion(w);
    v.insert(v.end(), m.rotation.data(), m.rotation.data() + 9);
    for (const Eigen::Vector3d* x : {&m.translation_m, &m.angular_velocity_rad_s, &m.velocity_m_s}) {
      v.insert(v.end(), x->data(), x->data() + 3);
    }
  }
  return v;
}

void set_wall_motion_values(particles::WallSet& walls, const std::vector<double>& v, const fs::path& file) {
  if (v.size() != kValuesPerMotion * walls.wall_count()) {
    throw std::runtime_error("checkpoint file " + file.string() + " holds " + std::to_string(v.size()) +
                             " numbers, the drum's walls need " + std::to_string(kValuesPerMotion * walls.wall_count()));
  }
  for (std::uint32_t w = 0; w < walls.wall_count(); ++w) {
    const double* p = v.data() + kValuesPerMotion * w;
    particles::RigidMotion m;
    m.rotation = Eigen::Map<const Eigen::Matrix3d>(p);
    m.translation_m = Eigen::Map<const Eigen::Vector3d>(p + 9);
    m.angular_velocity_rad_s = Eigen::Map<const Eigen::Vector3d>(p + 12);
    m.velocity_m_s = Eigen::Map<const Eigen::Vector3d>(p + 15);
    walls.set_motion(w, m);
  }
}

void replace_checkpoint_folder(const fs::path& dir, const std::function<void(const fs::path& tmp)>& write_files,
                               const fs::path& also_sync) {
  const fs::path tmp = fs::path(dir.string() + ".tmp");
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  write_files(tmp);
  sync_path(tmp);
  if (!also_sync.empty()) sync_path(also_sync);
  const fs::path old = fs::path(dir.string() + ".old");
  fs::remove_all(old);
  if (fs::exists(dir)) fs::rename(dir, old);
  fs::rename(tmp, dir);
  sync_path(fs::absolute(dir).parent_path());
  fs::remove_all(old);
}

}  // namespace vgdr::scenarios
