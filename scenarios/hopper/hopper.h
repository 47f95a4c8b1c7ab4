// Hopper discharge DEM runs (`vgdr hopper`, `vgdr hopper-matrix`): a conical hopper (optionally with
// a cylindrical bin above it) or a flat-bottomed silo (bin on an annular bottom plate) filled with a
// settled bed of one material, a gate under the orifice removed at t = 0, discharged particles
// counted, and the flow classified as mass flow, funnel flow, intermittent flow or no flow (the
// four behaviours of Faqih et al. 2006, Sec. 5.5 / Table 4). The physics (vessel geometry, fills,
// measurements, classifier, discharge laws) is in particles/hopper/; the [hopper] schema in
// scenarios/schema/hopper_schema.h. SI units, world frame z up, cone axis = z, orifice plane z = 0.
#pragma once
#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "particles/hopper/discharge_laws.h"
#include "particles/hopper/drum_bed_transfer.h"
#include "particles/hopper/flow.h"
#include "scenarios/run/run_failure.h"
#include "scenarios/schema/hopper_schema.h"
#include "scenarios/studies/study_runs.h"

namespace vgdr::scenarios {

struct HopperRunResult {
  particles::hopper::FlowStatistics stats;
  std::vector<particles::hopper::FlowSample> samples;
  std::size_t initial_particles = 0;
  double initial_mass_kg = 0.0;
  std::size_t discharged_sideways = 0;  // of the discharged particles, those removed beside the vessel
                                        // (particles::hopper::particle_discharged) rather than at the
                                        // removal plane
  double settle_time_s = 0.0;
  double wall_time_s = 0.0;
  double beverloo_rate_kg_s = 0.0;     // Beverloo x Rose-Tanaka (x 1 for a flat bottom), C = 0.58,
                                       // k = 1.5, with interior_bulk_density_kg_m3
  double beverloo_flat_rate_kg_s = 0.0;  // plain (flat-bottom) Beverloo, same density
  double bulk_density_kg_m3 = 0.0;     // particles::hopper::FillDensities
  double interior_bulk_density_kg_m3 = 0.0;  // the density Beverloo's law is used with
  double fill_height_m = 0.0;          // highest particle top above the orifice plane after settling
  // fill = "drum_bed": the counts of particles::hopper::transfer_drum_bed (target: the lattice fill's
  // count, capped by max_particles); zeros otherwise.
  struct DrumFill {
    std::size_t source_grains = 0;     // grains in the drum-bed file
    particles::hopper::DrumBedTransferCounts transfer;
  } drum_fill;
  particles::hopper::JenikeExpectation jenike;
  // Velocity map: mean |v| on an r-z grid over the flowing samples (NaN where empty).
  int map_nr = 0, map_nz = 0;
  double map_dr_m = 0.0, map_dz_m = 0.0;
  std::vector<double> map_mean_speed;  // row-major [iz * nr + ir]
};

// Runs one hopper; `vtk_dir` empty: no snapshots. Throws std::invalid_argument for a scenario that
// cannot run (no particle fits, a drum-bed fill without its bed) and std::runtime_error for a fill
// that does not settle.
HopperRunResult simulate_hopper(const HopperScenario& s, const std::filesystem::path& vtk_dir = {},
                                bool quiet = true);

// A hopper command whose scenario was valid but whose run failed (a fill that did not settle, results
// that could not be written, a hopper-matrix cell that threw): a RunFailure, the CLI's exit code 1.
// Bad input throws ScenarioError / std::invalid_argument instead, and a results folder refused before
// any work (its parent cannot be made or is not writable) std::runtime_error (both exit code 2).
class HopperRunFailure : public RunFailure {
 public:
  using RunFailure::RunFailure;
};

// `vgdr hopper`: loads the scenario (ScenarioError on bad input), runs it and writes the results
// folder (discharge.csv, summary.json, plots; vtk/ with hopper.vtk_interval_s > 0). Throws
// HopperRunFailure when the run fails (then no folder is left, and an existing one stays as it was).
void run_hopper(const std::filesystem::path& scenario_file, const std::filesystem::path& out_dir, bool quiet,
                const HopperOverrides& overrides = {});

// hopper-matrix: every material x angle x orifice cell runs `seeds` seeds (hopper.seed = the base
// scenario's seed + k, k = 0 .. seeds - 1; 1 <= seeds <= kMaxHopperMatrixSeeds, else
// std::invalid_argument), each a child `vgdr hopper BASE --material M --set ...` on the run farm
// (scenarios/studies/farm/run_farm.h: this machine, or MPI ranks). Writes regimes.csv (one row per run, with its seed),
// cells.csv (per cell: regime counts, majority, mean +- SD over the seeds; scenarios/hopper/hopper_cells.h),
// regimes.md (Table-4-style grid; with one seed exactly the single-seed table) and regimes.png (the
// Table-4 map: the paper's regime beside the majority, scenarios/hopper/regime_map.h); with paper
// regimes in the presets (paper_hopper_regimes) cells.csv and regimes.md add the paper's regime and
// the agreement counts. Bad input (base scenario, materials, an angle or orifice out of range):
// ScenarioError / std::invalid_argument before any run. A run that throws is an ERR row; after the
// folder is written the command throws HopperRunFailure naming the failed runs. A material is a preset
// name or a preset file (a path ending in .toml, e.g. calibrate's calibrated_material.toml). The
// orifices map to D/d = orifice_in x the base's hopper.particle_diameters_per_inch, or with
// `similarity_inch` (`--material-file`) x similarity_diameters_per_inch (the K*d rule).
// The runs live in the staging folder ".<out name>.partial" (scenarios/studies/staged_study.h), kept
// when the matrix is interrupted; its request (materials, angles, orifices, seeds, the base scenario's
// text, threads) is stored there, and `resume` keeps the finished runs, starts the others again and
// refuses a changed request (a new matrix refuses an existing staging folder). Those refusals, and a
// results folder that cannot be made, are std::runtime_error before any run (exit code 2, as sweep's);
// a stopped matrix is FarmInterrupted, a failed write HopperRunFailure (exit code 1).
inline constexpr int kMaxHopperMatrixSeeds = 100;
struct HopperMatrixOptions {
  int seeds = 1;                 // seeds per cell, [1, kMaxHopperMatrixSeeds]
  bool similarity_inch = false;  // --material-file: D/d by the K*d rule
  bool resume = false;           // continue the interrupted matrix of the same request
};
void run_hopper_matrix(const std::vector<std::string>& materials, const std::vector<double>& angles_deg,
                       const std::vector<double>& orifices_in, const std::filesystem::path& base_scenario,
                       const std::filesystem::path& out_dir, RunFarm& farm, const StudyFarmFlags& flags = {},
                       const HopperMatrixOptions& options = {});

}  // namespace vgdr::scenarios
