// PYBIND11_MODULE(_vgdr): the compiled half of `import vgdr`; the names are added by the register_*
// functions of bindings.h, and run_without_gil is the one place the GIL is released.
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "scenarios/python/bindings.h"
#include "scenarios/report/version.h"
#include "scenarios/schema/schema.h"

namespace vgdr::python {

void run_without_gil(const std::function<void()>& work, const std::function<void()>& on_poll,
                     std::atomic<bool>* stop, double poll_interval_s) {
  std::mutex mutex;
  std::condition_variable finished;
  bool done = false;
  std::exception_ptr work_error;
  std::thread worker([&] {
    try {
      work();
    } catch (...) {
      work_error = std::current_exception();
    }
    const std::lock_guard<std::mutex> lock(mutex);
    done = true;
    finished.notify_all();
  });
  const auto poll = std::chrono::duration<double>(poll_interval_s);
  std::optional<py::error_already_set> python_error;  // the first one: Ctrl-C or the callback's
  for (bool last = false; !last;) {
    {
      const py::gil_scoped_release release;
      std::unique_lock<std::mutex> lock(mutex);
      finished.wait_for(lock, poll, [&] { return done; });
      last = done;
    }
    if (python_error) continue;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (on_poll) on_poll();
    } catch (py::error_already_set& e) {
      python_error.emplace(std::move(e));
      if (stop) stop->store(true);
    }
  }
  worker.join();
  if (python_error) throw *python_error;
  if (work_error) std::rethrow_exception(work_error);
}

}  // namespace vgdr::python

PYBIND11_MODULE(_vgdr, m) {
  namespace py = pybind11;
  m.doc() = "The compiled core of vgdr (the virtual gravitational displacement rheometer); use `import vgdr`.";
  m.attr("__version__") = vgdr::kVersion;
  m.attr("git_describe") = vgdr::kGitDescribe;
  m.attr("build_executable") = VGDR_BUILD_EXECUTABLE;  // the build tree's vgdr (runs.executable())
  // Bad scenario input (file, line, key, value and allowed range in the message): ValueError.
  py::register_exception<vgdr::scenarios::ScenarioError>(m, "ScenarioError", PyExc_ValueError);
  vgdr::python::register_analysis(m);
  vgdr::python::register_scenario(m);
  vgdr::python::register_runs(m);
}
