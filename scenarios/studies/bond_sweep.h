// `vgdr bond-sweep`: one scenario at several Bond numbers K (the paper's Sec. 5.2 / Fig. 10 study):
// per K the filtered load-cell RSD, the bed's avalanches from the ground truth (centre-of-mass angle
// drops, coupling/bed_metrics.h), the SD of the moment of inertia of the particle assembly about the
// drum axis, the dilation, and a flow regime; then the straight-line fit SD(I) vs K with its R^2.
// Each K is a child `vgdr run --set material.bond_number=K`, executed by the run farm.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/studies/study_runs.h"

namespace vgdr::scenarios {

// Flow regime of one run from the size of its avalanches (mean COM-angle drop, deg).
struct BondRegimeRule {
  // Defaults from the 3 mm K sweep (docs/validation.md): non-cohesive and weakly cohesive beds slump
  // by 3-4 deg, discrete avalanches drop the COM angle by 30-40 deg, slabs of the whole bed by >= 45.
  double discrete_min_drop_deg = 10.0;  // mean drop below this (or no drops): continuous flow
  double system_min_drop_deg = 45.0;    // mean drop at or above this: system-size (slab) avalanches
};
// "continuous" | "discrete avalanches" | "system-size avalanches". avalanches = number of drops >= the
// detector threshold; mean_drop_deg their mean size.
std::string bond_regime(std::size_t avalanches, double mean_drop_deg, const BondRegimeRule& rule = {});

struct BondSweepOptions {
  // material.bond_number values (vgdr's K, 3 mm grains). Default: the K sweep of docs/validation.md,
  // which spans the paper's three regimes at vgdr's scale (paper K 0..90 x 2/15 = 0..12, plus 15).
  std::vector<double> bond_numbers{0, 3, 6, 9, 12, 15};
  std::vector<std::string> set;  // --set items passed to every run
  StudyFarmFlags farm;           // --jobs, --threads-per-run, --quiet
};

// Runs the sweep and writes bond_sweep.csv, bond_sweep.md, bond_sweep.json and the plots
// sd_inertia_vs_K.png, rsd_vs_K.png into `out_dir` (atomically). Returns 0; throws on bad input
// (a K outside [0, 1000], a K given twice or two sharing the run folder tag "K%05.1f") before any run
// starts or anything is written, and std::runtime_error when a run fails.
int run_bond_sweep(const std::filesystem::path& scenario_file, const BondSweepOptions& options,
                   const std::filesystem::path& out_dir, RunFarm& farm);

}  // namespace vgdr::scenarios
