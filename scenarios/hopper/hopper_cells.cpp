#include "scenarios/hopper/hopper_cells.h"

#include <algorithm>
#include <sstream>

#include "dsp/statistics.h"

namespace vgdr::scenarios {
namespace {

// Mean and sample SD (n - 1; NaN for n < 2) of xs; mean 0 without any (dsp::mean_and_sample_sd).
void mean_sd(const std::vector<double>& xs, double& mean, double& sd) {
  const dsp::MeanSampleSd m = dsp::mean_and_sample_sd(xs);
  mean = xs.empty() ? 0.0 : m.mean;
  sd = m.sd;
}

constexpr std::array<HopperRegime, 4> kAll{HopperRegime::mass_flow, HopperRegime::funnel_flow,
                                           HopperRegime::intermittent, HopperRegime::no_flow};

}  // namespace

int hopper_tie_rank(HopperRegime r) {
  switch (r) {
    case HopperRegime::mass_flow: return 0;
    case HopperRegime::funnel_flow: return 1;
    case HopperRegime::intermittent: return 2;
    case HopperRegime::no_flow: return 3;
  }
  return 0;
}

std::optional<HopperRegime> hopper_majority_regime(const std::array<int, 4>& counts, bool* tie) {
  int best = 0, at_best = 0;
  std::optional<HopperRegime> out;
  for (HopperRegime r : kAll) {
    const int n = counts[static_cast<std::size_t>(r)];
    if (n <= 0) continue;
    if (n > best) {
      best = n;
      at_best = 1;
      out = r;
    } else if (n == best) {
      ++at_best;
      if (hopper_tie_rank(r) > hopper_tie_rank(*out)) out = r;
    }
  }
  if (tie) *tie = at_best > 1;
  return out;
}

HopperCellSummary summarize_hopper_cell(const std::vector<HopperSeedRun>& runs) {
  HopperCellSummary c;
  c.runs = static_cast<int>(runs.size());
  std::vector<double> fractions, rates;
  for (const HopperSeedRun& r : runs) {
    if (!r.ok) {
      ++c.errors;
      continue;
    }
    ++c.counts[static_cast<std::size_t>(r.regime)];
    fractions.push_back(r.discharged_fraction);
    rates.push_back(r.steady_rate_kg_s);
  }
  c.majority = hopper_majority_regime(c.counts, &c.tie);
  const int ok = c.runs - c.errors;
  if (ok > 0) c.flowed_fraction = static_cast<double>(ok - c.counts[static_cast<std::size_t>(HopperRegime::no_flow)]) / ok;
  mean_sd(fractions, c.discharged_fraction_mean, c.discharged_fraction_sd);
  mean_sd(rates, c.steady_rate_mean_kg_s, c.steady_rate_sd_kg_s);
  return c;
}

std::string hopper_cell_label(const HopperCellSummary& c) {
  if (c.runs == 1) return c.majority ? regime_code(*c.majority) : "ERR";
  std::ostringstream os;
  auto frac = [&](int k) {
    std::ostringstream f;
    f << k << '/' << c.runs;
    return f.str();
  };
  if (!c.majority) {
    os << "ERR " << frac(c.errors);
    return os.str();
  }
  os << regime_code(*c.majority) << ' ' << frac(c.counts[static_cast<std::size_t>(*c.majority)]);
  // The others: decreasing count, ties in the tie-rule order (less flowing first).
  std::vector<HopperRegime> others;
  for (HopperRegime r : kAll)
    if (r != *c.majority && c.counts[static_cast<std::size_t>(r)] > 0) others.push_back(r);
  std::stable_sort(others.begin(), others.end(), [&](HopperRegime a, HopperRegime b) {
    const int na = c.counts[static_cast<std::size_t>(a)], nb = c.counts[static_cast<std::size_t>(b)];
    return na != nb ? na > nb : hopper_tie_rank(a) > hopper_tie_rank(b);
  });
  if (!others.empty() || c.errors > 0) {
    os << " (";
    bool first = true;
    for (HopperRegime r : others) {
      os << (first ? "" : ", ") << regime_code(r) << ' ' << frac(c.counts[static_cast<std::size_t>(r)]);
      first = false;
    }
    if (c.errors > 0) os << (first ? "" : ", ") << "ERR " << frac(c.errors);
    os << ')';
  }
  return os.str();
}

std::string hopper_majority_count_text(const HopperCellSummary& c) {
  if (c.runs <= 1 || !c.majority) return {};
  return std::to_string(c.counts[static_cast<std::size_t>(*c.majority)]) + "/" + std::to_string(c.runs);
}

bool hopper_flows(HopperRegime r) { return r != HopperRegime::no_flow; }

HopperAgreement count_agreement(const std::vector<PaperComparison>& cells) {
  HopperAgreement a;
  for (const PaperComparison& c : cells) {
    if (!c.paper) continue;
    ++a.paper_cells;
    if (!c.predicted) continue;
    ++a.compared;
    if (*c.predicted == *c.paper) ++a.same_regime;
    if (hopper_flows(*c.predicted) == hopper_flows(*c.paper)) ++a.same_flow;
  }
  return a;
}

}  // namespace vgdr::scenarios
