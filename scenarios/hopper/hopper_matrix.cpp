// `vgdr hopper-matrix`: the paper's Table 4 grid (materials x cone angles x orifices, seeds per cell).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "scenarios/hopper/hopper.h"
#include "scenarios/hopper/hopper_cells.h"
#include "scenarios/hopper/hopper_output.h"
#include "scenarios/hopper/regime_map.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/studies/run_summary.h"
#include "scenarios/studies/staged_study.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
namespace ph = particles::hopper;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The grid, checked before any run.
struct Matrix {
  HopperScenario base;
  std::vector<MaterialSpec> mats;
  std::vector<std::string> material_args;  // each material as given (a preset name or a preset file)
  std::vector<double> angles_deg, orifices_in;
  int seeds = 1;
  bool similarity_inch = false;  // --material-file: D/d = orifice_in x 0.0254 m / d (the K*d rule)
  std::size_t n_cols() const { return angles_deg.size() * orifices_in.size(); }
  // The paper's regime (Table 4, the preset's paper_hopper_regimes) at material m, angle a, orifice o.
  std::optional<ph::HopperRegime> paper(std::size_t m, std::size_t a, std::size_t o) const {
    return paper_regime_at(mats[m].paper_hopper_regimes, angles_deg[a], orifices_in[o]);
  }
  bool any_paper() const {
    for (const MaterialSpec& m : mats)
      if (!m.paper_hopper_regimes.empty()) return true;
    return false;
  }
  double orifice_over_d(std::size_t o) const { return orifices_in[o] * base.hopper.particle_diameters_per_inch; }
  // The paper's MEASURED GDR flow index (Faqih et al. 2006, Table 3) carried by the preset
  // (MaterialSpec::paper_flow_index, -1 = not measured: empty cell), not a simulated one.
  std::string flow_index_text(std::size_t m) const {
    return mats[m].paper_flow_index >= 0.0 ? format_number(mats[m].paper_flow_index) : std::string();
  }
};

// Job j = cell * seeds + k runs cell (m, a, o) with hopper.seed = base seed + k; with one seed the
// job (and run_<j> folder) numbering is the single-seed matrix's.
struct Job {
  std::size_t m, a, o;
  int k;
  HopperRunResult r;
  std::string error;
};

Matrix checked_matrix(const std::vector<std::string>& materials, const std::vector<double>& angles_deg,
                      const std::vector<double>& orifices_in, const fs::path& base_scenario, int seeds,
                      bool similarity_inch) {
  if (seeds < 1 || seeds > kMaxHopperMatrixSeeds) {
    std::ostringstream os;
    os << "hopper-matrix: seeds = " << seeds << " is outside the allowed range [1, " << kMaxHopperMatrixSeeds << "]";
    throw std::invalid_argument(os.str());
  }
  Matrix x{load_hopper_scenario(base_scenario), {}, materials, angles_deg, orifices_in, seeds, similarity_inch};
  if (similarity_inch)
    x.base.hopper.particle_diameters_per_inch = similarity_diameters_per_inch(x.base.hopper.particle_diameter_m);
  if (x.base.hopper.seed > std::numeric_limits<std::int64_t>::max() - (seeds - 1)) {
    std::ostringstream os;
    os << base_scenario.string() << ": hopper.seed = " << x.base.hopper.seed << " + " << seeds - 1
       << " (the last seed of --seeds " << seeds << ") overflows a 64-bit integer";
    throw std::invalid_argument(os.str());
  }
  if (materials.empty() || angles_deg.empty() || orifices_in.empty())
    throw std::invalid_argument("hopper-matrix: materials, angles and orifices must not be empty");
  for (const auto& m : materials) {
    x.mats.push_back(load_material_preset(m));
    if (fill_kind(x.base.hopper) == ph::FillKind::drum_bed) check_drum_bed_material(x.base.drum_bed, x.mats.back(), x.base.hopper);
  }
  for (double a : angles_deg) {
    HopperSpec h = x.base.hopper;
    h.wall_angle_deg = a;
    validate(h);
  }
  for (std::size_t o = 0; o < orifices_in.size(); ++o) {
    HopperSpec h = x.base.hopper;
    h.orifice_over_d = x.orifice_over_d(o);
    validate(h);
  }
  return x;
}

std::int64_t seed_of(const Matrix& x, const Job& job) { return x.base.hopper.seed + job.k; }

// The child `vgdr hopper` arguments of job `j`: the base scenario with the cell's material, angle,
// orifice and seed, one DEM thread (or --threads-per-run), no VTK, into <staging>/run_<j>.
std::vector<std::string> job_args(const Matrix& x, const Job& job, std::size_t j, const fs::path& base_scenario,
                                  const fs::path& staging, int threads) {
  std::vector<std::string> a{"hopper", fs::absolute(base_scenario).string(), "--out",
                             (staging / ("run_" + std::to_string(j))).string(), "--quiet",
                             "--material", x.material_args[job.m]};
  const std::vector<std::string> set{
      "hopper.wall_angle_deg=" + format_number(x.angles_deg[job.a]),
      "hopper.orifice_over_d=" + format_number(x.orifice_over_d(job.o)),
      "hopper.seed=" + std::to_string(seed_of(x, job)), "hopper.vtk_interval_s=0",
      "dem.threads=" + std::to_string(threads)};
  for (const std::string& item : set) a.insert(a.end(), {"--set", item});
  return a;
}

// A finished run's statistics from its summary.json (the numbers regimes.csv and cells.csv use); a
// statistic the run could not measure is null there (NaN here, an empty CSV field).
ph::FlowStatistics read_run_stats(const fs::path& run_dir) {
  const RunSummary s = RunSummary::read(run_dir);
  ph::FlowStatistics st;
  const std::string code = s.text({"regime"});
  const std::optional<ph::HopperRegime> regime = hopper_regime_from_code(code);
  if (!regime) throw std::runtime_error(s.file().string() + ": regime \"" + code + "\" is not a regime code");
  st.regime = *regime;
  st.steady_rate_kg_s = s.optional_number({"steady_rate_kg_s"}).value_or(kNaN);
  st.discharged_fraction = s.optional_number({"discharged_fraction"}).value_or(kNaN);
  st.wall_to_core_speed_ratio = s.optional_number({"wall_to_core_speed_ratio"}).value_or(kNaN);
  st.stagnant_fraction = s.optional_number({"stagnant_fraction"}).value_or(kNaN);
  st.section_stagnant_fraction = s.optional_number({"section_stagnant_fraction"}).value_or(kNaN);
  return st;
}

// The error a failed run wrote: the last "vgdr: error: " line of its log, else how it ended.
std::string run_error(const fs::path& log, const FarmRunEnd& end) {
  std::ifstream in(log);
  std::string line, last;
  const std::string prefix = "vgdr: error: ";
  while (std::getline(in, line))
    if (line.rfind(prefix, 0) == 0) last = line.substr(prefix.size());
  if (!last.empty()) return last;
  return end.signal ? "killed by signal " + std::to_string(end.signal) : "exit code " + std::to_string(end.exit_code);
}

int hopper_run_threads(const StudyFarmFlags& flags) { return flags.threads_per_run > 0 ? flags.threads_per_run : 1; }

// Runs the jobs not finished yet on the farm (a finished run, resumed, keeps its folder: `vgdr hopper`
// writes it atomically); a run that failed keeps its message in Job::error.
void run_jobs(const Matrix& x, std::vector<Job>& jobs, const fs::path& base_scenario, const fs::path& staging,
              RunFarm& farm, const StudyFarmFlags& flags) {
  const int threads = hopper_run_threads(flags);  // hopper runs: 1 unless asked
  std::vector<FarmRun> runs;
  std::vector<std::size_t> job_of_run;
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const fs::path dir = staging / ("run_" + std::to_string(j));
    if (fs::exists(dir / kRunSummaryFile)) {
      jobs[j].r.stats = read_run_stats(dir);
      if (!flags.quiet) std::cerr << "hopper-matrix: " << dir.filename().string() << " finished already: kept\n";
      continue;
    }
    runs.push_back({dir.filename().string(), job_args(x, jobs[j], j, base_scenario, staging, threads),
                    dir.string() + ".log", 1.0});
    job_of_run.push_back(j);
  }
  if (runs.empty()) return;
  FarmSettings settings;
  settings.jobs = flags.jobs;
  settings.threads_per_run = threads;
  settings.quiet = flags.quiet;
  settings.results_dir = staging;
  settings.scenario_file = fs::absolute(base_scenario);
  const FarmOutcome out = farm.run(runs, settings);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const fs::path dir = staging / runs[i].name;
    if (out.ends[i].finished() && fs::exists(dir / kRunSummaryFile)) {
      jobs[job_of_run[i]].r.stats = read_run_stats(dir);
    } else {
      jobs[job_of_run[i]].error = run_error(runs[i].log, out.ends[i]);
    }
  }
}

// What identifies a matrix: the runs it makes and the base scenario text they read.
nlohmann::json matrix_request_json(const Matrix& x, const fs::path& base_scenario, const StudyFarmFlags& flags) {
  nlohmann::json request = scenario_request_json(base_scenario);
  request["materials"] = x.material_args;
  request["angles_deg"] = x.angles_deg;
  request["orifices_in"] = x.orifices_in;
  request["seeds"] = x.seeds;
  request["similarity_inch"] = x.similarity_inch;
  request["threads_per_run"] = hopper_run_threads(flags);
  return request;
}

void write_regimes_csv(const Matrix& x, const std::vector<Job>& jobs, std::ostream& csv) {
  csv << "run,seed,material,paper_flow_index,wall_angle_deg,orifice_in,orifice_over_d,regime,steady_rate_kg_s,discharged_fraction,wall_to_core_speed_ratio,stagnant_fraction,section_stagnant_fraction,error\n";
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const Job& b = jobs[j];
    csv << j << ',' << seed_of(x, b) << ',' << x.mats[b.m].name << ',' << x.flow_index_text(b.m) << ',' << x.angles_deg[b.a]
        << ',' << x.orifices_in[b.o] << ',' << x.orifice_over_d(b.o) << ','
        << (b.error.empty() ? ph::regime_code(b.r.stats.regime) : "ERR") << ',' << b.r.stats.steady_rate_kg_s << ','
        << b.r.stats.discharged_fraction << ',' << b.r.stats.wall_to_core_speed_ratio << ',' << b.r.stats.stagnant_fraction
        << ',' << b.r.stats.section_stagnant_fraction << ",\"" << b.error << "\"\n";
  }
}

// Per cell: the seeds aggregated (scenarios/hopper/hopper_cells.h), cell = (m * n_angles + a) * n_orifices + o.
std::vector<HopperCellSummary> summarize_cells(const Matrix& x, const std::vector<Job>& jobs) {
  const auto n_seeds = static_cast<std::size_t>(x.seeds);
  std::vector<HopperCellSummary> cells;
  for (std::size_t c = 0; c * n_seeds < jobs.size(); ++c) {
    std::vector<HopperSeedRun> runs;
    for (std::size_t k = 0; k < n_seeds; ++k) {
      const Job& b = jobs[c * n_seeds + k];
      runs.push_back({b.error.empty(), b.r.stats.regime, b.r.stats.discharged_fraction, b.r.stats.steady_rate_kg_s});
    }
    cells.push_back(summarize_hopper_cell(runs));
  }
  return cells;
}

// The paper's regime of cell c (cell = m * n_cols + a * n_orifices + o) against its majority.
PaperComparison paper_comparison(const Matrix& x, const Job& first_seed, const HopperCellSummary& s) {
  return {x.paper(first_seed.m, first_seed.a, first_seed.o), s.majority};
}

void write_cells_csv(const Matrix& x, const std::vector<Job>& jobs, const std::vector<HopperCellSummary>& cells,
                     std::ostream& ccsv) {
  ccsv << "material,paper_flow_index,wall_angle_deg,orifice_in,orifice_over_d,seeds,first_seed,majority_regime,tie,"
          "label,MF,FF,IF,NF,ERR,flowed_fraction,discharged_fraction_mean,discharged_fraction_sd,"
          "steady_rate_mean_kg_s,steady_rate_sd_kg_s,paper_regime,same_regime_as_paper,same_flow_as_paper\n";
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const Job& b = jobs[c * static_cast<std::size_t>(x.seeds)];
    const HopperCellSummary& s = cells[c];
    ccsv << x.mats[b.m].name << ',' << x.flow_index_text(b.m) << ',' << x.angles_deg[b.a] << ',' << x.orifices_in[b.o] << ','
         << x.orifice_over_d(b.o) << ',' << x.seeds << ',' << x.base.hopper.seed << ','
         << (s.majority ? ph::regime_code(*s.majority) : "ERR") << ',' << (s.tie ? 1 : 0) << ",\"" << hopper_cell_label(s)
         << "\"," << s.counts[0] << ',' << s.counts[1] << ',' << s.counts[2] << ',' << s.counts[3] << ',' << s.errors
         << ',' << s.flowed_fraction << ',' << s.discharged_fraction_mean << ',' << s.discharged_fraction_sd << ','
         << s.steady_rate_mean_kg_s << ',' << s.steady_rate_sd_kg_s << ',';
    // The paper's regime (blank: no entry) and the agreement of this cell (blank: not compared).
    const PaperComparison pc = paper_comparison(x, b, s);
    const HopperAgreement one = count_agreement({pc});
    ccsv << (pc.paper ? ph::regime_code(*pc.paper) : "") << ',';
    if (one.compared == 1) ccsv << one.same_regime << ',' << one.same_flow;
    else ccsv << ',';
    ccsv << '\n';
  }
}

// The header rows of a regimes.md table (one column per angle x orifice).
void write_md_header(const Matrix& x, std::ostream& md) {
  for (double a : x.angles_deg)
    for (double o : x.orifices_in) md << ' ' << a << " deg / " << o << " in |";
  md << "\n|---|---|";
  for (std::size_t i = 0; i < x.n_cols(); ++i) md << "---|";
  md << '\n';
}

// The Table-4 map (scenarios/hopper/regime_map.h): rows = materials, columns = angle x orifice, each
// cell the paper's regime beside the majority with its seed count.
RegimeMapInput regime_map_input(const Matrix& x, const std::vector<HopperCellSummary>& cells) {
  RegimeMapInput in;
  in.title = "hopper regimes: the paper's Table 4 and vgdr";
  if (x.seeds > 1) in.title.append(" (majority of ").append(std::to_string(x.seeds)).append(" seeds)");
  in.x_label = "cone wall angle from the horizontal [deg] / orifice [in.]";
  for (double a : x.angles_deg)
    for (double o : x.orifices_in) in.column_labels.push_back(format_number(a) + "°/" + format_number(o));
  for (const MaterialSpec& m : x.mats) in.row_labels.push_back(m.name);
  for (std::size_t m = 0; m < x.mats.size(); ++m)
    for (std::size_t a = 0; a < x.angles_deg.size(); ++a)
      for (std::size_t o = 0; o < x.orifices_in.size(); ++o) {
        const HopperCellSummary& c = cells[m * x.n_cols() + a * x.orifices_in.size() + o];
        in.cells.push_back({x.paper(m, a, o), c.majority, hopper_majority_count_text(c)});
      }
  return in;
}

// With several seeds: discharged fraction and steady rate, mean +- sample SD per cell.
void write_md_spread_table(const Matrix& x, const std::vector<HopperCellSummary>& cells, std::ostream& md) {
  md << "\n## Discharged fraction and steady rate over the seeds (mean ± sample SD)\n\n"
        "Each cell: discharged fraction; steady mass flow rate in g/s (least-squares slope between 20 % and 80 % "
        "of the discharged mass; 0 for a run that discharged nothing).\n\n| material | flow index (paper) |";
  write_md_header(x, md);
  auto pm = [](double mean, double sd, double scale, int digits) {
    std::ostringstream t;
    t.setf(std::ios::fixed);
    t.precision(digits);
    t << mean * scale;
    if (std::isfinite(sd)) t << " ± " << sd * scale;
    return t.str();
  };
  for (std::size_t m = 0; m < x.mats.size(); ++m) {
    md << "| " << x.mats[m].name << " | " << x.flow_index_text(m) << " |";
    for (std::size_t col = 0; col < x.n_cols(); ++col) {
      const HopperCellSummary& c = cells[m * x.n_cols() + col];
      if (c.runs == c.errors) {
        md << " ERR |";
        continue;
      }
      md << ' ' << pm(c.discharged_fraction_mean, c.discharged_fraction_sd, 1.0, 2) << "; "
         << pm(c.steady_rate_mean_kg_s, c.steady_rate_sd_kg_s, 1e3, 1) << " g/s |";
    }
    md << '\n';
  }
}

// The orifice mapping and each material's Bond number at the hopper's grains, as regimes.md states them.
void write_md_scale(const Matrix& x, std::ostream& md) {
  const double d = x.base.hopper.particle_diameter_m;
  md << "Orifices: D/d = orifice_in x ";
  if (x.similarity_inch)
    md << format_number(kMetresPerInch) << " m / d = orifice_in x " << format_number(x.base.hopper.particle_diameters_per_inch)
       << " (d = " << format_number(d) << " m; the K*d rule of --material-file, docs/hopper.md).";
  else
    md << format_number(x.base.hopper.particle_diameters_per_inch) << " (hopper.particle_diameters_per_inch, d = "
       << format_number(d) << " m).";
  md << " Bond number K at these grains:";
  for (std::size_t m = 0; m < x.mats.size(); ++m)
    md << (m ? "," : "") << ' ' << x.mats[m].name << " K = " << format_number(dem_material_for(x.mats[m], d).bond_number, 6);
  md << ".\n\n";
}

// With paper regimes (the presets' paper_hopper_regimes): per material the agreement counts, and the
// cells as "paper / vgdr".
void write_md_paper(const Matrix& x, const std::vector<HopperCellSummary>& cells, std::ostream& md) {
  md << "\n## Against the paper (Faqih et al. 2006, Table 4; the presets' paper_hopper_regimes)\n\n"
        "Same regime: the majority is the paper's regime; flow vs no flow: both NF or both flowing (MF, FF, IF). "
        "Cells without a paper entry, and cells whose every run failed, are not compared.\n\n"
        "| material | paper cells in this grid | compared | same regime | right on flow vs no flow |\n|---|---|---|---|---|\n";
  std::vector<PaperComparison> all;
  for (std::size_t m = 0; m < x.mats.size(); ++m) {
    std::vector<PaperComparison> row;
    for (std::size_t a = 0; a < x.angles_deg.size(); ++a)
      for (std::size_t o = 0; o < x.orifices_in.size(); ++o)
        row.push_back({x.paper(m, a, o), cells[m * x.n_cols() + a * x.orifices_in.size() + o].majority});
    all.insert(all.end(), row.begin(), row.end());
    const HopperAgreement g = count_agreement(row);
    md << "| " << x.mats[m].name << " | " << g.paper_cells << " | " << g.compared << " | " << g.same_regime << " of "
       << g.compared << " | " << g.same_flow << " of " << g.compared << " |\n";
  }
  const HopperAgreement t = count_agreement(all);
  md << "| all | " << t.paper_cells << " | " << t.compared << " | " << t.same_regime << " of " << t.compared << " | "
     << t.same_flow << " of " << t.compared << " |\n\nEach cell: paper / vgdr (– : no paper entry).\n\n"
     << "| material | flow index (paper) |";
  write_md_header(x, md);
  for (std::size_t m = 0; m < x.mats.size(); ++m) {
    md << "| " << x.mats[m].name << " | " << x.flow_index_text(m) << " |";
    for (std::size_t a = 0; a < x.angles_deg.size(); ++a)
      for (std::size_t o = 0; o < x.orifices_in.size(); ++o) {
        const std::optional<ph::HopperRegime> p = x.paper(m, a, o);
        md << ' ' << (p ? ph::regime_code(*p) : "–") << " / "
           << hopper_cell_label(cells[m * x.n_cols() + a * x.orifices_in.size() + o]) << " |";
      }
    md << '\n';
  }
}

void write_regimes_md(const Matrix& x, const std::vector<HopperCellSummary>& cells, std::ostream& md) {
  md << "# Hopper regimes (MF mass flow, FF funnel flow, IF intermittent, NF no flow)\n\n"
        "DEM regimes of `vgdr hopper-matrix` (columns: cone wall angle from the horizontal / orifice). "
        "The flow index is the paper's measured GDR flow index (Faqih et al. 2006, Table 3; RSD %, from the "
        "material preset's paper_flow_index), not a simulated one; blank: not measured in the paper.";
  if (x.seeds > 1)
    md << " Each cell ran " << x.seeds << " seeds (hopper.seed = " << x.base.hopper.seed << " .. "
       << x.base.hopper.seed + x.seeds - 1 << "): the majority regime with its count, the other regimes seen in "
          "brackets; a tie goes to the less-flowing regime (NF > IF > FF > MF). Per-seed rows: regimes.csv; per "
          "cell: cells.csv.";
  md << "\n\n";
  write_md_scale(x, md);
  md << "| material | flow index (paper) |";
  write_md_header(x, md);
  for (std::size_t m = 0; m < x.mats.size(); ++m) {
    md << "| " << x.mats[m].name << " | " << x.flow_index_text(m) << " |";
    for (std::size_t col = 0; col < x.n_cols(); ++col) md << ' ' << hopper_cell_label(cells[m * x.n_cols() + col]) << " |";
    md << '\n';
  }
  if (x.any_paper()) write_md_paper(x, cells, md);
  if (x.seeds > 1) write_md_spread_table(x, cells, md);
}

}  // namespace

void run_hopper_matrix(const std::vector<std::string>& materials, const std::vector<double>& angles_deg,
                       const std::vector<double>& orifices_in, const fs::path& base_scenario, const fs::path& out_dir,
                       RunFarm& farm, const StudyFarmFlags& flags, const HopperMatrixOptions& options) {
  check_study_farm_flags(flags);
  const int seeds = options.seeds;
  const Matrix x = checked_matrix(materials, angles_deg, orifices_in, base_scenario, seeds, options.similarity_inch);
  std::vector<Job> jobs;
  for (std::size_t m = 0; m < x.mats.size(); ++m)
    for (std::size_t a = 0; a < angles_deg.size(); ++a)
      for (std::size_t o = 0; o < orifices_in.size(); ++o)
        for (int k = 0; k < seeds; ++k) jobs.push_back({m, a, o, k, {}, {}});
  // Refused before any run, as bad input (exit code 2, as sweep): a folder that cannot be made, an
  // interrupted matrix without --resume, a second process on it, a changed request.
  ResultsDir out(out_dir, ResultsDir::KeepPartial{options.resume});
  const StudyLock lock(out.staging_dir(), "hopper_matrix.lock", "hopper-matrix");
  check_or_store_request(out.path("hopper_matrix_request.json"), matrix_request_json(x, base_scenario, flags),
                         options.resume, "hopper-matrix");
  try {
    if (options.resume) remove_abandoned_temporaries(out.staging_dir());
    run_jobs(x, jobs, base_scenario, out.staging_dir(), farm, flags);
    const std::vector<HopperCellSummary> cells = summarize_cells(x, jobs);
    write_staged_file(out.path("regimes.csv"), [&](std::ostream& o) { write_regimes_csv(x, jobs, o); });
    write_staged_file(out.path("cells.csv"), [&](std::ostream& o) { write_cells_csv(x, jobs, cells, o); });
    write_staged_file(out.path("regimes.md"), [&](std::ostream& o) { write_regimes_md(x, cells, o); });
    const std::string w = write_regime_map(out.staging_dir(), "regimes", regime_map_input(x, cells));
    if (!w.empty() && !flags.quiet) std::cerr << "warning: " << w << "\n";
    std::error_code ec;
    fs::remove(lock.file(), ec);  // the flock itself ends with the object
    out.commit();
  } catch (const FarmInterrupted&) {
    throw;  // the runs lost are named; the command exits with 1
  } catch (const std::exception& e) {
    throw HopperRunFailure(e.what());
  }
  std::size_t failed = 0;
  const Job* first = nullptr;
  for (const Job& b : jobs)
    if (!b.error.empty() && failed++ == 0) first = &b;
  if (failed > 0) {
    std::ostringstream os;
    os << "hopper-matrix: " << failed << " of " << jobs.size() << " runs failed (ERR rows in "
       << (out_dir / "regimes.csv").string() << "); the first: " << x.mats[first->m].name << " "
       << angles_deg[first->a] << " deg " << orifices_in[first->o] << " in seed " << seed_of(x, *first) << ": "
       << first->error;
    throw HopperRunFailure(os.str());
  }
}

}  // namespace vgdr::scenarios
