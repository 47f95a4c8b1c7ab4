#include "scenarios/sweep.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "dsp/statistics.h"
#include "rig/params.h"
#include "scenarios/analysis_report.h"
#include "scenarios/results_dir.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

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

namespace {
struct Job {
  std::string material;  // "" = the scenario's own
  double rpm = 0.0;
  std::int64_t seed = 0;
  fs::path dir;
};

// Mean and sample standard deviation (0 for a single value) of a non-empty list.
std::pair<double, double> mean_sd(const std::vector<double>& v) {
  double mu = 0.0, var = 0.0;
  for (double x : v) mu += x;
  mu /= static_cast<double>(v.size());
  for (double x : v) var += (x - mu) * (x - mu);
  return {mu, v.size() > 1 ? std::sqrt(var / static_cast<double>(v.size() - 1)) : 0.0};
}

std::string rpm_tag(double rpm) {
  char b[32];
  std::snprintf(b, sizeof b, "rpm%04.1f", rpm);
  return b;
}

// Runs `argv` as a child process with stdout/stderr to `log`; returns its exit status.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log, int omp_threads) {
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    std::FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (f) ::dup2(::fileno(stdout), 2);
    ::setenv("OMP_NUM_THREADS", std::to_string(omp_threads).c_str(), 1);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  return pid;
}
}  // namespace

std::vector<std::string> child_run_args(const fs::path& scenario_file, const fs::path& out_dir,
                                        const ScenarioOverrides& o) {
  std::vector<std::string> a{"run", fs::absolute(scenario_file).string(), "--out", out_dir.string(), "--quiet"};
  const std::vector<std::string> flags = override_args(o);
  a.insert(a.end(), flags.begin(), flags.end());
  return a;
}

int parallel_runs(int jobs) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return jobs > 0 ? jobs : std::max(1, cores / 2);
}

int run_vgdr_children(const fs::path& exe, const std::vector<std::vector<std::string>>& args,
                      const std::vector<fs::path>& logs, int parallel, bool quiet) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  parallel = std::max(1, parallel);
  const int omp = std::max(1, cores / parallel);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0;
  int failures = 0;
  while (done < args.size()) {
    while (next < args.size() && static_cast<int>(running.size()) < parallel) {
      std::vector<std::string> full{exe.string()};
      full.insert(full.end(), args[next].begin(), args[next].end());
      running[spawn(full, logs[next], omp)] = next;
      if (!quiet) std::cerr << "vgdr: started " << logs[next].stem().string() << '\n';
      ++next;
    }
    int status = 0;
    const pid_t pid = ::wait(&status);
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok) {
      ++failures;
      std::cerr << "vgdr: run " << logs[it->second].stem().string() << " failed; see " << logs[it->second].string() << '\n';
    } else if (!quiet) {
      std::cerr << "vgdr: finished " << logs[it->second].stem().string() << " (" << done + 1 << "/" << args.size() << ")\n";
    }
    running.erase(it);
    ++done;
  }
  return failures;
}

int run_sweep(const fs::path& scenario_file, const SweepOptions& o, const fs::path& out_dir, const fs::path& exe) {
  Scenario base = read_scenario(scenario_file, o.set);
  if (o.speeds_rpm.empty()) throw std::invalid_argument("--rpm: give at least one speed");
  if (o.seeds < 1) throw std::invalid_argument("--seeds must be >= 1");
  std::vector<std::string> materials = o.materials.empty() ? std::vector<std::string>{""} : o.materials;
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
  ResultsDir out(out_dir);
  std::vector<Job> jobs;
  for (const auto& m : materials) {
    for (double rpm : o.speeds_rpm) {
      for (int k = 0; k < o.seeds; ++k) {
        Job j{m, rpm, base.run.seed + k, {}};
        j.dir = out.path((m.empty() ? base.material.name : m) + "_" + rpm_tag(rpm) + "_seed" + std::to_string(j.seed));
        jobs.push_back(j);
      }
    }
  }
  const int parallel = parallel_runs(o.jobs);
  std::vector<std::vector<std::string>> args;
  std::vector<fs::path> logs;
  for (const Job& j : jobs) {
    ScenarioOverrides ov;
    ov.speed_rpm = j.rpm;
    ov.seed = j.seed;
    if (!j.material.empty()) ov.material = j.material;
    ov.set = o.set;
    args.push_back(child_run_args(scenario_file, j.dir, ov));
    logs.push_back(j.dir.string() + ".log");
  }
  const int failures = run_vgdr_children(exe, args, logs, parallel, o.quiet);
  if (failures > 0) throw std::runtime_error(std::to_string(failures) + " sweep runs failed (logs kept in " +
                                             out.staging_dir().string() + " until this error; rerun to retry)");

  // Aggregate: per material and speed, mean and SD over seeds; flow index per seed and its spread.
  json result;
  result["scenario"] = scenario_file.string();
  result["definition"] = "RSD [%] = 100 SD(band-passed load-cell signal) / bed weight; flow index = mean RSD over "
                         "5, 10, 15, 20 rpm; spread = SD over seeds";
  std::vector<std::pair<std::string, std::vector<SpeedResult>>> curves;
  std::vector<std::vector<double>> csv_cols(6);
  for (const auto& m : materials) {
    const std::string name = m.empty() ? base.material.name : m;
    std::vector<SpeedResult> curve;
    std::map<std::int64_t, std::vector<dsp::SpeedRsd>> per_seed;
    for (double rpm : o.speeds_rpm) {
      std::vector<double> rsd, sd;
      std::string unit;
      for (const auto& j : jobs) {
        if (j.material != m || j.rpm != rpm) continue;
        std::ifstream in(j.dir / "summary.json");
        const json s = json::parse(in);
        rsd.push_back(s["rsd_percent"].get<double>());
        sd.push_back(s["filtered"]["sd"].get<double>());
        unit = s["signal_unit"].get<std::string>();
        per_seed[j.seed].push_back({rpm, rsd.back()});
      }
      const auto [r_mu, r_sd] = mean_sd(rsd);
      const auto [s_mu, s_sd] = mean_sd(sd);
      curve.push_back({rpm, r_mu, r_sd, s_mu, s_sd, unit});
      result["materials"][name]["speeds"].push_back(
          {{"speed_rpm", rpm}, {"rsd_percent_mean", r_mu}, {"rsd_percent_sd", r_sd}, {"sd_mean", s_mu},
           {"sd_sd", s_sd}, {"signal_unit", unit}, {"runs", rsd.size()}});
      csv_cols[0].push_back(static_cast<double>(&m - materials.data()));
      csv_cols[1].push_back(rpm);
      csv_cols[2].push_back(r_mu);
      csv_cols[3].push_back(r_sd);
      csv_cols[4].push_back(s_mu);
      csv_cols[5].push_back(s_sd);
    }
    std::vector<double> fis;
    for (const auto& [seed, list] : per_seed) {
      try {
        fis.push_back(dsp::flow_index(list).value);
      } catch (const std::invalid_argument&) {
      }
    }
    if (!fis.empty()) {
      const auto [mu, sd] = mean_sd(fis);
      result["materials"][name]["flow_index"] = mu;
      result["materials"][name]["flow_index_sd"] = sd;
      std::printf("%s: flow index %.4g +- %.2g (%zu seeds)\n", name.c_str(), mu, sd, fis.size());
    } else {
      result["materials"][name]["flow_index"] = nullptr;
      result["materials"][name]["flow_index_note"] = "needs runs at 5, 10, 15 and 20 rpm";
    }
    curves.push_back({name, curve});
  }
  write_file_atomically(out.path("sweep.json"), result.dump(2) + "\n");
  write_csv(out.path("sweep.csv"), {"material_index", "speed_rpm", "rsd_percent_mean", "rsd_percent_sd", "sd_mean", "sd_sd"},
            csv_cols);
  std::string w = write_sd_vs_rpm_plot(out.staging_dir(), "sd_vs_rpm", curves, false);
  write_sd_vs_rpm_plot(out.staging_dir(), "rsd_vs_rpm", curves, true);
  out.commit();
  if (!w.empty()) std::cerr << "vgdr: warning: " << w << '\n';
  std::printf("results in %s\n", out.final_dir().string().c_str());
  return 0;
}

}  // namespace vgdr::scenarios
