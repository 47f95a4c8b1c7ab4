#include "scenarios/studies/calibrate.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <stdexcept>

#include "dsp/format.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/studies/calibration_output.h"
#include "scenarios/studies/calibration_reuse.h"
#include "scenarios/studies/calibration_model.h"
#include "scenarios/studies/run_summary.h"
#include "scenarios/studies/staged_study.h"
#include "scenarios/studies/sweep.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// "LO:HI" with min_lo <= LO < HI <= max_hi (LO > 0 when positive_lo); errors name `flag`.
std::pair<double, double> parse_range(const std::string& text, const std::string& flag, double min_lo, double max_hi,
                                      bool positive_lo) {
  const std::string allowed = flag + " \"" + text + "\": expected LO:HI with " +
                              (positive_lo ? std::string("0") : format_number(min_lo)) + (positive_lo ? " < " : " <= ") +
                              "LO < HI <= " + format_number(max_hi);
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw std::invalid_argument(allowed);
  double lo = 0.0, hi = 0.0;
  try {
    std::size_t used_lo = 0, used_hi = 0;
    lo = std::stod(text.substr(0, colon), &used_lo);
    hi = std::stod(text.substr(colon + 1), &used_hi);
    if (used_lo != colon || used_hi != text.size() - colon - 1) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw std::invalid_argument(allowed);
  }
  if (!(lo >= min_lo) || (positive_lo && !(lo > 0.0)) || !(hi > lo) || !(hi <= max_hi))
    throw std::invalid_argument(allowed);
  return {lo, hi};
}

// Everything the calibration needs, checked before anything is written.
struct Plan {
  Scenario base;                  // the scenario with the --set items (and the farm's thread count)
  std::vector<std::string> set;   // those items, for every run
  CalibrationTargets targets;
  std::pair<double, double> k_range, mu_range;
};

void check_counts(const CalibrationOptions& o) {
  auto in = [](int v, int lo, int hi) { return v >= lo && v <= hi; };
  auto range = [](int lo, int hi) { return "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]"; };
  if (!in(o.design_points, kMinDesignPoints, kMaxCalibrationPoints))
    throw_invalid_value("--design-points", o.design_points, range(kMinDesignPoints, kMaxCalibrationPoints));
  if (!in(o.refine_points, 0, kMaxCalibrationPoints))
    throw_invalid_value("--refine-points", o.refine_points, range(0, kMaxCalibrationPoints));
  if (!in(o.seeds, 1, kMaxCalibrationSeeds)) throw_invalid_value("--seeds", o.seeds, range(1, kMaxCalibrationSeeds));
  if (o.fit_mu_pp && !in(o.mu_points, kMinMuPoints, kMaxCalibrationPoints))
    throw_invalid_value("--mu-points", o.mu_points,
                        range(kMinMuPoints, kMaxCalibrationPoints) + " (the surrogate interpolates between friction columns)");
  check_study_farm_flags(o.farm);
}

Plan checked_plan(const fs::path& scenario_file, const CalibrationOptions& o) {
  check_counts(o);
  Plan p;
  p.set = o.set;
  for (const std::string& item : threads_set_items(o.farm)) p.set.push_back(item);
  for (const std::string& item : p.set) {
    for (const char* key : {"material.bond_number=", "material.mu_s_pp=", "material.mu_d_pp=", "run.speed_rpm=",
                            "run.seed="}) {
      if (item.rfind(key, 0) == 0)
        throw std::invalid_argument("--set " + item + ": the calibration sets this key in every run itself");
    }
  }
  p.base = read_scenario(scenario_file, p.set);
  if (p.base.run.kind != "gdr")
    throw std::invalid_argument(scenario_file.string() + ": run.kind = \"" + p.base.run.kind +
                                "\"; calibrate needs a bed (kind \"gdr\")");
  p.targets = calibration_targets(o.targets, p.base.analysis);
  if (p.targets.dilation_percent && !o.fit_mu_pp)
    throw std::invalid_argument("--target-dilation-percent needs --fit mu_pp (the dilation fixes the friction)");
  if (o.fit_mu_pp && !p.targets.dilation_percent)
    throw std::invalid_argument("--fit mu_pp needs --target-dilation-percent (RSD alone cannot tell K from friction)");
  p.k_range = parse_range(o.k_range, "--k-range", 0.0, kMaxCalibrationBondNumber, true);
  if (o.fit_mu_pp) p.mu_range = parse_range(o.mu_range, "--mu-range", o.mu_dynamic_gap, 2.0, false);
  return p;
}

// One point of the design: K, and mu_s_pp with --fit mu_pp.
struct Point {
  double K = 0.0;
  std::optional<double> mu;
};
std::string point_tag(const Point& p) {
  std::string tag = "K";
  tag.append(format_number(p.K));
  if (p.mu) tag.append("_mu").append(format_number(*p.mu));
  return tag;
}

// A run's folder name: "<point tag>_<rpm tag>_seed<seed>".
std::string run_name(const Point& p, double rpm, std::int64_t seed) {
  return point_tag(p) + "_" + sweep_rpm_tag(rpm) + "_seed" + std::to_string(seed);
}

// One run: a point at a speed with a seed, in its folder.
struct Job {
  Point point;
  double rpm = 0.0;
  std::int64_t seed = 0;
  int batch = 1;
  fs::path dir;
};

// A design point's mu_d_pp: mu_s_pp - gap rounded to the digits of the design's values (k_digits), so
// that it is the decimal the presets would write (0.3 - 0.1 gives 0.2, not 0.19999999999999998) and a
// point at the scenario's own friction is the scenario's friction to the last bit (--reuse-runs).
double design_dynamic_friction(double mu_s_pp, const CalibrationOptions& o) {
  const double mu_d = dynamic_friction(mu_s_pp, o.mu_dynamic_gap);
  return mu_d > 0.0 ? round_significant(mu_d, o.k_digits) : 0.0;
}

ScenarioOverrides job_overrides(const Job& j, const Plan& p, const CalibrationOptions& o) {
  ScenarioOverrides ov;
  ov.speed_rpm = j.rpm;
  ov.seed = j.seed;
  ov.set = p.set;
  ov.set.push_back("material.bond_number=" + format_number(j.point.K));
  if (j.point.mu) {
    ov.set.push_back("material.mu_s_pp=" + format_number(*j.point.mu));
    ov.set.push_back("material.mu_d_pp=" + format_number(design_dynamic_friction(*j.point.mu, o)));
  }
  return ov;
}

std::vector<Job> jobs_for(const std::vector<Point>& points, const Plan& p, const CalibrationOptions& o,
                          const ResultsDir& out, int batch) {
  std::vector<Job> jobs;
  for (const Point& pt : points) {
    for (double rpm : p.targets.speeds_rpm) {
      for (int s = 0; s < o.seeds; ++s) {
        Job j{pt, rpm, p.base.run.seed + s, batch, {}};
        j.dir = out.path(run_name(pt, rpm, j.seed));
        jobs.push_back(j);
      }
    }
  }
  return jobs;
}

// The runs taken from earlier calibrations (--reuse-runs): this calibration's run name and the folder
// it was copied from.
using ReusedRuns = std::vector<std::pair<std::string, std::string>>;

// Copies into j.dir the first source's run that is the same run as job `j` (reusable_run), when j.dir
// does not exist yet; records it in `reused`, as it does a run copied before an interruption.
void reuse_run(const Job& j, const Scenario& resolved, const std::vector<ReuseSource>& sources, ReusedRuns& reused) {
  if (fs::exists(j.dir)) {
    if (const auto from = reused_from(j.dir)) reused.emplace_back(j.dir.filename().string(), *from);
    return;
  }
  if (sources.empty()) return;
  const particles::Material& m = resolved.material.dem;
  const CalibrationRunIdentity identity{j.rpm, j.seed, m.bond_number, m.mu_s_pp, m.mu_d_pp};
  const std::string name = j.dir.filename().string();
  const std::string twin = run_name(Point{j.point.K, std::nullopt}, j.rpm, j.seed);
  for (const ReuseSource& s : sources) {
    if (const auto from = reusable_run(s, name, twin, identity)) {
      copy_run_folder(*from, j.dir);
      reused.emplace_back(name, from->string());
      return;
    }
  }
}

// Runs the jobs not finished yet on the farm (finished ones are kept, checkpointed ones continue, the
// same runs of earlier calibrations are copied).
void run_jobs(const std::vector<Job>& jobs, const fs::path& scenario_file, const Plan& p, const CalibrationOptions& o,
              const ResultsDir& out, RunFarm& farm, const std::vector<ReuseSource>& sources, ReusedRuns& reused) {
  std::vector<FarmRun> runs;
  const std::size_t reused_before = reused.size();
  for (const Job& j : jobs) {
    const ScenarioOverrides ov = job_overrides(j, p, o);
    const Scenario resolved = read_scenario_with_overrides(scenario_file, ov);
    reuse_run(j, resolved, sources, reused);
    if (auto r = unfinished_run(j.dir, child_run_args(scenario_file, j.dir, ov), resolved, o.farm.quiet))
      runs.push_back(std::move(*r));
  }
  if (reused.size() > reused_before)
    std::cerr << "vgdr: calibrate: " << reused.size() - reused_before << " of the batch's " << jobs.size()
              << " runs are earlier calibrations' (--reuse-runs), " << runs.size() << " to run\n";
  if (runs.empty()) return;
  run_study_runs(farm, runs, study_farm_settings(o.farm, p.base, scenario_file, out.staging_dir()), "calibrate",
                 "; after fixing the cause, continue with the same command and --resume (finished runs are kept)");
}

// The results of finished jobs, from their summary.json.
std::vector<CalibrationRunResult> read_run_results(const std::vector<Job>& jobs) {
  std::vector<CalibrationRunResult> out;
  for (const Job& j : jobs) {
    const RunSummary s = RunSummary::read(j.dir);
    CalibrationRunResult r;
    r.name = j.dir.filename().string();
    r.batch = j.batch;
    r.K = j.point.K;
    r.mu_s_pp = j.point.mu;
    r.speed_rpm = j.rpm;
    r.seed = j.seed;
    r.rsd_percent = s.number({"rsd_percent"});
    r.rsd_se_percent = s.optional_number({"rsd_se_percent"});  // null where the record is too short for it
    r.dilation_percent = s.number({"bed", "dilation_percent"});
    out.push_back(r);
  }
  return out;
}

// The first batch's design points: K log-spaced over the range (x mu equally spaced with --fit mu_pp),
// rounded to the digits a run folder holds.
std::vector<Point> first_design(const Plan& p, const CalibrationOptions& o) {
  std::vector<double> ks;
  for (double k : log_spaced(p.k_range.first, p.k_range.second, o.design_points))
    ks.push_back(round_significant(k, o.k_digits));
  for (std::size_t i = 1; i < ks.size(); ++i) {
    if (ks[i] == ks[i - 1])
      throw std::invalid_argument("--design-points " + std::to_string(o.design_points) + " over --k-range " +
                                  o.k_range + " gives K values closer than " + std::to_string(o.k_digits) +
                                  " significant digits; use fewer points or a wider range");
  }
  std::vector<Point> pts;
  for (double k : ks) {
    if (!o.fit_mu_pp) {
      pts.push_back({k, std::nullopt});
      continue;
    }
    for (int m = 0; m < o.mu_points; ++m) {
      const double mu = p.mu_range.first + (p.mu_range.second - p.mu_range.first) * m / (o.mu_points - 1);
      pts.push_back({k, round_significant(mu, o.k_digits)});
    }
  }
  return pts;
}

// The request a --resume must repeat.
json request_json(const fs::path& scenario_file, const Plan& p, const CalibrationOptions& o) {
  json r = scenario_request_json(scenario_file);
  json targets = json::array();
  for (const RsdTarget& t : p.targets.per_speed)
    targets.push_back({{"speed_rpm", t.speed_rpm}, {"rsd_percent", t.rsd_percent}, {"se_percent", t.se_percent}});
  r["targets_per_speed"] = targets;
  if (p.targets.flow_index) r["target_flow_index"] = {p.targets.flow_index->value, p.targets.flow_index->se};
  if (p.targets.dilation_percent)
    r["target_dilation_percent"] = {p.targets.dilation_percent->value, p.targets.dilation_percent->se};
  r["fit_mu_pp"] = o.fit_mu_pp;
  r["k_range"] = o.k_range;
  r["design_points"] = o.design_points;
  r["refine_points"] = o.refine_points;
  r["seeds"] = o.seeds;
  if (o.fit_mu_pp) r["mu_range"] = o.mu_range, r["mu_points"] = o.mu_points;
  r["set"] = p.set;
  return r;
}

}  // namespace

int run_calibration(const fs::path& scenario_file, const CalibrationOptions& o, const fs::path& out_dir,
                    RunFarm& farm) {
  const Plan p = checked_plan(scenario_file, o);
  const std::vector<Point> design = first_design(p, o);
  {  // every run's overrides are valid before anything is written
    Job probe{design.front(), p.targets.speeds_rpm.front(), p.base.run.seed, 1, {}};
    for (double rpm : p.targets.speeds_rpm) {
      probe.rpm = rpm;
      (void)read_scenario_with_overrides(scenario_file, job_overrides(probe, p, o));
    }
  }
  const json request = request_json(scenario_file, p, o);
  std::vector<ReuseSource> sources;
  const std::string shared_settings = shared_run_settings(p.base);  // p.base: the scenario with p.set
  for (const std::string& dir : o.reuse_runs) {
    sources.push_back(reuse_source(dir, request, shared_settings));
    if (!sources.back().same_scenario_text)
      std::cerr << "vgdr: calibrate: --reuse-runs " << dir << ": that calibration's scenario differs from this one's "
                << "only in names, descriptions and paper values (and in the K and friction every run sets), so its "
                   "runs are this calibration's runs where K, friction, speed and seed agree\n";
  }
  ResultsDir out(out_dir, ResultsDir::KeepPartial{o.resume});
  const StudyLock lock(out.staging_dir(), "calibration.lock", "calibration");
  check_or_store_request(out.path("calibration_request.json"), request, o.resume, "calibration");
  if (o.resume) remove_abandoned_temporaries(out.staging_dir());

  ReusedRuns reused;
  const std::vector<Job> first = jobs_for(design, p, o, out, 1);
  run_jobs(first, scenario_file, p, o, out, farm, sources, reused);
  const CalibrationModelInput in{p.base, p.targets, p.k_range, p.mu_range, o};
  std::vector<CalibrationRunResult> results = read_run_results(first);
  std::vector<std::string> warnings = design_warnings(in, results);
  for (const std::string& w : warnings) std::cerr << "vgdr: warning: " << w << '\n';

  std::vector<Point> refined;
  for (const auto& [K, mu] : refined_points(in, results)) refined.push_back({K, mu});
  const std::vector<Job> second = jobs_for(refined, p, o, out, 2);
  run_jobs(second, scenario_file, p, o, out, farm, sources, reused);
  for (const CalibrationRunResult& r : read_run_results(second)) results.push_back(r);

  CalibrationReport report = calibration_report(in, results);
  report.warnings.insert(report.warnings.begin(), warnings.begin(), warnings.end());
  write_file_atomically(out.path("calibrated_material.toml"), calibrated_material_toml(p.base, report, o.command_line));
  json result = calibration_json(scenario_file, report, o.command_line);
  if (!reused.empty()) {
    json list = json::array();
    for (const auto& [name, from] : reused) list.push_back({{"run", name}, {"copied_from", from}});
    result["reused_runs"] = list;
  }
  write_file_atomically(out.path("calibration.json"), result.dump(2) + "\n");
  const std::string plot_warning = write_calibration_plots(out.staging_dir(), report);
  std::error_code ec;
  fs::remove(lock.file(), ec);  // the flock itself ends with the object
  out.commit();
  if (!plot_warning.empty()) std::cerr << "vgdr: warning: " << plot_warning << '\n';
  std::printf("calibrated: K = %s (68 %% interval %s%s .. %s%s), chi2 %.3g over %d targets\n",
              format_number(report.K.best, 4).c_str(), report.K.lo_open ? "<= " : "",
              format_number(report.K.lo, 3).c_str(), report.K.hi_open ? ">= " : "", format_number(report.K.hi, 3).c_str(),
              report.chi2_min, report.targets);
  if (report.mu_s_pp)
    std::printf("            mu_s_pp = %s (68 %% interval %s .. %s)\n", format_number(report.mu_s_pp->best, 3).c_str(),
                format_number(report.mu_s_pp->lo, 3).c_str(), format_number(report.mu_s_pp->hi, 3).c_str());
  if (!reused.empty())
    std::printf("reused %zu finished runs of earlier calibrations (--reuse-runs; listed in calibration.json)\n",
                reused.size());
  std::printf("results in %s\n", out.final_dir().string().c_str());
  return 0;
}

}  // namespace vgdr::scenarios
