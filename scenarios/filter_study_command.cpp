#include "scenarios/filter_study_command.h"

#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "dsp/filter_study.h"
#include "dsp/recording.h"
#include "scenarios/filter_study_report.h"
#include "scenarios/results_dir.h"
#include "scenarios/scenario.h"
#include "scenarios/sweep.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
dsp::LoadOptions short_record_options(double min_duration_s) {
  dsp::LoadOptions o;
  o.min_duration_s = min_duration_s;
  return o;
}
}  // namespace

int run_filter_study_command(const fs::path& scenario_file, const FilterStudyCliOptions& o, const fs::path& out_dir,
                             const fs::path& exe) {
  const Scenario base = read_scenario(scenario_file);
  const std::vector<double> speeds = o.speeds_rpm.empty() ? std::vector<double>{base.run.speed_rpm} : o.speeds_rpm;
  struct Case {
    std::string material;  // "" = scenario's own; "empty_drum" = rig only
    double rpm;
    bool control;
    fs::path dir;
  };
  std::vector<std::string> materials = o.materials;
  if (materials.empty()) materials.push_back("");
  std::vector<Case> cases;
  ResultsDir out(out_dir);
  for (double rpm : speeds) {
    for (const auto& m : materials) cases.push_back({m, rpm, m == "glass_beads", {}});
    if (o.controls) {
      cases.push_back({"empty_drum", rpm, true, {}});
      if (std::find(materials.begin(), materials.end(), "glass_beads") == materials.end()) {
        cases.push_back({"glass_beads", rpm, true, {}});
      }
    }
  }
  std::vector<std::vector<std::string>> args;
  std::vector<fs::path> logs;
  fs::create_directories(out.path("runs"));
  for (auto& c : cases) {
    const std::string name = (c.material.empty() ? base.material.name : c.material) + "_rpm" + format_number(c.rpm);
    c.dir = out.path("runs") / name;
    std::vector<std::string> a{"run", fs::absolute(scenario_file).string(), "--out", c.dir.string(), "--quiet",
                               "--rpm", format_number(c.rpm)};
    if (c.material == "empty_drum") {
      a.insert(a.end(), {"--kind", "empty_cylinder"});
    } else if (!c.material.empty()) {
      a.insert(a.end(), {"--material", c.material});
    }
    args.push_back(std::move(a));
    logs.push_back(c.dir.string() + ".log");
  }
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (run_vgdr_children(exe, args, logs, o.jobs > 0 ? o.jobs : std::max(1, cores / 2), o.quiet) > 0) {
    throw std::runtime_error("filter-study: some runs failed (see the .log files named above)");
  }
  std::vector<dsp::StudyRun> runs;
  double bed_weight_N = 0.0;  // the cohesive runs' bed weight is the RSD reference of the empty drum too
  for (const auto& c : cases) {
    std::ifstream in(c.dir / "summary.json");
    const json s = json::parse(in);
    if (s.contains("bed")) bed_weight_N = s["bed"]["mass_full_drum_equivalent_kg"].get<double>() * base.rig.gravity_m_s2;
  }
  for (const auto& c : cases) {
    std::ifstream in(c.dir / "summary.json");
    const json s = json::parse(in);
    const dsp::Recording rec = dsp::load_recording(c.dir / "record.csv", short_record_options(0.0));
    dsp::StudyRunSpec spec;
    spec.material = c.material.empty() ? base.material.name : c.material;
    spec.is_control = c.control;
    spec.truth_channel = c.material == "empty_drum" ? "" : "truth_weight_moment_about_pivot_Nm";
    spec.bed_weight_N = s.contains("bed") ? s["bed"]["mass_full_drum_equivalent_kg"].get<double>() * base.rig.gravity_m_s2
                                          : bed_weight_N;
    spec.structure.frame_mode_hz = s["rig"]["mode_frequency_hz"].get<double>();
    spec.structure.vibration_hz = base.rig.base_vibration.frequency_hz;
    spec.structure.wobble_hz = base.rig.imperfection.harmonic * c.rpm / 60.0;
    runs.push_back(dsp::study_run_from_recording(rec, spec));
  }
  dsp::FilterStudyOptions fo;
  fo.threads = 0;
  dsp::FftPlanCache cache;
  const dsp::StudyResult study = dsp::run_filter_study(runs, fo, cache);
  for (const auto& w : write_filter_study(out.staging_dir(), study)) std::cerr << "vgdr: warning: " << w << '\n';
  out.commit();
  std::printf("filter study of %zu runs written to %s (see report.md)\n", runs.size(), out.final_dir().string().c_str());
  return 0;
}

}  // namespace vgdr::scenarios
