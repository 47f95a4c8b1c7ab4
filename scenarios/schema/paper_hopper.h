// The paper's hopper regimes carried by a material preset (`paper_hopper_regimes` in [material]):
// the flow regime Faqih et al. (2006, Table 4) observed for the real powder in a cone of a given
// wall angle and orifice, the one home of that fact (hopper-matrix compares its predictions with
// it). A calibrated material (calibrate's calibrated_material.toml) has none unless its file lists
// them. The regime codes are particles::hopper::regime_code's (MF, FF, IF, NF).
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "particles/hopper/flow.h"
#include "scenarios/schema/schema.h"

namespace vgdr::scenarios {

// The range of a cone's wall angle from the horizontal, deg: the [hopper] key wall_angle_deg and
// the cells of paper_hopper_regimes (the paper's cones: 35..75 deg).
inline constexpr double kMinHopperWallAngle_deg = 15.0;
inline constexpr double kMaxHopperWallAngle_deg = 85.0;

// One cell of the paper's table: cone wall angle from the horizontal, deg; orifice diameter,
// inches (the paper's unit; > 0); the regime observed.
struct PaperHopperRegime {
  double wall_angle_deg = 0.0;
  double orifice_in = 0.0;
  particles::hopper::HopperRegime regime = particles::hopper::HopperRegime::no_flow;
};

// The regime of a code "MF", "FF", "IF" or "NF" (exact, upper case); empty for any other text.
std::optional<particles::hopper::HopperRegime> hopper_regime_from_code(std::string_view code);

// The allowed codes as a message lists them: "MF", "FF", "IF", "NF".
std::vector<std::string> hopper_regime_codes();

// Two cells are the same when angle and orifice differ by less than this (deg, in): a cell of
// the grid matches a cell of the paper's list (both come from decimal text such as 0.75).
inline constexpr double kPaperCellMatchTolerance = 1e-9;

// Binds `paper_hopper_regimes` of a [material] table: a list of inline tables
// { wall_angle_deg = A, orifice_in = O, regime = "XX" }; each key required, A within
// [kMinHopperWallAngle_deg, kMaxHopperWallAngle_deg], O > 0, the regime one of the codes, no cell
// twice. Errors (ScenarioError) name the file, line, key, value and the allowed range or set.
void bind_paper_hopper_regimes(TableReader& material, std::vector<PaperHopperRegime>& cells);

// The list as TOML text, "[{ wall_angle_deg = 35, orifice_in = 0.5, regime = \"FF\" }, ...]" ("[]" when
// empty): its value in scenario_values_text and the scenario reference.
std::string paper_hopper_regimes_toml(const std::vector<PaperHopperRegime>& cells);

// The paper's regime at (angle, orifice) from `cells`, or empty when the list has no such cell.
std::optional<particles::hopper::HopperRegime> paper_regime_at(const std::vector<PaperHopperRegime>& cells,
                                                              double wall_angle_deg, double orifice_in);

}  // namespace vgdr::scenarios
