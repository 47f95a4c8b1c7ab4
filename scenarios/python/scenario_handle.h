// A scenario as the Python module holds it: the file, the overrides of `vgdr run` and the validated
// Scenario they give (read_scenario_with_overrides). Immutable: a changed key makes a new handle, so
// a value that fails validation leaves the old scenario as it was.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "scenarios/schema/scenario.h"
#include "scenarios/schema/scenario_overrides.h"

namespace vgdr::python {

class ScenarioHandle {
 public:
  // Reads `file` with the --set items `set` and the --material preset `material`; throws
  // ScenarioError (or std::invalid_argument for a --material meeting a --set material.* item).
  ScenarioHandle(const std::string& file, std::vector<std::string> set, std::optional<std::string> material);

  const std::string& file() const { return file_; }  // absolute, as `vgdr run` stores it
  const scenarios::ScenarioOverrides& overrides() const { return overrides_; }
  const scenarios::Scenario& scenario() const { return scenario_; }
  const std::string& values_text() const { return values_; }

 private:
  std::string file_;
  scenarios::ScenarioOverrides overrides_;
  scenarios::Scenario scenario_;
  std::string values_;
};

}  // namespace vgdr::python
