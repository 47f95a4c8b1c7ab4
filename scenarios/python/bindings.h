// The compiled part of the Python module `vgdr` (`vgdr._vgdr`, pybind11): thin bindings of the very
// functions the `vgdr` command calls (dsp::analyze, read_scenario_with_overrides, run_scenario,
// run_sweep, run_bond_sweep, run_hopper). The pure-Python layer (scenarios/python/vgdr/) adds the
// conveniences (dicts, pandas, default folders). Each register_* adds one group of names to `m`.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <memory>
#include <span>
#include <vector>

namespace vgdr::python {

namespace py = pybind11;

// dsp: Recording, AnalysisResult, analyze, read_recording, flow_index.
void register_analysis(py::module_& m);
// scenarios: Scenario (load a file, read and set keys by dotted name, the CLI's validation).
void register_scenario(py::module_& m);
// runs: run, sweep, bond_sweep, hopper, the final bed.
void register_runs(py::module_& m);

// A read-only numpy view of `values` (no copy) kept alive by `owner`, the Python object that owns
// the vector. Precondition: `values` outlives `owner` and is not resized while a view exists.
inline py::array_t<double> view_of(const std::vector<double>& values, py::handle owner) {
  py::array_t<double> a({static_cast<py::ssize_t>(values.size())}, {static_cast<py::ssize_t>(sizeof(double))},
                        values.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// A numpy array copied from `values` (for values computed on the fly).
inline py::array_t<double> copy_of(std::span<const double> values) {
  py::array_t<double> a(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

// Runs `work` on a worker thread with the GIL released, so that other Python threads run meanwhile.
// Every `poll_interval_s` the calling thread takes the GIL back, calls `on_poll` (a progress callback;
// may raise) and checks for signals (Ctrl-C). A Python exception from either sets `stop` (the run's
// stop request, may be null) and is re-raised once `work` has returned; an exception of `work` is
// re-raised as it is. Precondition: the GIL is held by the calling thread.
void run_without_gil(const std::function<void()>& work, const std::function<void()>& on_poll,
                     std::atomic<bool>* stop, double poll_interval_s = 0.1);

}  // namespace vgdr::python
