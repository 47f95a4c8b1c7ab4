// The overrides of `vgdr run --rpm/--seed/--material/--kind/--set` (and so of the child runs of sweep,
// bond-sweep and filter-study): what they hold, how they apply to a scenario, and the flags that
// reproduce them in a child process.
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/schema/scenario.h"

namespace vgdr::scenarios {

// Overrides applied to a scenario by `vgdr run --rpm/--seed/--material/--kind/--set` (and so by the
// child runs of sweep and filter-study).
struct ScenarioOverrides {
  std::optional<double> speed_rpm;
  std::optional<std::int64_t> seed;
  std::optional<std::string> material;  // a preset name from scenarios/materials/
  std::optional<std::string> kind;      // "gdr" | "empty_cylinder"
  // "section.key=value" items applied to the file's TOML tree before binding (apply_set_overrides);
  // read_scenario(file, set) / read_scenario_with_overrides apply them, apply_overrides does not.
  std::vector<std::string> set;
};
// Applies --rpm/--seed/--material/--kind to a scenario that was read with o.set, and re-validates;
// errors name the flag. Throws std::invalid_argument when --material meets a --set material.* item (the
// preset replaces the whole [material] section, which would silently drop the --set).
void apply_overrides(Scenario& s, const ScenarioOverrides& o);

// read_scenario(file, o.set), then apply_overrides(s, o): what `vgdr run FILE <flags>` runs.
Scenario read_scenario_with_overrides(const std::filesystem::path& file, const ScenarioOverrides& o);

// The `vgdr run` flags that reproduce `o` in a child process: --rpm, --seed, --material, --kind and one
// --set per item, in that order (absent overrides give no flag).
std::vector<std::string> override_args(const ScenarioOverrides& o);

}  // namespace vgdr::scenarios
