// Bindings of the scenario files: a scenario is its file plus the overrides `vgdr run` takes
// (--set items, --material), read and validated by read_scenario_with_overrides, so a bad value raises
// the CLI's error (ScenarioError, a ValueError, naming the key, the value and the allowed range).
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "scenarios/python/bindings.h"
#include "scenarios/python/scenario_handle.h"

namespace vgdr::python {

ScenarioHandle::ScenarioHandle(const std::string& file, std::vector<std::string> set,
                               std::optional<std::string> material)
    : file_(std::filesystem::absolute(file).lexically_normal().string()) {
  overrides_.set = std::move(set);
  overrides_.material = std::move(material);
  scenario_ = scenarios::read_scenario_with_overrides(file_, overrides_);
  values_ = scenarios::scenario_values_text(scenario_);
}

void register_scenario(py::module_& m) {
  py::class_<ScenarioHandle, std::shared_ptr<ScenarioHandle>>(
      m, "ScenarioHandle", "a scenario file with its overrides, read and validated as `vgdr run FILE --set ...` does")
      .def(py::init<const std::string&, std::vector<std::string>, std::optional<std::string>>(), py::arg("file"),
           py::arg("set"), py::arg("material"))
      .def_property_readonly("file", &ScenarioHandle::file)
      .def_property_readonly("set", [](const ScenarioHandle& s) { return s.overrides().set; })
      .def_property_readonly("material", [](const ScenarioHandle& s) { return s.overrides().material; })
      .def_property_readonly("kind", [](const ScenarioHandle& s) { return s.scenario().run.kind; })
      .def("values_text", &ScenarioHandle::values_text,
           "every key with its value, one 'dotted.key = value' line each (scenario_values_text)");
  m.def("default_scenario_file", [] { return scenarios::default_scenario_file().string(); },
        "the scenario `vgdr run` runs without one (scenarios/default.toml of the source tree)");
  m.def("scenario_reference_markdown", &scenarios::scenario_reference_markdown,
        "the reference of every scenario key (what `vgdr scenario-reference` prints)");
}

}  // namespace vgdr::python
