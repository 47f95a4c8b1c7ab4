// `vgdr calibrate`: the DEM parameters that reproduce a powder's GDR measurements (docs/calibration.md).
// The targets (scenarios/studies/calibration_targets.h) are RSD per speed (or a flow index) with their
// SEs, optionally a dilation. The method copes with a noisy objective (the seed spread of the RSD is
// 1-10 % of it): a design over the Bond number K, log-spaced over --k-range, several seeds per point,
// each run a child `vgdr run` on the run farm; per speed the isotonic (monotone non-decreasing) fit of
// the seeds' mean RSD vs K with its SE; chi2(K) over the targets (target SE and model SE combined), its
// minimum and the 68 % interval (delta chi2 = 1); then a second batch of runs inside the design
// interval that brackets that interval (sequential design) and the same fit on all runs.
// With --fit mu_pp (K and the particle-particle static friction mu_s_pp, mu_d_pp = mu_s_pp - 0.1 as the
// presets) the design is a grid over (ln K, mu_s_pp), each measured quantity (RSD per speed, the mean
// dilation over the speeds) gets a surrogate built from the grid's friction columns (along each the
// monotone fit of the RSD, or the dilation's means, in ln K; linear in mu_s_pp between columns), and
// chi2 on the surrogates is minimised by NLopt's BOBYQA (LN_BOBYQA: derivative-free, bounded; started
// from the best point of the profile grids), the intervals from the profiles (chi2 minimised over the
// other parameter, delta chi2 = 1); the second batch refines the column(s) where the fit lies, in K, as
// the K-only calibration does.
// The runs live in ".<out name>.partial" beside --out with calibration_request.json and a lock
// (scenarios/studies/staged_study.h): `--resume` keeps the finished runs, continues checkpointed ones
// and plans the second batch again from the same first batch (the plan is deterministic).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/studies/calibration_targets.h"
#include "scenarios/studies/study_runs.h"

namespace vgdr::scenarios {

// The largest Bond number --k-range may reach (the bond-sweep's bound; the paper's K is 0..90).
inline constexpr double kMaxCalibrationBondNumber = 1000.0;
// The largest --seeds and the most design points per parameter (each multiplies the runs).
inline constexpr int kMaxCalibrationSeeds = 100;
inline constexpr int kMaxCalibrationPoints = 50;
// The fewest values per parameter of the first batch: a curve along K needs two points, and so does the
// surrogate's interpolation between friction columns.
inline constexpr int kMinDesignPoints = 2;
inline constexpr int kMinMuPoints = 2;

struct CalibrationOptions {
  CalibrationTargetFlags targets;
  bool fit_mu_pp = false;          // --fit mu_pp: also the particle-particle friction (needs a dilation target)
  std::string k_range = "1:30";    // --k-range LO:HI, the design's K range (0 < LO < HI <= 1000)
  int design_points = 5;           // --design-points: K values of the first batch, log-spaced
  int refine_points = 3;           // --refine-points: K values of the second batch (0: none)
  int seeds = 3;                   // --seeds: runs per point and speed (scenario seed, +1, ...)
  std::string mu_range = "0.3:0.9";  // --mu-range LO:HI of mu_s_pp (LO >= mu_dynamic_gap); with --fit mu_pp
  int mu_points = 3;               // --mu-points: mu_s_pp values of the first batch, equally spaced
  double mu_dynamic_gap = 0.1;     // mu_d_pp = mu_s_pp - this (the presets' choice)
  int profile_points = 2001;       // grid of the chi2 profiles, log-spaced in K (linear in mu)
  int k_digits = 3;                // significant digits of a run's K (and mu): its folder name holds it
  // With --fit mu_pp: a surrogate that misses a design point's mean by more than this many pooled SEs
  // (pooled_point_se) is reported as not following the runs there (a warning and calibration.json's
  // fit.lack_of_fit). 4: with ~30 degrees of freedom in the pool, about one false alarm in 30
  // calibrations of 75 point-surrogate pairs.
  double lack_of_fit_z = 4.0;
  bool resume = false;             // --resume: continue the interrupted calibration of the same request
  std::vector<std::string> set;    // --set items for every run
  // --reuse-runs: folders of earlier calibrations (output or staging) whose finished runs that are the
  // same run as one of this calibration are copied instead of run (scenarios/studies/calibration_reuse.h)
  std::vector<std::string> reuse_runs;
  StudyFarmFlags farm;             // --jobs, --threads-per-run, --quiet
  std::string command_line;        // the command as typed, for the preset's comments
};

// Runs the calibration and writes calibrated_material.toml, calibration.json, rsd_vs_K.png and with
// --fit mu_pp dilation_vs_K.png (each with its .dat/.gp) into `out_dir` atomically. Every input is checked before the first run (errors name
// the flag or file); a target outside what the K range gives is a warning after the first batch,
// naming the nearest achievable value. Returns 0; throws std::invalid_argument for bad input and
// std::runtime_error when runs fail (continue with --resume after fixing the cause).
int run_calibration(const std::filesystem::path& scenario_file, const CalibrationOptions& options,
                    const std::filesystem::path& out_dir, RunFarm& farm);

}  // namespace vgdr::scenarios
