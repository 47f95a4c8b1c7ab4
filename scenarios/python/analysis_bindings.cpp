// Bindings of the analysis: a recording from numpy arrays or a file, dsp::analyze with the options
// `vgdr analyze` builds from its flags (make_analysis_options), the flow index. Arrays of a result are
// views of the C++ vectors where they are stored as such.
#include <pybind11/stl.h>

#include <filesystem>
#include <optional>
#include <string>

#include "dsp/analysis.h"
#include "dsp/format.h"
#include "dsp/recording.h"
#include "dsp/statistics.h"
#include "scenarios/cli/commands.h"
#include "scenarios/python/bindings.h"
#include "scenarios/report/analysis_report.h"

namespace vgdr::python {
namespace {

using dsp::AnalysisResult;
using dsp::Recording;

// The unit of a load array from its name ("N", "kg", "lbf", "counts"), as `vgdr analyze --unit`.
dsp::LoadUnit load_unit(const std::string& unit) {
  scenarios::AnalyzeCliOptions cli;
  cli.unit = unit;
  return scenarios::make_load_options(cli, 0.0).default_unit;
}

// A recording from arrays: the load [unit] sampled at the times `time_s` [s] (uniform within the
// loader's jitter tolerance) or at `sample_rate_hz`. Validated as a loaded file is.
using Samples = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::vector<double> to_vector(const Samples& a) { return {a.data(), a.data() + a.size()}; }

std::shared_ptr<Recording> make_recording(const std::optional<Samples>& times, const Samples& load_samples,
                                          std::optional<double> sample_rate_hz, const std::string& unit,
                                          std::optional<double> speed_rpm, const std::string& source) {
  std::optional<std::vector<double>> time_s;
  if (times) time_s = to_vector(*times);
  std::vector<double> load = to_vector(load_samples);
  auto rec = std::make_shared<Recording>();
  rec->unit = load_unit(unit);
  rec->load_column_name = std::string("load_") + dsp::unit_suffix(rec->unit);
  rec->speed_rpm = speed_rpm;
  rec->source = source;
  if (time_s) {
    if (time_s->size() != load.size()) {
      throw std::invalid_argument("time_s has " + std::to_string(time_s->size()) + " samples, load " +
                                  std::to_string(load.size()) + ": they must be the same length");
    }
    dsp::LoadOptions lo;
    lo.sample_rate_hz = sample_rate_hz;
    const dsp::TimeAxis axis = dsp::time_axis(*time_s, lo);
    rec->sample_rate_hz = axis.sample_rate_hz;
    rec->start_time_s = axis.start_time_s;
  } else {
    if (!sample_rate_hz) throw std::invalid_argument("give time_s or sample_rate_hz");
    rec->sample_rate_hz = *sample_rate_hz;
  }
  rec->load = std::move(load);
  dsp::validate(*rec);
  return rec;
}

// Writes `rec` as record.csv is written, under a temporary name renamed when complete.
void write_csv_atomically(const Recording& rec, const std::string& path) {
  const std::filesystem::path tmp = path + ".tmp";
  dsp::write_recording_csv(tmp, rec);
  std::filesystem::rename(tmp, path);
}

// `vgdr analyze`'s reading of a recording file (make_load_options, load_recording).
std::shared_ptr<Recording> read_recording(const std::string& path, std::optional<double> sample_rate_hz,
                                          const std::string& load_column, const std::string& unit,
                                          double min_duration_s) {
  scenarios::AnalyzeCliOptions cli;
  cli.sample_rate_hz = sample_rate_hz;
  cli.load_column = load_column;
  cli.unit = unit;
  return std::make_shared<Recording>(dsp::load_recording(path, scenarios::make_load_options(cli, min_duration_s)));
}

// The options `vgdr analyze --band lo:hi --filter ... ` builds (errors name the flag).
dsp::AnalysisOptions analysis_options(double band_lo_hz, double band_hi_hz, const std::string& filter,
                                      int butterworth_order, const std::string& spectrum,
                                      std::optional<double> density_kg_m3, std::optional<double> bed_mass_kg,
                                      std::optional<std::string> calibration, std::size_t n_peaks,
                                      std::optional<std::string> rsd_reference, std::optional<std::string> rig_scenario) {
  scenarios::AnalyzeCliOptions cli;
  cli.rsd_reference = rsd_reference;
  cli.rig_scenario = rig_scenario;
  cli.band = format_number(band_lo_hz) + ":" + format_number(band_hi_hz);
  cli.filter = filter;
  cli.butterworth_order = butterworth_order;
  cli.spectrum = spectrum;
  cli.density_kg_m3 = density_kg_m3;
  cli.bed_mass_kg = bed_mass_kg;
  cli.calibration = calibration;
  cli.n_peaks = n_peaks;
  return scenarios::make_analysis_options(cli);
}

// An analysis and the options it ran with (the summary needs both).
struct Analysis {
  AnalysisResult result;
  dsp::AnalysisOptions options;
};

py::list peaks_list(const std::vector<dsp::Peak>& peaks) {
  py::list out;
  for (const auto& p : peaks) out.append(py::dict(py::arg("frequency_hz") = p.frequency_hz, py::arg("power") = p.power));
  return out;
}

py::dict avalanches_dict(const dsp::AvalancheStats& a) {
  py::list events;
  for (const auto& e : a.events) {
    events.append(py::dict(py::arg("onset_time_s") = e.onset_time_s, py::arg("end_time_s") = e.end_time_s,
                           py::arg("amplitude") = e.amplitude));
  }
  return py::dict(py::arg("count") = a.events.size(), py::arg("threshold") = a.threshold,
                  py::arg("mean_amplitude") = a.mean_amplitude, py::arg("sd_amplitude") = a.sd_amplitude,
                  py::arg("mean_interval_s") = a.mean_interval_s, py::arg("sd_interval_s") = a.sd_interval_s,
                  py::arg("rate_hz") = a.rate_hz, py::arg("events") = events,
                  py::arg("histogram_edges") = copy_of(a.histogram_edges),
                  py::arg("histogram_counts") = a.histogram_counts);
}

// One measurement for the flow index: (speed_rpm, rsd_percent[, rsd_se_percent]).
dsp::FlowIndex flow_index(const std::vector<std::tuple<double, double, std::optional<double>>>& measurements) {
  std::vector<dsp::SpeedRsd> m;
  for (const auto& [rpm, rsd, se] : measurements) m.push_back({rpm, rsd, se});
  return dsp::flow_index(m);
}

void register_recording(py::module_& m) {
  py::class_<Recording, std::shared_ptr<Recording>>(
      m, "Recording", "A uniformly sampled load-cell record (dsp::Recording): load, its unit, extra channels.")
      .def_readonly("sample_rate_hz", &Recording::sample_rate_hz, "sample rate [Hz]")
      .def_readonly("start_time_s", &Recording::start_time_s, "time of the first sample [s]")
      .def_readonly("speed_rpm", &Recording::speed_rpm, "drum speed [rpm] or None")
      .def_readonly("source", &Recording::source, "where it came from")
      .def_readonly("load_column_name", &Recording::load_column_name, "e.g. 'load_N'")
      .def_property_readonly("unit", [](const Recording& r) { return std::string(dsp::unit_suffix(r.unit)); },
                             "unit of `load`: 'N', 'kg', 'lbf' or 'counts'")
      .def_property_readonly("load", [](py::object self) { return view_of(self.cast<const Recording&>().load, self); },
                             "the load signal (read-only view, no copy) in `unit`")
      .def_property_readonly(
          "time_s",
          [](const Recording& r) {
            std::vector<double> t(r.load.size());
            for (std::size_t i = 0; i < t.size(); ++i) t[i] = r.start_time_s + static_cast<double>(i) / r.sample_rate_hz;
            return copy_of(t);
          },
          "sample times [s]: start_time_s + i / sample_rate_hz (the time_s column record.csv writes)")
      .def_property_readonly(
          "channel_names",
          [](const Recording& r) {
            std::vector<std::string> names;
            for (const auto& [name, values] : r.extra_channels) names.push_back(name);
            return names;
          },
          "names of the extra channels (a simulated record's truth channels), in file order")
      .def(
          "channel",
          [](py::object self, const std::string& name) {
            for (const auto& [n, values] : self.cast<const Recording&>().extra_channels) {
              if (n == name) return view_of(values, self);
            }
            throw py::key_error("no channel '" + name + "' in this recording");
          },
          py::arg("name"), "the extra channel `name` (read-only view, no copy)")
      .def("__len__", [](const Recording& r) { return r.load.size(); })
      .def("write_csv", &write_csv_atomically, py::arg("path"),
           "writes the record as vgdr writes record.csv (shortest round-trip numbers), atomically");
  m.def("make_recording", &make_recording, py::arg("time_s"), py::arg("load"), py::arg("sample_rate_hz"),
        py::arg("unit"), py::arg("speed_rpm"), py::arg("source"));
  m.def("read_recording", &read_recording, py::arg("path"), py::arg("sample_rate_hz"), py::arg("load_column"),
        py::arg("unit"), py::arg("min_duration_s"));
}

void register_result(py::module_& m) {
  py::class_<dsp::AnalysisOptions>(m, "AnalysisOptions", "validated analysis options (dsp::AnalysisOptions)")
      .def_readonly("band_lo_hz", &dsp::AnalysisOptions::band_lo_hz)
      .def_readonly("band_hi_hz", &dsp::AnalysisOptions::band_hi_hz)
      .def_readonly("bed_weight_N", &dsp::AnalysisOptions::bed_weight_N);
  m.def("analysis_options", &analysis_options, py::arg("band_lo_hz"), py::arg("band_hi_hz"), py::arg("filter"),
        py::arg("butterworth_order"), py::arg("spectrum"), py::arg("density_kg_m3"), py::arg("bed_mass_kg"),
        py::arg("calibration"), py::arg("n_peaks"), py::arg("rsd_reference"), py::arg("rig_scenario"));
  auto r = [](const Analysis& a) -> const AnalysisResult& { return a.result; };
  py::class_<Analysis, std::shared_ptr<Analysis>>(m, "Analysis", "one analysed record (dsp::AnalysisResult)")
      .def_property_readonly("rsd_percent", [r](const Analysis& a) { return r(a).rsd_percent; })
      .def_property_readonly("rsd_se_percent", [r](const Analysis& a) { return r(a).rsd_se_percent; })
      .def_property_readonly("rsd_block_percent", [](py::object self) {
        return view_of(self.cast<const Analysis&>().result.rsd_block_percent, self); })
      .def_property_readonly("rsd_reference", [r](const Analysis& a) { return std::string(dsp::to_string(r(a).rsd_reference)); })
      .def_property_readonly("rsd_reference_value", [r](const Analysis& a) { return r(a).rsd_reference_value; })
      .def_property_readonly("sd", [r](const Analysis& a) { return r(a).sd; })
      .def_property_readonly("variance", [r](const Analysis& a) { return r(a).variance; })
      .def_property_readonly("mean", [r](const Analysis& a) { return r(a).mean; })
      .def_property_readonly("raw_mean", [r](const Analysis& a) { return r(a).raw_mean; })
      .def_property_readonly("raw_sd", [r](const Analysis& a) { return r(a).raw_sd; })
      .def_property_readonly("signal_unit", [r](const Analysis& a) { return r(a).signal_unit; })
      .def_property_readonly("band_hz", [r](const Analysis& a) { return std::make_pair(r(a).band_lo_hz, r(a).band_hi_hz); })
      .def_property_readonly("sample_rate_hz", [r](const Analysis& a) { return r(a).sample_rate_hz; })
      .def_property_readonly("duration_s", [r](const Analysis& a) { return r(a).duration_s; })
      .def_property_readonly("speed_rpm", [r](const Analysis& a) { return r(a).speed_rpm; })
      .def_property_readonly("filtered", [](py::object self) {
        return view_of(self.cast<const Analysis&>().result.filtered, self); })
      .def_property_readonly("frequency_hz", [](py::object self) {
        return view_of(self.cast<const Analysis&>().result.spectrum.frequency_hz, self); })
      .def_property_readonly("psd", [](py::object self) {
        return view_of(self.cast<const Analysis&>().result.spectrum.psd, self); })
      .def_property_readonly("peaks", [r](const Analysis& a) { return peaks_list(r(a).peaks); })
      .def_property_readonly("peaks_in_band", [r](const Analysis& a) { return peaks_list(r(a).peaks_in_band); })
      .def_property_readonly("avalanches", [r](const Analysis& a) { return avalanches_dict(r(a).avalanches); })
      .def_property_readonly("warnings", [r](const Analysis& a) { return r(a).warnings; })
      .def("summary_json", [](const Analysis& a) { return scenarios::analysis_summary_json(a.result, a.options).dump(); });
  m.def(
      "analyze",
      [](const Recording& rec, const dsp::AnalysisOptions& options) {
        return std::make_shared<Analysis>(Analysis{dsp::analyze(rec, options), options});
      },
      py::arg("recording"), py::arg("options"));
  m.def(
      "flow_index",
      [](const std::vector<std::tuple<double, double, std::optional<double>>>& measurements) {
        const dsp::FlowIndex fi = flow_index(measurements);
        return py::dict(py::arg("value") = fi.value, py::arg("record_se_percent") = fi.record_se_percent,
                        py::arg("ignored_speeds_rpm") = fi.ignored_speeds);
      },
      py::arg("measurements"));
}

}  // namespace

void register_analysis(py::module_& m) {
  register_recording(m);
  register_result(m);
}

}  // namespace vgdr::python
