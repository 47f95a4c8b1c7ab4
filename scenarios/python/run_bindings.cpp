// Bindings of the runs: one GDR run (run_scenario, as `vgdr run`), the studies that start child
// `vgdr` processes (run_sweep, run_bond_sweep, as `vgdr sweep` / `vgdr bond-sweep`) and one hopper
// discharge (run_hopper, as `vgdr hopper`). Each runs with the GIL released (run_without_gil); a GDR
// run stops at Ctrl-C through RunOptions::stop_requested.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "particles/particle_state.h"
#include "scenarios/hopper/hopper.h"
#include "scenarios/python/bindings.h"
#include "scenarios/python/scenario_handle.h"
#include "scenarios/run/drum_bed.h"
#include "scenarios/run/run_command.h"
#include "scenarios/studies/bond_sweep.h"
#include "scenarios/studies/farm/run_farm.h"
#include "scenarios/studies/sweep.h"

namespace vgdr::python {
namespace {

namespace fs = std::filesystem;
using particles::ParticleState;

// The latest progress of a run, written by the run's thread, read by the polling Python thread.
class ProgressBox {
 public:
  void store(double time_s, double end_s) {
    const std::lock_guard<std::mutex> lock(mutex_);
    time_s_ = time_s;
    end_s_ = end_s;
    fresh_ = true;
  }
  // The progress stored since the last take, if any: (simulated time, end of the run) [s].
  std::optional<std::pair<double, double>> take() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!fresh_) return std::nullopt;
    fresh_ = false;
    return std::make_pair(time_s_, end_s_);
  }

 private:
  std::mutex mutex_;
  double time_s_ = 0.0, end_s_ = 0.0;
  bool fresh_ = false;
};

// What a finished (or stopped) GDR run hands back besides its results folder.
struct RunOutcome {
  int exit_code = 0;  // 0, scenarios::kRunStoppedExitCode (stop_at_s)
  std::string out_dir;
  std::shared_ptr<ParticleState> final_bed;  // the bed at the end (kind gdr, completed runs), else null
  std::shared_ptr<dsp::Recording> record;    // what record.csv holds (completed runs), else null
};

RunOutcome run(const ScenarioHandle& s, const std::string& out, bool quiet, std::optional<double> stop_at_s,
               bool resume, const std::function<void(double, double)>& progress) {
  scenarios::RunOptions options;
  options.quiet = quiet;
  options.stop_at_s = stop_at_s;
  options.resume = resume;
  if (resume) scenarios::check_resumed_scenario(out, s.file(), s.values_text());
  options.checkpoint_identity = scenarios::run_checkpoint_identity(s.file(), s.overrides(), s.values_text());
  std::atomic<bool> stop{false};
  options.stop_requested = &stop;
  ProgressBox box;
  options.progress = [&box](double t, double end) { box.store(t, end); };
  auto bed = std::make_shared<ParticleState>();
  if (s.scenario().run.kind == "gdr") options.final_particles = bed.get();
  auto record = std::make_shared<dsp::Recording>();
  options.final_record = record.get();
  RunOutcome outcome;
  outcome.out_dir = out;
  run_without_gil([&] { outcome.exit_code = scenarios::run_scenario(s.scenario(), out, options); },
                  [&] {
                    if (const auto p = box.take(); p && progress) progress(p->first, p->second);
                  },
                  &stop);
  if (outcome.exit_code == 0 && options.final_particles) outcome.final_bed = bed;
  if (outcome.exit_code == 0) outcome.record = record;
  return outcome;
}

// A study or hopper run on a worker thread (no stop request: Ctrl-C from a terminal reaches the
// child runs, which stop; the study's staging folder is kept for --resume).
int without_gil(const std::function<int()>& work) {
  int code = 0;
  run_without_gil([&] { code = work(); }, {}, nullptr);
  return code;
}

// An (n, 3) view of three equally long SoA arrays is not possible without a copy: a copy.
py::array_t<double> stacked(const std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& c) {
  py::array_t<double> out({static_cast<py::ssize_t>(a.size()), py::ssize_t{3}});
  auto w = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto k = static_cast<py::ssize_t>(i);
    w(k, 0) = a[i];
    w(k, 1) = b[i];
    w(k, 2) = c[i];
  }
  return out;
}

void register_final_bed(py::module_& m) {
  py::class_<ParticleState, std::shared_ptr<ParticleState>>(
      m, "ParticleState",
      "the DEM particles (SoA, world frame of the drum run: drum axis +y, z up, SI units); the 1-D arrays are "
      "read-only views, the (n, 3) arrays copies")
      .def("__len__", &ParticleState::size)
      .def_property_readonly("x_m", [](py::object self) { return view_of(self.cast<const ParticleState&>().x, self); })
      .def_property_readonly("y_m", [](py::object self) { return view_of(self.cast<const ParticleState&>().y, self); })
      .def_property_readonly("z_m", [](py::object self) { return view_of(self.cast<const ParticleState&>().z, self); })
      .def_property_readonly("vx_m_s", [](py::object self) { return view_of(self.cast<const ParticleState&>().vx, self); })
      .def_property_readonly("vy_m_s", [](py::object self) { return view_of(self.cast<const ParticleState&>().vy, self); })
      .def_property_readonly("vz_m_s", [](py::object self) { return view_of(self.cast<const ParticleState&>().vz, self); })
      .def_property_readonly("radius_m",
                             [](py::object self) { return view_of(self.cast<const ParticleState&>().radius, self); })
      .def_property_readonly("mass_kg", [](py::object self) { return view_of(self.cast<const ParticleState&>().mass, self); })
      .def_property_readonly("positions_m", [](const ParticleState& p) { return stacked(p.x, p.y, p.z); })
      .def_property_readonly("velocities_m_s", [](const ParticleState& p) { return stacked(p.vx, p.vy, p.vz); })
      .def_property_readonly("angular_velocities_rad_s", [](const ParticleState& p) { return stacked(p.wx, p.wy, p.wz); });
  py::class_<scenarios::DrumBed, std::shared_ptr<scenarios::DrumBed>>(
      m, "DrumBedFile", "a bed_final.csv (positions and radii, drum frame, SI units); arrays are read-only views")
      .def("__len__", [](const scenarios::DrumBed& b) { return b.grains.size(); })
      .def_property_readonly("meta", [](const scenarios::DrumBed& b) { return b.meta; })
      .def_property_readonly("positions_m",
                             [](py::object self) {
                               const auto& g = self.cast<const scenarios::DrumBed&>().grains;
                               constexpr auto stride = static_cast<py::ssize_t>(sizeof(scenarios::DrumBedGrain));
                               py::array_t<double> a({static_cast<py::ssize_t>(g.size()), py::ssize_t{3}},
                                                     {stride, static_cast<py::ssize_t>(sizeof(double))},
                                                     g.empty() ? nullptr : &g.front().x_m, self);
                               py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
                               return a;
                             })
      .def_property_readonly("radius_m", [](py::object self) {
        const auto& g = self.cast<const scenarios::DrumBed&>().grains;
        constexpr auto stride = static_cast<py::ssize_t>(sizeof(scenarios::DrumBedGrain));
        py::array_t<double> a({static_cast<py::ssize_t>(g.size())}, {stride}, g.empty() ? nullptr : &g.front().radius_m,
                              self);
        py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
        return a;
      });
  m.def("read_bed_file", [](const std::string& path) {
    return std::make_shared<scenarios::DrumBed>(scenarios::read_drum_bed_csv(path));
  }, py::arg("path"));
}

void register_studies(py::module_& m) {
  m.def(
      "sweep",
      [](const std::string& file, const scenarios::SweepOptions& o, const std::string& out, const std::string& exe) {
        return without_gil([&] { return scenarios::run_sweep(file, o, out, *scenarios::make_local_farm(exe)); });
      },
      py::arg("file"), py::arg("options"), py::arg("out"), py::arg("executable"));
  py::class_<scenarios::SweepOptions>(m, "SweepOptions", "the options of `vgdr sweep` (scenarios/studies/sweep.h)")
      .def(py::init<>())
      .def_readwrite("speeds_rpm", &scenarios::SweepOptions::speeds_rpm)
      .def_readwrite("seeds", &scenarios::SweepOptions::seeds)
      .def_readwrite("materials", &scenarios::SweepOptions::materials)
      .def_readwrite("set", &scenarios::SweepOptions::set)
      .def_property(
          "jobs", [](const scenarios::SweepOptions& o) { return o.farm.jobs; }, [](scenarios::SweepOptions& o, int v) { o.farm.jobs = v; })
      .def_property(
          "threads_per_run", [](const scenarios::SweepOptions& o) { return o.farm.threads_per_run; },
          [](scenarios::SweepOptions& o, int v) { o.farm.threads_per_run = v; })
      .def_property(
          "quiet", [](const scenarios::SweepOptions& o) { return o.farm.quiet; }, [](scenarios::SweepOptions& o, bool v) { o.farm.quiet = v; })
      .def_readwrite("resume", &scenarios::SweepOptions::resume)
      .def_readwrite("stop_at_s", &scenarios::SweepOptions::stop_at_s);
  py::class_<scenarios::BondSweepOptions>(m, "BondSweepOptions", "the options of `vgdr bond-sweep`")
      .def(py::init<>())
      .def_readwrite("bond_numbers", &scenarios::BondSweepOptions::bond_numbers)
      .def_readwrite("set", &scenarios::BondSweepOptions::set)
      .def_property(
          "jobs", [](const scenarios::BondSweepOptions& o) { return o.farm.jobs; }, [](scenarios::BondSweepOptions& o, int v) { o.farm.jobs = v; })
      .def_property(
          "threads_per_run", [](const scenarios::BondSweepOptions& o) { return o.farm.threads_per_run; },
          [](scenarios::BondSweepOptions& o, int v) { o.farm.threads_per_run = v; })
      .def_property(
          "quiet", [](const scenarios::BondSweepOptions& o) { return o.farm.quiet; }, [](scenarios::BondSweepOptions& o, bool v) { o.farm.quiet = v; });
  m.def(
      "bond_sweep",
      [](const std::string& file, const scenarios::BondSweepOptions& o, const std::string& out, const std::string& exe) {
        return without_gil([&] { return scenarios::run_bond_sweep(file, o, out, *scenarios::make_local_farm(exe)); });
      },
      py::arg("file"), py::arg("options"), py::arg("out"), py::arg("executable"));
  m.def(
      "hopper",
      [](const std::string& file, const std::string& out, bool quiet) {
        return without_gil([&] {
          scenarios::run_hopper(file, out, quiet);
          return 0;
        });
      },
      py::arg("file"), py::arg("out"), py::arg("quiet"));
}

}  // namespace

void register_runs(py::module_& m) {
  register_final_bed(m);
  py::class_<RunOutcome>(m, "RunOutcome", "exit code, results folder and final bed of one run")
      .def_readonly("exit_code", &RunOutcome::exit_code)
      .def_readonly("out_dir", &RunOutcome::out_dir)
      .def_readonly("final_bed", &RunOutcome::final_bed)
      .def_readonly("record", &RunOutcome::record);
  m.def("run", &run, py::arg("scenario"), py::arg("out"), py::arg("quiet"), py::arg("stop_at_s"), py::arg("resume"),
        py::arg("progress"));
  m.attr("RUN_STOPPED_EXIT_CODE") = scenarios::kRunStoppedExitCode;
  m.attr("RUN_INTERRUPTED_EXIT_CODE") = scenarios::kRunInterruptedExitCode;
  register_studies(m);
  const auto& run_failure = py::register_exception<scenarios::RunFailure>(m, "RunFailure", PyExc_RuntimeError);
  py::register_exception<scenarios::HopperRunFailure>(m, "HopperRunFailure", run_failure.ptr());
}

}  // namespace vgdr::python
