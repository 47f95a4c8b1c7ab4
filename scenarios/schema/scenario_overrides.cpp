#include "scenarios/schema/scenario_overrides.h"

#include <stdexcept>

#include "rig/params.h"
#include "scenarios/schema/schema.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;

void apply_overrides(Scenario& s, const ScenarioOverrides& o) {
  if (o.speed_rpm) {
    if (!(*o.speed_rpm > 0.0 && *o.speed_rpm <= 60.0)) {
      throw std::invalid_argument("--rpm " + format_number(*o.speed_rpm) + " is outside (0, 60]");
    }
    s.run.speed_rpm = *o.speed_rpm;
    s.rig.drive.speed_rpm = *o.speed_rpm;
    try {
      rig::validate(s.rig);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--rpm: ") + e.what());
    }
  }
  if (o.seed) {
    if (*o.seed < 0) throw std::invalid_argument("--seed must be >= 0");
    s.run.seed = *o.seed;
  }
  if (o.kind) {
    if (*o.kind != "gdr" && *o.kind != "empty_cylinder") {
      throw std::invalid_argument("--kind \"" + *o.kind + "\": allowed values are gdr, empty_cylinder");
    }
    s.run.kind = *o.kind;
  }
  if (o.material) {
    for (const auto& item : o.set) {
      if (item.rfind("material.", 0) == 0) {
        throw std::invalid_argument("--set " + item + " cannot be combined with --material " + *o.material +
                                    " (the preset replaces the whole [material] section)");
      }
    }
    try {
      s.material = load_material_preset(*o.material);
    } catch (const std::exception& e) {
      throw std::invalid_argument(std::string("--material: ") + e.what());
    }
  }
}

Scenario read_scenario_with_overrides(const fs::path& file, const ScenarioOverrides& o) {
  Scenario s = read_scenario(file, o.set);
  apply_overrides(s, o);
  return s;
}

std::vector<std::string> override_args(const ScenarioOverrides& o) {
  std::vector<std::string> a;
  if (o.speed_rpm) a.insert(a.end(), {"--rpm", format_number(*o.speed_rpm)});
  if (o.seed) a.insert(a.end(), {"--seed", std::to_string(*o.seed)});
  if (o.material) a.insert(a.end(), {"--material", *o.material});
  if (o.kind) a.insert(a.end(), {"--kind", *o.kind});
  for (const auto& item : o.set) a.insert(a.end(), {"--set", item});
  return a;
}

}  // namespace vgdr::scenarios
