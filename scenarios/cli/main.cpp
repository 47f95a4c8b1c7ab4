// vgdr command line (CLI11). Every subcommand's work lives in scenarios/cli/commands.h and the command
// modules; this file only declares each subcommand's flags and help texts and hands its values over.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <iostream>

#include "scenarios/report/results_dir.h"

#include "scenarios/studies/bond_sweep.h"
#include "scenarios/studies/calibrate.h"
#include "scenarios/cli/commands.h"
#include "scenarios/cli/flag_checks.h"
#include "scenarios/run/gdr_checkpoint.h"
#include "scenarios/run/run_command.h"
#include "scenarios/schema/scenario.h"
#include "scenarios/schema/schema.h"
#include "scenarios/studies/filter_study_command.h"
#include "scenarios/hopper/hopper.h"
#include "scenarios/studies/sweep.h"
#include "scenarios/studies/farm/run_farm.h"
#ifdef VGDR_HAVE_MPI
#include "scenarios/studies/farm/mpi_farm.h"
#endif
#include "scenarios/report/version.h"

namespace {
// CLI11's PositiveNumber / NonNegativeNumber print their range with DBL_MAX written out in full;
// these say it plainly: "value -1 is not a number > 0".
CLI::Validator finite_number_at_least(double min, bool inclusive) {
  std::string bound = inclusive ? ">= " : "> ";
  bound.append(std::to_string(static_cast<int>(min)));
  return CLI::Validator(
      [min, inclusive, bound](std::string& v) -> std::string {
        double x = 0.0;
        if (CLI::detail::lexical_cast(v, x) && std::isfinite(x) && (inclusive ? x >= min : x > min)) return {};
        return std::string("value ").append(v).append(" is not a number ").append(bound);
      },
      std::string("NUMBER ").append(bound));
}
const CLI::Validator positive_number = finite_number_at_least(0.0, false);
const CLI::Validator non_negative_number = finite_number_at_least(0.0, true);

void add_analysis_flags(CLI::App& cmd, vgdr::scenarios::AnalyzeCliOptions& o) {
  cmd.add_option("--band", o.band, "pass band lo:hi in Hz (the GDR method uses 0.1:5)")->capture_default_str();
  cmd.add_option("--filter", o.filter,
                 "brick-wall: zero every FFT bin outside the band (the paper's filter); "
                 "butterworth: zero-phase Butterworth band-pass")
      ->check(CLI::IsMember({"brick-wall", "butterworth"}))
      ->capture_default_str();
  cmd.add_option("--order", o.butterworth_order, "Butterworth prototype order (with --filter butterworth)")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  cmd.add_option("--spectrum", o.spectrum, "power spectrum estimate: periodogram or welch (Hann, 50 % overlap)")
      ->check(CLI::IsMember({"periodogram", "welch"}))
      ->capture_default_str();
  cmd.add_option("--density-kg-m3", o.density_kg_m3,
                 "bulk density: divide the weight signal by density*g to get a 'volume' signal (as the paper)");
  cmd.add_option("--bed-mass-kg", o.bed_mass_kg,
                 "mass of powder in the drum; RSD = SD of the filtered signal / bed weight "
                 "(without it: / mean raw reading, with a warning)");
  cmd.add_option("--sample-rate", o.sample_rate_hz, "sample rate in Hz, for files without a time_s column");
  cmd.add_option("--calibration", o.calibration,
                 "for raw ADC counts: N_per_count[:offset_counts], load_N = (counts - offset) * N_per_count");
  cmd.add_option("--load-column", o.load_column, "which load column to analyse when the file has several");
  cmd.add_option("--unit", o.unit, "unit of the load column when its name does not say (N, kg, lbf, counts)")
      ->check(CLI::IsMember({"N", "kg", "lbf", "counts"}));
  cmd.add_option("--peaks", o.n_peaks, "number of spectral peaks to list")->capture_default_str();
  cmd.add_option("--max-abs-load", o.max_abs_load,
                 "refuse a recording with a sample beyond +-this, in the load column's unit (default 1e12)");
  cmd.add_option("--max-deviation-mads", o.max_deviation_mads,
                 "refuse a recording with a sample farther than this many median absolute deviations from its "
                 "median (default 1000; 0: off); docs/reliability.md");
  cmd.add_option("--rsd-reference", o.rsd_reference,
                 "what the RSD is relative to (default bed-weight; the paper never says): bed-weight (needs "
                 "--bed-mass-kg), load-cell-mean (the mean raw reading, counterweight and dead weight included), "
                 "load-cell-full-scale (needs --rig-scenario), sd-grams (none: the band SD in grams of weight), "
                 "sd-cm3 (none: the band SD of the volume signal in cm3, needs --density-kg-m3); "
                 "docs/filter-study.md");
  cmd.add_option("--rig-scenario", o.rig_scenario,
                 "scenario file whose rig made the record (its rig.load_cell.range_N is the full scale)")
      ->check(CLI::ExistingFile);
  cmd.add_option("--line", o.lines,
                 "a line your rig makes, found (strongest peak within the window) and labelled in the spectrum: "
                 "NAME=HZ[:WINDOW] or NAME=K/rev[:WINDOW] (K per drum revolution), WINDOW = relative "
                 "half-width, default 0.1; repeatable, e.g. --line 'frame mode=20:0.25' --line vibration=180:0.02");
}

// A study command's values: its scenario file, its results folder (--out) and its options.
template <class Options>
struct StudyArgs {
  std::string file, out;
  Options opts;
};

// A study subcommand with its scenario-file argument.
CLI::App* add_study_subcommand(CLI::App& app, const std::string& name, const std::string& description,
                               std::string& file) {
  auto* cmd = app.add_subcommand(name, description);
  cmd->add_option("scenario", file, "scenario file (TOML)")->required()->check(CLI::ExistingFile);
  return cmd;
}

// The run-farm flags of every study: --jobs, --threads-per-run, --quiet.
void add_farm_flags(CLI::App& cmd, vgdr::scenarios::StudyFarmFlags& f) {
  cmd.add_option("--jobs", f.jobs,
                 "runs at once on this machine, or per MPI rank (0: the cores owned / threads per run)")
      ->check(non_negative_number)->capture_default_str();
  cmd.add_option("--threads-per-run", f.threads_per_run,
                 "DEM threads of every run (sets dem.threads; 0: the scenario's dem.threads, or OMP_NUM_THREADS / "
                 "the cores owned where that is 0); records depend on it, so keep it across a --resume")
      ->check(non_negative_number)->capture_default_str();
  cmd.add_flag("--quiet", f.quiet, "no progress lines");
}

// The flags sweep and bond-sweep share, in this order: the farm's, --set, --out (default
// results/<command>-<scenario name>).
void add_study_flags(CLI::App& cmd, vgdr::scenarios::StudyFarmFlags& farm, std::vector<std::string>& set,
                     std::string& out) {
  add_farm_flags(cmd, farm);
  cmd.add_option("--set", set, "override a scenario key in every run: --set section.key=value (repeatable)")
      ->take_all()->expected(1)->allow_extra_args(false);
  cmd.add_option("--out", out, "results folder (default: results/" + cmd.get_name() + "-<scenario name>)");
}

// A study's results folder: `out`, or results/<prefix>-<scenario name> when not given.
std::string study_out(const std::string& out, const std::string& prefix, const std::string& scenario_file) {
  return out.empty() ? "results/" + prefix + "-" + std::filesystem::path(scenario_file).stem().string() : out;
}

// The command line as typed, each argument shell-quoted where it needs it (for the files a command
// writes, e.g. the calibrated preset's comments).
std::string command_line_text(int argc, char** argv) {
  std::string text;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    const bool plain = !a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                         "0123456789_-+=.,:/@%") == std::string::npos;
    if (i > 0) text += ' ';
    if (plain) {
      text += a;
      continue;
    }
    text += '\'';
    for (const char c : a) text += c == '\'' ? std::string("'\\''") : std::string(1, c);
    text += '\'';
  }
  return text;
}

// This vgdr, which the studies start as their child runs.
std::filesystem::path this_executable() { return std::filesystem::read_symlink("/proc/self/exe"); }

// Runs `body` on the run farm: over MPI ranks when an MPI launcher started vgdr (rank 0 runs `body`, the
// other ranks serve it), else on this machine. A stopped farm (FarmInterrupted) exits with 1; it has
// already named the runs lost.
int on_run_farm([[maybe_unused]] const std::string& name, const std::function<int(vgdr::scenarios::RunFarm&)>& body) {
  using namespace vgdr::scenarios;
  try {
    if (launched_by_mpi()) {
#ifdef VGDR_HAVE_MPI
      MpiFarm farm(this_executable());
      if (!farm.is_master()) return farm.serve();
      return body(farm);
#else
      throw std::runtime_error(name + " was started by an MPI launcher, but this vgdr was built without MPI; "
                               "install Open MPI (libopenmpi-dev) and rebuild, or run it without mpirun/srun");
#endif
    }
    return body(*make_local_farm(this_executable()));
  } catch (const FarmInterrupted&) {
    return 1;  // end_stopped_farm has written what was lost
  }
}

// Runs a study command `name`: run(scenario file, options, results folder, farm).
template <class Options, class Run>
int study_command(const StudyArgs<Options>& a, const std::string& name, Run run) {
  return on_run_farm(name, [&](vgdr::scenarios::RunFarm& farm) {
    return run(a.file, a.opts, study_out(a.out, name, a.file), farm);
  });
}

// One struct per subcommand holds the values its flags set; add_<command> declares the subcommand
// and its flags on `app`, <command>_command runs it.
using namespace vgdr::scenarios;

struct AnalyzeArgs {
  AnalyzeCliOptions an;
  std::string rec_path;
  std::string an_out;
};
CLI::App* add_analyze(CLI::App& app, AnalyzeArgs& a) {
  auto* analyze = app.add_subcommand("analyze",
                                     "analyse one load-cell recording (CSV: time_s,load_N|load_kg|load_lbf|"
                                     "load_counts, or one/two columns with --sample-rate)");
  analyze->add_option("recording", a.rec_path, "recording file (CSV)")->required()->check(CLI::ExistingFile);
  analyze->add_option("--out", a.an_out, "results folder (default: results/analyze-<file name>)");
  add_analysis_flags(*analyze, a.an);
  analyze->footer(
      "Writes summary.json (SD, RSD, peaks, avalanche statistics, band, sample rate, record length,\n"
      "warnings), spectrum.csv, filtered.csv, spectrum.png and signal.png. Example:\n"
      "  vgdr analyze lactose_15rpm.csv --bed-mass-kg 2.0 --out results/lactose15");
  return analyze;
}
int analyze_command(AnalyzeArgs& a) {
  if (a.an_out.empty()) a.an_out = "results/analyze-" + std::filesystem::path(a.rec_path).stem().string();
  return run_analyze(a.rec_path, a.an, a.an_out);
}

struct FlowIndexArgs {
  AnalyzeCliOptions fi;
  std::vector<std::string> fi_files;
  std::vector<double> fi_rpm;
  std::string fi_out = "results/flow-index";
};
CLI::App* add_flow_index(CLI::App& app, FlowIndexArgs& a) {
  auto* flow = app.add_subcommand("flow-index", "flow index from recordings at 5, 10, 15 and 20 rpm");
  flow->add_option("recordings", a.fi_files, "one recording per speed")->required()->check(CLI::ExistingFile);
  flow->add_option("--rpm", a.fi_rpm, "speeds of the recordings, in order (default: '# speed_rpm' in each file)")
      ->delimiter(',');
  flow->add_option("--out", a.fi_out, "results folder")->capture_default_str();
  add_analysis_flags(*flow, a.fi);
  return flow;
}
int flow_index_command(const FlowIndexArgs& a) {
  std::vector<std::filesystem::path> files(a.fi_files.begin(), a.fi_files.end());
  return run_flow_index(files, a.fi_rpm, a.fi, a.fi_out);
}

struct DemoArgs {
  std::string demo_out;
  double demo_rpm = 15.0, demo_duration = 100.0;
  std::uint64_t demo_seed = 1;
};
CLI::App* add_demo_recording(CLI::App& app, DemoArgs& a) {
  auto* demo = app.add_subcommand("demo-recording",
                                  "write a demonstration recording with known content (avalanche sawtooth, "
                                  "20 Hz mode, drum wobble, 180 Hz vibration, noise)");
  demo->add_option("out", a.demo_out, "CSV file to write")->required();
  demo->add_option("--rpm", a.demo_rpm, "drum speed")->check(positive_number)->capture_default_str();
  demo->add_option("--duration-s", a.demo_duration, "record length")->check(positive_number)->capture_default_str();
  demo->add_option("--seed", a.demo_seed, "random seed")->capture_default_str();
  return demo;
}

CLI::App* add_check(CLI::App& app, std::string& check_file) {
  auto* check = app.add_subcommand("check", "validate a scenario file (GDR run or [hopper]) without running it");
  check->add_option("scenario", check_file, "scenario file (TOML)")->required()->check(CLI::ExistingFile);
  return check;
}
int check_command(const std::string& check_file) {
  if (const toml::value root = parse_toml_file(check_file); root.is_table() && root.contains("hopper")) {
    const HopperScenario hs = load_hopper_scenario(check_file);
    std::printf("%s: ok (hopper, %s, %g deg wall, D/d = %g, %s)\n", check_file.c_str(), hs.hopper.vessel.c_str(),
                hs.hopper.wall_angle_deg, hs.hopper.orifice_over_d, hs.material.name.c_str());
    return 0;
  }
  const Scenario sc = read_scenario(check_file);
  std::printf("%s: ok (%s, %g rpm, %g s record)\n", check_file.c_str(), sc.run.kind.c_str(), sc.run.speed_rpm,
              sc.run.record_duration_s);
  return 0;
}

struct RunArgs {
  std::string run_file, run_out;
  RunOptions run_opts;
  std::string resume_dir;
  ScenarioOverrides run_over;
};
CLI::App* add_run(CLI::App& app, RunArgs& a) {
  auto* run = app.add_subcommand("run", "run a scenario (default: the built-in default virtual GDR experiment)");
  auto* resume_opt = run->add_option(
      "--resume", a.resume_dir,
      "continue the interrupted run whose results folder is DIR, from DIR.checkpoint/ (bit-identical), with the "
      "scenario and options it was started with: refused if the scenario's settings changed since, and together "
      "with a scenario file, --out, --rpm, --seed, --material, --kind or --set");
  run->add_option("scenario", a.run_file, "scenario file (TOML; default: scenarios/default.toml); see docs/scenario-reference.md")
      ->check(CLI::ExistingFile)->excludes(resume_opt);
  run->add_option("--out", a.run_out, "results folder (default: results/<scenario name>)")->excludes(resume_opt);
  run->add_flag("--quiet", a.run_opts.quiet, "no progress line on stderr");
  ScenarioOverrides& run_over = a.run_over;
  run->add_option("--rpm", run_over.speed_rpm, "override run.speed_rpm")->excludes(resume_opt);
  run->add_option("--seed", run_over.seed, "override run.seed")->excludes(resume_opt);
  run->add_option("--material", run_over.material, "override [material] with a preset from scenarios/materials/")
      ->excludes(resume_opt);
  run->add_option("--kind", run_over.kind, "override run.kind (gdr, empty_cylinder)")->excludes(resume_opt);
  run->add_option("--set", run_over.set,
                  "override any scenario key: --set section.key=value (repeatable; value in TOML syntax, e.g. "
                  "--set rig.load_cell.stiffness_N_m=2.5e5; keys in docs/scenario-reference.md)")
      ->take_all()->expected(1)->allow_extra_args(false)->excludes(resume_opt);
  run->add_option("--stop-at-s", a.run_opts.stop_at_s, "write a checkpoint at this simulated time and stop (exit 3)")
      ->check(positive_number);
  return run;
}
// --resume DIR: the scenario file and overrides the run was started with, from its checkpoint.
void take_resumed_run(RunArgs& a) {
  if (!recover_checkpoint(a.resume_dir)) {
    throw std::runtime_error("--resume: no checkpoint in " + checkpoint_folder(a.resume_dir).string());
  }
  const nlohmann::json id = read_gdr_checkpoint(checkpoint_folder(a.resume_dir) / "run.json").scenario;
  a.run_file = id.at("file").get<std::string>();
  if (id.contains("rpm")) a.run_over.speed_rpm = id["rpm"].get<double>();
  if (id.contains("seed")) a.run_over.seed = id["seed"].get<std::int64_t>();
  if (id.contains("material")) a.run_over.material = id["material"].get<std::string>();
  if (id.contains("kind")) a.run_over.kind = id["kind"].get<std::string>();
  if (id.contains("set")) a.run_over.set = id["set"].get<std::vector<std::string>>();
  a.run_out = a.resume_dir;
  a.run_opts.resume = true;
}
int run_command(RunArgs& a) {
  if (!a.resume_dir.empty()) take_resumed_run(a);
  if (a.run_file.empty()) a.run_file = default_scenario_file().string();
  a.run_file = std::filesystem::absolute(a.run_file).lexically_normal().string();
  Scenario sc = read_scenario_with_overrides(a.run_file, a.run_over);
  const std::string values = scenario_values_text(sc);
  if (a.run_opts.resume) check_resumed_scenario(a.resume_dir, a.run_file, values);
  // What the checkpoint stores to resume the run with the same scenario and overrides.
  a.run_opts.checkpoint_identity = run_checkpoint_identity(a.run_file, a.run_over, values);
  if (a.run_out.empty()) {
    a.run_out = "results/" + std::filesystem::path(a.run_file).stem().string();
  }
  return run_scenario(sc, a.run_out, a.run_opts);
}

struct HopperArgs {
  std::string hop_file, hop_out;
  bool hop_quiet = false;
  HopperOverrides hop_over;
};
CLI::App* add_hopper(CLI::App& app, HopperArgs& a) {
  auto& [hop_file, hop_out, hop_quiet, hop_over] = a;
  auto* hopper = app.add_subcommand("hopper", "discharge one conical hopper (DEM) and classify the flow "
                                              "(mass, funnel, intermittent, no flow)");
  hopper->add_option("scenario", hop_file, "hopper scenario file (TOML, see scenarios/hopper_flow.toml)")
      ->required()->check(CLI::ExistingFile);
  hopper->add_option("--out", hop_out, "results folder (default: results/hopper-<scenario name>)");
  hopper->add_flag("--quiet", hop_quiet, "no progress line");
  hopper->add_option("--material", hop_over.material,
                     "replace the scenario's [material] with this preset from scenarios/materials/");
  hopper->add_option("--set", hop_over.set,
                     "override any scenario key: --set section.key=value (repeatable; e.g. --set hopper.seed=7)")
      ->take_all()->expected(1)->allow_extra_args(false);
  return hopper;
}
int hopper_command(HopperArgs& a) {
  if (a.hop_out.empty()) a.hop_out = "results/hopper-" + std::filesystem::path(a.hop_file).stem().string();
  run_hopper(a.hop_file, a.hop_out, a.hop_quiet, a.hop_over);  // a failed run: HopperRunFailure, exit 1 in main
  return 0;
}

struct HopperMatrixArgs {
  std::vector<std::string> hm_materials{"fast_flo_lactose", "avicel_ph102", "avicel_ph101", "regular_lactose"};
  std::vector<double> hm_angles{35, 45, 55, 65, 75}, hm_orifices{0.5, 0.75, 1.0};
  std::string hm_base = (std::filesystem::path(VGDR_SOURCE_DIR) / "scenarios" / "hopper_flow.toml").string();
  std::string hm_out = "results/hopper-matrix";
  StudyFarmFlags hm_farm;
  int hm_seeds = 1;
  std::vector<std::string> hm_material_files;  // --material-file: preset files (the K*d inch rule)
  bool hm_resume = false;
};
CLI::App* add_hopper_matrix(CLI::App& app, HopperMatrixArgs& a) {
  auto& [hm_materials, hm_angles, hm_orifices, hm_base, hm_out, hm_farm, hm_seeds, hm_files, hm_resume] = a;
  auto* hmatrix = app.add_subcommand("hopper-matrix", "the paper's Table 4 grid: materials x cone angles x orifices");
  auto* materials_opt =
      hmatrix->add_option("--materials", hm_materials, "material presets")->delimiter(',')->capture_default_str();
  hmatrix
      ->add_option("--material-file", hm_files,
                   "material preset files (e.g. calibrate's calibrated_material.toml), instead of --materials: the "
                   "orifices then map to D/d = orifice_in x 0.0254 m / grain diameter (the K*d rule, docs/hopper.md)")
      ->delimiter(',')->check(CLI::ExistingFile)->excludes(materials_opt);
  hmatrix->add_option("--angles", hm_angles, "cone wall angles from the horizontal [deg]")->delimiter(',')
      ->capture_default_str();
  hmatrix->add_option("--orifices-in", hm_orifices, "orifice diameters [in.] (mapped to DEM scale, docs/hopper.md)")
      ->delimiter(',')->capture_default_str();
  hmatrix->add_option("--scenario", hm_base, "base hopper scenario")->check(CLI::ExistingFile)->capture_default_str();
  hmatrix->add_option("--out", hm_out, "results folder")->capture_default_str();
  add_farm_flags(*hmatrix, hm_farm);
  hmatrix
      ->add_option("--seeds", hm_seeds,
                   "seeds per cell (hopper.seed of the base scenario, +1, ...): regime counts, majority regime and "
                   "mean +- SD per cell")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            int n = 0;
            std::size_t used = 0;
            try {
              n = std::stoi(v, &used);
            } catch (const std::exception&) {
              used = 0;
            }
            if (used == 0 || used != v.size() || n < 1 || n > kMaxHopperMatrixSeeds) {
              std::string msg = "--seeds = ";
              msg.append(v).append(" is outside the allowed range [1, ")
                  .append(std::to_string(kMaxHopperMatrixSeeds)).append("] (an integer: seeds per cell)");
              return msg;
            }
            return {};
          },
          "INT in [1, " + std::to_string(kMaxHopperMatrixSeeds) + "]"))
      ->capture_default_str();
  hmatrix->add_flag("--resume", hm_resume,
                    "continue the interrupted matrix of the same command: finished runs are kept, the others start "
                    "again");
  return hmatrix;
}
int hopper_matrix_command(HopperMatrixArgs& a) {
  const bool from_files = !a.hm_material_files.empty();
  std::vector<std::string> materials = a.hm_materials;
  if (from_files) {
    materials.clear();  // preset files, absolute so every child run finds them
    for (const std::string& f : a.hm_material_files) materials.push_back(std::filesystem::absolute(f).string());
  }
  return on_run_farm("hopper-matrix", [&](RunFarm& farm) {
    run_hopper_matrix(materials, a.hm_angles, a.hm_orifices, a.hm_base, a.hm_out, farm, a.hm_farm,
                      {a.hm_seeds, from_files, a.hm_resume});
    return 0;
  });
}

using FilterStudyArgs = StudyArgs<FilterStudyCliOptions>;
CLI::App* add_filter_study(CLI::App& app, FilterStudyArgs& a) {
  FilterStudyCliOptions& fs_opts = a.opts;
  auto* fstudy = add_study_subcommand(app, "filter-study",
                                      "is 0.1-5 Hz the right band? runs the scenario (materials x speeds + empty drum "
                                      "and glass-bead controls) and scores a grid of bands against the ground truth",
                                      a.file);
  fstudy->add_option("--materials", fs_opts.materials, "cohesive material presets")->delimiter(',');
  fstudy->add_option("--rpm", fs_opts.speeds_rpm, "drum speeds")->delimiter(',');
  fstudy->add_option("--seeds", fs_opts.seeds,
                     "runs per material and speed (scenario seed, +1, ...; controls too); seeds.md summarises "
                     "each material and speed over them")
      ->check(positive_number)->capture_default_str();
  fstudy->add_flag("--resume", fs_opts.resume,
                   "continue the interrupted study of the same command: finished runs are kept, runs with a "
                   "checkpoint (output.checkpoint_interval_s) continue from it, the others start again");
  fstudy->add_option("--stop-at-s", fs_opts.stop_at_s,
                     "stop every unfinished run at this simulated time with a checkpoint (exit 3; continue with "
                     "--resume)")
      ->check(positive_number);
  fstudy->add_flag("!--no-controls", fs_opts.controls, "skip the empty-drum and glass-bead control runs");
  fstudy->add_option("--report-finished", fs_opts.report_finished,
                     "write the report (seeds.md, heat maps, ...) of the runs the study of this same command has "
                     "finished so far to this folder, and run nothing (the study may be running)");
  add_farm_flags(*fstudy, fs_opts.farm);
  fstudy->add_option("--out", a.out, "results folder (default: results/filter-study-<scenario name>)");
  fstudy->add_option("--set", fs_opts.set, "override a scenario key in every run: --set section.key=value (repeatable)")
      ->take_all()->expected(1)->allow_extra_args(false);
  fstudy->add_option("--frame-mode-hz", fs_opts.frame_modes_hz,
                     "robustness variants: move the loaded frame mode to each frequency (load-cell stiffness per run)")
      ->delimiter(',');
  fstudy->add_option("--vibration-scale", fs_opts.vibration_scales,
                     "robustness variants: multiply the base-vibration amplitude by each factor")
      ->delimiter(',');
  fstudy->add_option("--rpm-variants", fs_opts.variant_speeds_rpm,
                     "robustness variants: the baseline rig at each of these speeds alone")
      ->delimiter(',');
  return fstudy;
}
using SweepArgs = StudyArgs<SweepOptions>;
CLI::App* add_sweep(CLI::App& app, SweepArgs& a) {
  SweepOptions& sweep_opts = a.opts;
  auto* sweep = add_study_subcommand(app, "sweep",
                                     "run a scenario at several speeds (seeds, materials): RSD per speed, "
                                     "flow index with its uncertainty, SD-vs-rpm plot",
                                     a.file);
  sweep->add_option("--rpm", sweep_opts.speeds_rpm, "drum speeds")->delimiter(',')->capture_default_str();
  sweep->add_option("--seeds", sweep_opts.seeds, "seeds per speed (scenario seed, +1, ...)")
      ->check(positive_number)->capture_default_str();
  sweep->add_option("--materials", sweep_opts.materials, "material presets to compare, e.g. glass_beads,avicel_ph101")
      ->delimiter(',');
  add_study_flags(*sweep, sweep_opts.farm, sweep_opts.set, a.out);
  sweep->add_flag("--resume", sweep_opts.resume,
                  "continue the interrupted sweep of the same command: finished runs are kept, runs with a "
                  "checkpoint (output.checkpoint_interval_s) continue from it, the others start again");
  sweep->add_option("--stop-at-s", sweep_opts.stop_at_s,
                    "stop every unfinished run at this simulated time with a checkpoint (exit 3; continue with "
                    "--resume)")
      ->check(positive_number);
  return sweep;
}
using BondSweepArgs = StudyArgs<BondSweepOptions>;
CLI::App* add_bond_sweep(CLI::App& app, BondSweepArgs& a) {
  BondSweepOptions& bond_opts = a.opts;
  auto* bond = add_study_subcommand(app, "bond-sweep",
                                    "run a scenario at several Bond numbers K: avalanche regime, RSD, SD of the "
                                    "moment of inertia vs K with its straight-line R^2 (paper Fig. 10)",
                                    a.file);
  bond->add_option("--bond-numbers", bond_opts.bond_numbers,
                   "values of material.bond_number (vgdr's K at 3 mm grains, = paper K x 2/15; the default is "
                   "the K sweep of docs/validation.md)")
      ->delimiter(',')->capture_default_str();
  add_study_flags(*bond, bond_opts.farm, bond_opts.set, a.out);
  return bond;
}
using CalibrateArgs = StudyArgs<CalibrationOptions>;
CLI::App* add_calibrate(CLI::App& app, CalibrateArgs& a) {
  CalibrationOptions& c = a.opts;
  CalibrationTargetFlags& t = c.targets;
  auto* cal = add_study_subcommand(app, "calibrate",
                                   "fit the material's Bond number K (and with --fit mu_pp its particle friction) to "
                                   "a powder's GDR recordings or target values: calibrated_material.toml with the "
                                   "68 % interval, calibration.json, rsd_vs_K.png (docs/calibration.md)",
                                   a.file);
  cal->add_option("--recordings", t.recordings, "the powder's load-cell recordings, one per speed (the format of "
                  "vgdr analyze), analysed with the scenario's band")->delimiter(',');
  cal->add_option("--rpm", t.recording_speeds_rpm, "the recordings' speeds, in their order (else each file's "
                  "'# speed_rpm' line)")->delimiter(',');
  cal->add_option("--bed-mass-kg", t.bed_mass_kg, "the powder mass in the drum, the RSD's reference (else each "
                  "file's '# bed_mass_kg' line)");
  cal->add_option("--target-rsd", t.target_rsd, "targets as numbers: SPEED:RSD[:SE],... in rpm and %, e.g. "
                  "5:1.4,10:2.1,15:2.8,20:3.4");
  cal->add_option("--target-flow-index", t.target_flow_index, "target flow index X[:SE] in % (mean RSD over 5, 10, "
                  "15, 20 rpm)");
  cal->add_option("--target-dilation-percent", t.target_dilation, "target dilation D[:SE] in % (with --fit mu_pp; "
                  "against the runs' mean dilation over the speeds)");
  cal->add_option("--target-relative-se", t.target_relative_se, "SE of a target number given without one, relative "
                  "to it")->capture_default_str();
  cal->add_option_function<std::string>(
         "--fit", [&c](const std::string& v) { c.fit_mu_pp = v == "mu_pp"; },
         "mu_pp: fit the particle-particle friction mu_s_pp too (mu_d_pp = mu_s_pp - 0.1); K is always fitted")
      ->check(CLI::IsMember({"K", "mu_pp"}));
  cal->add_option("--k-range", c.k_range, "K range of the design, LO:HI (log-spaced)")->capture_default_str();
  cal->add_option("--design-points", c.design_points, "K values of the first batch")->capture_default_str();
  cal->add_option("--refine-points", c.refine_points, "K values of the second batch, around the estimate (0: none)")
      ->capture_default_str();
  cal->add_option("--seeds", c.seeds, "runs per point and speed (scenario seed, +1, ...)")->capture_default_str();
  cal->add_option("--mu-range", c.mu_range, "mu_s_pp range of the design, LO:HI (with --fit mu_pp)")
      ->capture_default_str();
  cal->add_option("--mu-points", c.mu_points, "mu_s_pp values of the first batch (with --fit mu_pp)")
      ->capture_default_str();
  cal->add_option("--reuse-runs", c.reuse_runs, "folders of earlier calibrations with the same settings (the same "
                  "scenario and --set items, e.g. the K-only one before --fit mu_pp, or another powder's scenario "
                  "that differs only in names, descriptions and paper values): their finished runs that are the "
                  "same run as one of this design (speed, seed, K, the friction) are copied instead of run")
      ->delimiter(',');
  add_study_flags(*cal, c.farm, c.set, a.out);
  cal->add_flag("--resume", c.resume, "continue the interrupted calibration of the same command: finished runs are "
                "kept, checkpointed ones continue");
  return cal;
}
CLI::App* add_rsd_references(CLI::App& app, RsdReferencesArgs& a) {
  auto* cmd = app.add_subcommand("rsd-references",
                                 "the candidate RSD references of a scenario's rig for a bed at its fill (JSON)");
  cmd->add_option("scenario", a.scenario, "scenario file (TOML): its rig, bed.fill_fraction, material")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--materials", a.materials, "material presets (bulk density each; default: the scenario's)")
      ->delimiter(',');
  cmd->add_option("--bed-com-m", a.bed_com_m, "bed centre of mass x:z in m, world (default: the bed at rest)");
  cmd->add_option("--preload", a.preload_fraction,
                  "counterweight preload, fraction of the load-cell range (default: run.counterweight_preload_fraction)");
  cmd->add_option("--counterweight-kg", a.counterweight_kg,
                  "keep the counterweight at this mass (e.g. a run's rig.counterweight_mass_kg) instead of --preload");
  cmd->add_option("--bed-mass-kg", a.bed_mass_kg, "bed mass instead of fill x drum volume x bulk density");
  cmd->footer("Example: vgdr rsd-references scenarios/full_scale_slice.toml "
              "--materials fast_flo_lactose,avicel_ph102,avicel_ph101,regular_lactose");
  return cmd;
}

CLI::App* add_scenario_reference(CLI::App& app, std::string& ref_out) {
  auto* ref = app.add_subcommand("scenario-reference", "print the reference of every scenario key (Markdown)");
  ref->add_option("--out", ref_out, "write to this file instead of stdout");
  return ref;
}
int scenario_reference_command(const std::string& ref_out) {
  const std::string md = scenario_reference_markdown();
  if (ref_out.empty()) {
    std::fwrite(md.data(), 1, md.size(), stdout);
  } else {
    write_file_atomically(ref_out, md);
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "vgdr - the virtual gravitational displacement rheometer (GDR).\n"
      "Analyse load-cell recordings of a rotating drum exactly as the GDR method prescribes\n"
      "(FFT, keep 0.1-5 Hz, inverse FFT, RSD; flow index = mean RSD over 5, 10, 15, 20 rpm)."};
  app.set_version_flag("--version", std::string(vgdr::kVersion) + " (" + vgdr::kGitDescribe + ")");
  app.require_subcommand(1);
  // The subcommands in the order `vgdr --help` lists them, each with what runs it.
  AnalyzeArgs analyze;
  FlowIndexArgs flow;
  DemoArgs demo;
  std::string check_file;
  RunArgs run;
  HopperArgs hopper;
  HopperMatrixArgs hmatrix;
  FilterStudyArgs fstudy;
  SweepArgs sweep;
  BondSweepArgs bond;
  CalibrateArgs calibrate;
  RsdReferencesArgs rsd_refs;
  std::string ref_out;
  const std::vector<std::pair<CLI::App*, std::function<int()>>> commands = {
      {add_analyze(app, analyze), [&] { return analyze_command(analyze); }},
      {add_flow_index(app, flow), [&] { return flow_index_command(flow); }},
      {add_demo_recording(app, demo),
       [&] { return run_demo_recording(demo.demo_out, demo.demo_rpm, demo.demo_duration, demo.demo_seed); }},
      {add_check(app, check_file), [&] { return check_command(check_file); }},
      {add_run(app, run), [&] { return run_command(run); }},
      {add_hopper(app, hopper), [&] { return hopper_command(hopper); }},
      {add_hopper_matrix(app, hmatrix), [&] { return hopper_matrix_command(hmatrix); }},
      {add_filter_study(app, fstudy), [&] { return study_command(fstudy, "filter-study", run_filter_study_command); }},
      {add_sweep(app, sweep), [&] { return study_command(sweep, "sweep", run_sweep); }},
      {add_bond_sweep(app, bond), [&] { return study_command(bond, "bond-sweep", run_bond_sweep); }},
      {add_calibrate(app, calibrate),
       [&] {
         calibrate.opts.command_line = command_line_text(argc, argv);
         return study_command(calibrate, "calibrate", run_calibration);
       }},
      {add_rsd_references(app, rsd_refs), [&] { return run_rsd_references(rsd_refs); }},
      {add_scenario_reference(app, ref_out), [&] { return scenario_reference_command(ref_out); }},
  };
  add_numeric_flag_checks(app);  // nan, inf, negative counts and the cost bounds, for every numeric flag
  CLI11_PARSE(app, argc, argv);
  try {
    for (const auto& [subcommand, run_it] : commands) {
      if (*subcommand) return run_it();
    }
  } catch (const RunFailure& e) {  // a run, a study's runs or a hopper run that failed: 1
    std::cerr << "vgdr: error: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {  // bad input: 2
    std::cerr << "vgdr: error: " << e.what() << '\n';
    return 2;
  }
  return 0;
}
