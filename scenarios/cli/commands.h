// The `vgdr` subcommands as plain functions (main.cpp only parses the command line).
// Each validates its inputs before any work starts and writes its results folder atomically.
#pragma once
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dsp/analysis.h"
#include "dsp/recording.h"
#include "dsp/spectrum.h"

namespace vgdr::scenarios {

// Options shared by `analyze` and `flow-index` (command-line boundary: rpm, kg allowed here).
struct AnalyzeCliOptions {
  std::string band = "0.1:5";                 // "lo:hi" in Hz
  std::string filter = "brick-wall";          // "brick-wall" | "butterworth"
  int butterworth_order = 4;
  std::string spectrum = "periodogram";       // "periodogram" | "welch"
  std::optional<double> density_kg_m3;
  std::optional<double> bed_mass_kg;          // powder mass in the drum: RSD reference weight = m g
  std::optional<double> sample_rate_hz;       // for files without a time column
  std::optional<std::string> calibration;     // "N_per_count[:offset_counts]" for count recordings
  std::string load_column;                    // choose among several load_* columns
  std::string unit;                           // "N" | "kg" | "lbf" | "counts" when the name does not say
  std::size_t n_peaks = 10;
  std::optional<double> max_abs_load;         // dsp::LoadOptions::max_abs_load (the file's unit)
  std::optional<double> max_deviation_mads;   // dsp::LoadOptions::max_deviation_mads (0: off)
  std::vector<std::string> lines;             // --line values: the rig's own lines to label (LineSpec)
  // --rsd-reference: what the RSD is relative to (rsd_reference_names(); absent: bed-weight, or the raw
  // mean with a warning when no --bed-mass-kg is given).
  std::optional<std::string> rsd_reference;
  std::optional<std::string> rig_scenario;    // --rig-scenario: the scenario whose rig made the record
                                              // (its rig.load_cell.range_N, for load-cell-full-scale)
};

// The --rsd-reference values, in the order the help and errors list them, with their dsp kinds.
struct RsdReferenceName {
  const char* name;            // e.g. "bed-weight"
  dsp::RsdReference kind;
};
std::span<const RsdReferenceName> rsd_reference_names();
// The kind of one --rsd-reference value; throws std::invalid_argument naming --rsd-reference, the
// value and the allowed set.
dsp::RsdReference parse_rsd_reference(const std::string& text);

// One `--line` value: "NAME=HZ[:WINDOW]" (a fixed frequency, e.g. "vibration=180") or
// "NAME=K/rev[:WINDOW]" (K per drum revolution, e.g. "wobble=2/rev", from the record's speed).
// WINDOW is the relative search half-width (default 0.1), in (0, 1).
struct LineSpec {
  std::string name;
  double value = 0.0;            // [Hz], or cycles per drum revolution when per_revolution
  bool per_revolution = false;
  double relative_window = 0.1;
};
// Throws std::invalid_argument naming --line, the value and what is allowed.
LineSpec parse_line_spec(const std::string& text);
// Every --line value, parsed once where a command starts (before its results folder exists).
std::vector<LineSpec> parse_line_specs(const std::vector<std::string>& texts);
// The lines for one record at `speed_rpm`; a per-revolution line without a speed throws, naming `source`.
std::vector<dsp::ExpectedLine> expected_lines(const std::vector<LineSpec>& specs, std::optional<double> speed_rpm,
                                              const std::string& source);

// Parses "lo:hi" (Hz); throws std::invalid_argument naming `--band` and the value.
std::pair<double, double> parse_band(const std::string& text);
// Builds and validates dsp options from the command-line options (errors name the flag).
dsp::AnalysisOptions make_analysis_options(const AnalyzeCliOptions& cli);
dsp::LoadOptions make_load_options(const AnalyzeCliOptions& cli, double min_duration_s);

// `vgdr analyze REC --out DIR`: returns the process exit code.
int run_analyze(const std::filesystem::path& recording, const AnalyzeCliOptions& cli,
                const std::filesystem::path& out_dir);

// `vgdr flow-index REC5 REC10 REC15 REC20`: speeds from the files' `# speed_rpm` comments or from
// `speeds_rpm` (same order as the files).
int run_flow_index(const std::vector<std::filesystem::path>& recordings, const std::vector<double>& speeds_rpm,
                   const AnalyzeCliOptions& cli, const std::filesystem::path& out_dir);

// `vgdr rsd-references SCENARIO`: the candidate RSD references of the scenario's rig (rig/rsd_references.h)
// for a bed at its fill (bed.fill_fraction) and each material's bulk density (`materials`: preset names;
// empty: the scenario's material), at rest (settled_bed_com_m) or at `bed_com_m` ("x:z", m), with the
// counterweight at `preload_fraction` (default: the scenario's run.counterweight_preload_fraction) or
// fixed at `counterweight_kg` (a run's reported mass); `bed_mass_kg` replaces the fill's mass. Prints JSON (per material: the loads in N and the factor
// bed weight / reference) to stdout; returns the exit code.
struct RsdReferencesArgs {
  std::string scenario;
  std::vector<std::string> materials;
  std::optional<std::string> bed_com_m;
  std::optional<double> preload_fraction;
  std::optional<double> counterweight_kg;
  std::optional<double> bed_mass_kg;
};
int run_rsd_references(const RsdReferencesArgs& args);

// `vgdr demo-recording OUT.csv`: the demonstration record (scenarios/report/demo_recording.h).
int run_demo_recording(const std::filesystem::path& out_csv, double speed_rpm, double duration_s,
                       std::uint64_t seed);

}  // namespace vgdr::scenarios
