// Aggregation of the seeds of one `vgdr hopper-matrix` cell (material x wall angle x orifice): the
// regime counts, the majority regime with a stated tie rule, and mean +- sample SD of the discharged
// fraction and the steady rate over the seeds. Pure functions (no I/O), tested in
// tests/scenarios/hopper/hopper_matrix_seeds_test.cpp.
#pragma once
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "particles/hopper/flow.h"

namespace vgdr::scenarios {

using particles::hopper::HopperRegime;

// One seed's run of a cell.
struct HopperSeedRun {
  bool ok = true;                      // false: the run threw (an "ERR" row); its numbers are ignored
  HopperRegime regime = HopperRegime::no_flow;
  double discharged_fraction = 0.0;    // final discharged / initial mass
  double steady_rate_kg_s = 0.0;       // FlowStatistics::steady_rate_kg_s, kg/s
};

struct HopperCellSummary {
  int runs = 0;                        // seeds in the cell (including failed runs)
  int errors = 0;                      // failed runs
  std::array<int, 4> counts{};         // successful runs per regime, indexed by HopperRegime
                                       // (MF, FF, IF, NF)
  std::optional<HopperRegime> majority;  // the most frequent regime; empty when every run failed
  bool tie = false;                    // the majority was chosen among equally frequent regimes by
                                       // the tie rule (hopper_majority_regime)
  double flowed_fraction = 0.0;        // successful runs that are not NF / successful runs (0 if none)
  double discharged_fraction_mean = 0.0;
  double discharged_fraction_sd = 0.0;   // sample SD (n - 1); NaN for fewer than 2 successful runs
  double steady_rate_mean_kg_s = 0.0;
  double steady_rate_sd_kg_s = 0.0;      // sample SD (n - 1); NaN for fewer than 2 successful runs
};

// Rank of a regime in the tie rule: the LESS-flowing regime wins a tie, in the order
// NF (3) > IF (2) > FF (1) > MF (0). A cell whose seeds split evenly is reported at the
// conservative (less flowing) end, as a hopper designer would; the split stays visible in the label.
int hopper_tie_rank(HopperRegime r);

// The majority regime of per-regime counts (indexed by HopperRegime); ties go to the regime with the
// higher hopper_tie_rank. `tie` (optional) is set to whether several regimes shared the top count.
// Empty when every count is zero.
std::optional<HopperRegime> hopper_majority_regime(const std::array<int, 4>& counts, bool* tie = nullptr);

// Summary of one cell's seeds (any number >= 0; the means are over the successful runs).
HopperCellSummary summarize_hopper_cell(const std::vector<HopperSeedRun>& runs);

// The Table-4-style cell text. One seed: the regime code alone ("NF"; "ERR" if it failed), as the
// single-seed matrix always wrote. Several seeds: the majority with its count, then the other
// regimes seen in decreasing count (ties in the tie-rule order) in brackets, e.g. "NF 3/3",
// "FF 2/3 (NF 1/3)", "NF 1/2 (FF 1/2)" (a tie), "NF 1/3 (IF 1/3, FF 1/3)"; failed runs are listed
// last in the brackets as "ERR k/N"; all failed: "ERR N/N".
std::string hopper_cell_label(const HopperCellSummary& c);

// The majority's count over the seeds, "2/3" (the map's seed count); empty with one seed or when
// every run failed.
std::string hopper_majority_count_text(const HopperCellSummary& c);

// One cell of the grid against the paper (Faqih et al. 2006, Table 4): the paper's regime (empty:
// the paper has no entry for this cell) and the prediction (the cell's majority; empty: every run
// failed).
struct PaperComparison {
  std::optional<HopperRegime> paper;
  std::optional<HopperRegime> predicted;
};

// Agreement with the paper over a set of cells (e.g. one material's row).
struct HopperAgreement {
  int paper_cells = 0;    // cells with a paper entry
  int compared = 0;       // of them, the cells with a prediction (the denominator of both counts)
  int same_regime = 0;    // predicted regime == the paper's
  int same_flow = 0;      // right on flow vs no flow: both NF, or both not NF (hopper_flows)
};

// Whether a regime discharges: MF, FF and IF flow, NF does not.
bool hopper_flows(HopperRegime r);

// Counts the agreement of `cells`; cells without a paper entry are skipped, cells with one but no
// prediction count in paper_cells only.
HopperAgreement count_agreement(const std::vector<PaperComparison>& cells);

}  // namespace vgdr::scenarios
