#include "scenarios/studies/sweep.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "dsp/statistics.h"
#include "rig/params.h"
#include "scenarios/report/analysis_report.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/run/run_command.h"
#include "scenarios/studies/run_summary.h"
#include "scenarios/studies/staged_study.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
struct Job {
  std::string material;  // "" = the scenario's own
  double rpm = 0.0;
  std::int64_t seed = 0;
  fs::path dir;
};

// Mean and sample standard deviation of a non-empty list; no SD for a single value (not measured).
std::pair<double, std::optional<double>> mean_sd(const std::vector<double>& v) {
  const dsp::MeanSampleSd m = dsp::mean_and_sample_sd(v);
  if (v.size() < 2) return {m.mean, std::nullopt};
  return {m.mean, m.sd};
}

// The name of material `m`'s runs and results: the scenario's own material's for "", a preset file's
// stem for a preset given by its path (".toml"), else the preset name.
std::string material_run_name(const std::string& m, const std::string& own_name) {
  if (m.empty()) return own_name;
  if (m.ends_with(".toml")) return fs::path(m).stem().string();
  return m;
}

// Refuses repeated materials, and distinct ones that name the same runs ("" is the scenario's own).
void refuse_colliding_materials(const std::vector<std::string>& materials, const std::string& own_name) {
  auto run_name = [&](const std::string& m) { return material_run_name(m, own_name); };
  for (std::size_t i = 0; i < materials.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (run_name(materials[j]) != run_name(materials[i])) continue;
      if (materials[j] == materials[i]) {
        throw std::invalid_argument("--materials " + materials[i] +
                                    " is given more than once, so two runs would share one folder; give each "
                                    "material once");
      }
      std::string msg = "--materials: \"";
      msg.append(materials[j]).append("\" and \"").append(materials[i]);
      msg.append("\" both name their runs ").append(run_name(materials[i]));
      msg.append(" (\"\" is the scenario's own material), so two runs would share one folder; give each material once");
      throw std::invalid_argument(msg);
    }
  }
}

// What identifies a sweep request: the runs it makes and the scenario text they read.
json sweep_request_json(const fs::path& scenario_file, const SweepOptions& o, const std::vector<std::string>& materials,
                        const std::vector<std::string>& set) {
  json request = scenario_request_json(scenario_file);
  request["speeds_rpm"] = o.speeds_rpm;
  request["seeds"] = o.seeds;
  request["materials"] = materials;
  request["set"] = set;
  return request;
}
}  // namespace

std::string sweep_rpm_tag(double speed_rpm) {
  char b[32];
  std::snprintf(b, sizeof b, "rpm%04.1f", speed_rpm);
  return b;
}

void refuse_colliding_values(const std::string& flag, const std::vector<double>& values, std::string (*tag)(double)) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (values[j] == values[i]) {
        std::string msg = flag;
        msg.append(" ").append(format_number(values[i]));
        msg.append(" is given more than once, so two runs would share one folder; give each value once");
        throw std::invalid_argument(msg);
      }
      const std::string t = tag(values[i]);
      if (tag(values[j]) != t) continue;
      std::string msg = flag;
      msg.append(": ").append(format_number(values[j])).append(" and ").append(format_number(values[i]));
      msg.append(" both give the run folder tag \"").append(t);
      msg.append("\" (rounded to 0.1), so their runs would share one folder; give values at least 0.1 apart");
      throw std::invalid_argument(msg);
    }
  }
}

namespace {

// The sweep's materials ("" = the scenario's own) once every flag and every run's overrides are
// checked: nothing is written before.
std::vector<std::string> checked_materials(const Scenario& base, const SweepOptions& o) {
  if (o.speeds_rpm.empty()) throw std::invalid_argument("--rpm: give at least one speed");
  if (o.seeds < 1) throw std::invalid_argument("--seeds must be >= 1");
  check_study_farm_flags(o.farm);
  // Two runs sharing one folder would overwrite each other's checkpoint and results.
  refuse_colliding_values("--rpm", o.speeds_rpm, sweep_rpm_tag);
  std::vector<std::string> materials = o.materials.empty() ? std::vector<std::string>{""} : o.materials;
  refuse_colliding_materials(materials, base.material.name);
  for (const auto& m : materials) {  // validate every override before any run starts
    for (double rpm : o.speeds_rpm) {
      Scenario s = base;
      ScenarioOverrides ov;
      ov.speed_rpm = rpm;
      ov.set = o.set;
      if (!m.empty()) ov.material = m;
      apply_overrides(s, ov);
    }
  }
  return materials;
}

// The sweep's runs, per material, speed and seed, in the staging folder of `out`.
std::vector<Job> sweep_jobs(const Scenario& base, const std::vector<std::string>& materials, const SweepOptions& o,
                            const ResultsDir& out) {
  std::vector<Job> jobs;
  for (const auto& m : materials) {
    for (double rpm : o.speeds_rpm) {
      for (int k = 0; k < o.seeds; ++k) {
        Job j{m, rpm, base.run.seed + k, {}};
        j.dir = out.path(material_run_name(m, base.material.name) + "_" + sweep_rpm_tag(rpm) + "_seed" +
                         std::to_string(j.seed));
        jobs.push_back(j);
      }
    }
  }
  return jobs;
}

// Runs the jobs not finished yet (a run with a checkpoint continues from it) on the farm, with `set`
// (the sweep's --set items and the farm's thread count). Throws std::runtime_error when any failed;
// returns how many stopped at --stop-at-s.
int run_unfinished(const std::vector<Job>& jobs, const fs::path& scenario_file, const Scenario& base,
                   const SweepOptions& o, const std::vector<std::string>& set, const ResultsDir& out, RunFarm& farm) {
  std::vector<FarmRun> runs;
  for (const Job& j : jobs) {
    ScenarioOverrides ov;
    ov.speed_rpm = j.rpm;
    ov.seed = j.seed;
    if (!j.material.empty()) ov.material = j.material;
    ov.set = set;
    Scenario resolved = base;
    apply_overrides(resolved, ov);
    if (auto run = unfinished_run(j.dir, child_run_args(scenario_file, j.dir, ov), resolved, o.farm.quiet, o.stop_at_s))
      runs.push_back(std::move(*run));
  }
  if (runs.empty()) return 0;
  const FarmSettings settings = study_farm_settings(o.farm, base, scenario_file, out.staging_dir());
  return run_study_runs(farm, runs, settings, "sweep",
                        "; after fixing the cause, continue with --resume (finished runs are kept)")
      .stopped();
}

// What the finished runs add up to: sweep.json's object, the curves of the plots, sweep.csv's columns.
struct SweepTables {
  json result;
  std::vector<std::pair<std::string, std::vector<SpeedResult>>> curves;
  std::vector<std::vector<double>> csv_cols = std::vector<std::vector<double>>(6);
  double total_run_wall_s = 0.0;  // simulation wall time of every run, summed over their segments
};

// The runs of material `m` at `rpm`: mean and SD over seeds into `t` (the material's speeds, the runs'
// timing and the CSV row of material number `material_index`), each seed's RSD into `per_seed`.
SpeedResult add_speed(const std::vector<Job>& jobs, const std::string& m, const std::string& name,
                      std::size_t material_index, double rpm,
                      std::map<std::int64_t, std::vector<dsp::SpeedRsd>>& per_seed, SweepTables& t) {
  std::vector<double> rsd, sd;
  std::vector<std::optional<double>> rsd_se;  // the runs' record-length SEs
  std::string unit;
  for (const auto& j : jobs) {
    if (j.material != m || j.rpm != rpm) continue;
    const RunSummary s = RunSummary::read(j.dir);
    rsd.push_back(s.number({"rsd_percent"}));
    sd.push_back(s.number({"filtered", "sd"}));
    unit = s.text({"signal_unit"});
    // absent from summaries written before vgdr measured it; null where the record is too short for it
    rsd_se.push_back(s.optional_number({"rsd_se_percent"}));
    per_seed[j.seed].push_back({rpm, rsd.back(), rsd_se.back()});
    const double run_wall_s = s.optional_number({"timing", "simulation_wall_time_s"}).value_or(0.0);
    t.total_run_wall_s += run_wall_s;
    t.result["runs"].push_back(
        {{"run", j.dir.filename().string()},
         {"simulation_wall_time_s", run_wall_s},
         {"simulation_cpu_time_s", s.optional_number({"timing", "simulation_cpu_time_s"}).value_or(0.0)},
         {"segments", static_cast<int>(s.optional_number({"timing", "segments"}).value_or(1.0))},
         {"particles", static_cast<std::int64_t>(s.number({"bed", "particles"}))}});
  }
  const auto [r_mu, r_sd] = mean_sd(rsd);
  const std::optional<double> r_record_se = dsp::standard_error_of_mean(rsd_se);  // the records' own share
  const auto [s_mu, s_sd] = mean_sd(sd);
  t.result["materials"][name]["speeds"].push_back(
      {{"speed_rpm", rpm}, {"rsd_percent_mean", r_mu}, {"rsd_percent_sd", json_or_null(r_sd)},
       {"rsd_percent_record_se", json_or_null(r_record_se)}, {"sd_mean", s_mu},
       {"sd_sd", json_or_null(s_sd)}, {"signal_unit", unit}, {"runs", rsd.size()}});
  const double not_measured = std::numeric_limits<double>::quiet_NaN();  // an empty CSV field
  t.csv_cols[0].push_back(static_cast<double>(material_index));
  t.csv_cols[1].push_back(rpm);
  t.csv_cols[2].push_back(r_mu);
  t.csv_cols[3].push_back(r_sd.value_or(not_measured));
  t.csv_cols[4].push_back(s_mu);
  t.csv_cols[5].push_back(s_sd.value_or(not_measured));
  return {rpm, r_mu, r_sd, s_mu, s_sd, unit};
}

// The flow index of material `name` per seed, its mean and SD over seeds into `material` (sweep.json's
// entry), and its line on stdout; a note instead when no seed has the speeds it needs.
void add_flow_index(const std::string& name, const std::map<std::int64_t, std::vector<dsp::SpeedRsd>>& per_seed,
                    json& material) {
  std::vector<double> fis;
  std::string fi_error;
  std::vector<std::optional<double>> fi_record_ses;  // each seed's flow-index record-length SE
  for (const auto& [seed, list] : per_seed) {
    try {
      const dsp::FlowIndex fi = dsp::flow_index(list);
      fis.push_back(fi.value);
      fi_record_ses.push_back(fi.record_se_percent);
    } catch (const std::invalid_argument& e) {
      if (fi_error.empty()) fi_error = e.what();
    }
  }
  if (fis.empty()) {
    material["flow_index"] = nullptr;
    material["flow_index_note"] = fi_error;
    return;
  }
  const auto [mu, sd] = mean_sd(fis);
  // The records' own share of the SE of the mean over seeds (the seed spread includes it).
  const std::optional<double> record_se = dsp::standard_error_of_mean(fi_record_ses);
  material["flow_index"] = mu;
  material["flow_index_sd"] = json_or_null(sd);
  material["flow_index_record_se"] = json_or_null(record_se);
  material["flow_index_seeds"] = fis.size();
  char se_text[64] = "";
  if (record_se) std::snprintf(se_text, sizeof se_text, ", record-length SE %.2g", *record_se);
  if (sd) {
    std::printf("%s: flow index %.4g +- %.2g (n = %zu seeds%s)\n", name.c_str(), mu, *sd, fis.size(), se_text);
  } else {
    std::printf("%s: flow index %.4g, n = 1 (spread between beds not measured%s)\n", name.c_str(), mu, se_text);
  }
}

// Aggregates the finished runs: per material and speed, mean and SD over seeds; flow index per seed
// and its spread.
SweepTables sweep_tables(const fs::path& scenario_file, const Scenario& base, const SweepOptions& o,
                         const std::vector<std::string>& materials, const std::vector<Job>& jobs) {
  SweepTables t;
  t.result["scenario"] = scenario_file.string();
  t.result["definition"] = "RSD [%] = 100 SD(band-passed load-cell signal) / bed weight; flow index = mean RSD over "
                           "5, 10, 15, 20 rpm; spread = SD over seeds (null with one seed: not measured); record_se = "
                           "the records' own (record-length) standard error of the mean over seeds, from each run's "
                           "rsd_se_percent (null when a summary lacks it)";
  t.result["seeds"] = o.seeds;
  for (std::size_t mi = 0; mi < materials.size(); ++mi) {
    const std::string& m = materials[mi];
    const std::string name = material_run_name(m, base.material.name);
    std::vector<SpeedResult> curve;
    std::map<std::int64_t, std::vector<dsp::SpeedRsd>> per_seed;
    for (double rpm : o.speeds_rpm) curve.push_back(add_speed(jobs, m, name, mi, rpm, per_seed, t));
    add_flow_index(name, per_seed, t.result["materials"][name]);
    t.curves.push_back({name, curve});
  }
  t.result["simulation_wall_time_s_total"] = t.total_run_wall_s;
  return t;
}

}  // namespace

int run_sweep(const fs::path& scenario_file, const SweepOptions& o, const fs::path& out_dir, RunFarm& farm) {
  std::vector<std::string> set = o.set;
  for (const std::string& item : threads_set_items(o.farm)) set.push_back(item);
  const Scenario base = read_scenario(scenario_file, set);
  const std::vector<std::string> materials = checked_materials(base, o);
  ResultsDir out(out_dir, ResultsDir::KeepPartial{o.resume});
  const StudyLock lock(out.staging_dir(), "sweep.lock", "sweep");
  check_or_store_request(out.path("sweep_request.json"), sweep_request_json(scenario_file, o, materials, set), o.resume,
                         "sweep");
  // Staging folders of runs killed with the sweep (no run is alive: the lock is ours).
  if (o.resume) remove_abandoned_temporaries(out.staging_dir());
  const std::vector<Job> jobs = sweep_jobs(base, materials, o, out);
  if (const int stopped = run_unfinished(jobs, scenario_file, base, o, set, out, farm); stopped > 0) {
    std::printf("%d of %zu runs stopped at t = %s s with a checkpoint; the runs are in %s; continue with the same "
                "command and --resume\n",
                stopped, jobs.size(), format_number(*o.stop_at_s).c_str(), out.staging_dir().string().c_str());
    return 3;
  }
  SweepTables t = sweep_tables(scenario_file, base, o, materials, jobs);
  t.result["farm"] = farm.describe();  // of the last segment when the sweep was resumed
  write_file_atomically(out.path("sweep.json"), t.result.dump(2) + "\n");
  write_csv(out.path("sweep.csv"), {"material_index", "speed_rpm", "rsd_percent_mean", "rsd_percent_sd", "sd_mean", "sd_sd"},
            t.csv_cols);
  std::string w = write_sd_vs_rpm_plot(out.staging_dir(), "sd_vs_rpm", t.curves, false);
  write_sd_vs_rpm_plot(out.staging_dir(), "rsd_vs_rpm", t.curves, true);
  std::error_code ec;
  fs::remove(lock.file(), ec);  // the flock itself ends with the object
  out.commit();
  if (!w.empty()) std::cerr << "vgdr: warning: " << w << '\n';
  std::printf("results in %s\n", out.final_dir().string().c_str());
  return 0;
}

}  // namespace vgdr::scenarios
