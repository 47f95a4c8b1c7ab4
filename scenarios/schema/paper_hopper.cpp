#include "scenarios/schema/paper_hopper.h"

#include <array>
#include <cmath>
#include <string>

namespace vgdr::scenarios {
namespace ph = particles::hopper;

namespace {
constexpr std::array<ph::HopperRegime, 4> kRegimes{ph::HopperRegime::mass_flow, ph::HopperRegime::funnel_flow,
                                                   ph::HopperRegime::intermittent, ph::HopperRegime::no_flow};
constexpr const char* kListKey = "paper_hopper_regimes";

bool same_cell(const PaperHopperRegime& c, double wall_angle_deg, double orifice_in) {
  return std::abs(c.wall_angle_deg - wall_angle_deg) < kPaperCellMatchTolerance &&
         std::abs(c.orifice_in - orifice_in) < kPaperCellMatchTolerance;
}
}  // namespace

std::optional<ph::HopperRegime> hopper_regime_from_code(std::string_view code) {
  for (ph::HopperRegime r : kRegimes)
    if (code == ph::regime_code(r)) return r;
  return std::nullopt;
}

std::vector<std::string> hopper_regime_codes() {
  std::vector<std::string> out;
  for (ph::HopperRegime r : kRegimes) out.emplace_back(ph::regime_code(r));
  return out;
}

std::string paper_hopper_regimes_toml(const std::vector<PaperHopperRegime>& cells) {
  std::string t = "[";
  for (std::size_t i = 0; i < cells.size(); ++i)
    t.append(i ? ", " : "")
        .append("{ wall_angle_deg = ").append(format_number(cells[i].wall_angle_deg))
        .append(", orifice_in = ").append(format_number(cells[i].orifice_in))
        .append(", regime = \"").append(ph::regime_code(cells[i].regime)).append("\" }");
  return t + "]";
}

void bind_paper_hopper_regimes(TableReader& material, std::vector<PaperHopperRegime>& cells) {
  const Range angle = Range::closed(kMinHopperWallAngle_deg, kMaxHopperWallAngle_deg), orifice = Range::positive();
  std::string codes;
  for (const std::string& c : hopper_regime_codes()) codes += (codes.empty() ? "\"" : ", \"") + c + "\"";
  const std::string allowed = "each { wall_angle_deg in " + angle.describe() + " deg, orifice_in in " +
                              orifice.describe() + " in., regime one of " + codes + " }, every key required, each cell once";
  std::vector<TableReader> elements = material.table_list(
      kListKey, allowed, paper_hopper_regimes_toml(cells),
      "the paper's hopper regimes of this powder (Faqih et al. 2006, Table 4: cone wall angle from the horizontal, "
      "orifice in inches, MF mass flow, FF funnel flow, IF intermittent, NF no flow); hopper-matrix compares its "
      "cells with them (none: no comparison)");
  std::vector<PaperHopperRegime> out;
  for (std::size_t i = 0; i < elements.size(); ++i) {
    TableReader& t = elements[i];
    for (const char* key : {"wall_angle_deg", "orifice_in", "regime"})
      if (!t.has(key))
        material.fail(kListKey, "element " + std::to_string(i) + " has no key '" + key +
                                    "' (each element needs wall_angle_deg, orifice_in and regime)");
    PaperHopperRegime c;
    std::string code;
    t.number("wall_angle_deg", c.wall_angle_deg, angle, "deg", "cone wall angle from the horizontal");
    t.number("orifice_in", c.orifice_in, orifice, "in", "orifice diameter, inches");
    t.choice("regime", code, hopper_regime_codes(), "the regime the paper observed");
    t.finish();
    c.regime = *hopper_regime_from_code(code);  // choice() admitted only the codes, and the key is present
    for (std::size_t k = 0; k < out.size(); ++k)
      if (same_cell(out[k], c.wall_angle_deg, c.orifice_in))
        material.fail(kListKey, "element " + std::to_string(i) + " repeats the cell of element " + std::to_string(k) +
                                    " (wall_angle_deg = " + format_number(c.wall_angle_deg) +
                                    ", orifice_in = " + format_number(c.orifice_in) + "): each cell once");
    out.push_back(c);
  }
  if (!material.documenting()) cells = std::move(out);
}

std::optional<ph::HopperRegime> paper_regime_at(const std::vector<PaperHopperRegime>& cells, double wall_angle_deg,
                                                double orifice_in) {
  for (const PaperHopperRegime& c : cells)
    if (same_cell(c, wall_angle_deg, orifice_in)) return c.regime;
  return std::nullopt;
}

}  // namespace vgdr::scenarios
