#include "dsp/filter_study_seeds.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <map>
#include <stdexcept>

#include "dsp/format.h"
#include "dsp/statistics.h"

namespace vgdr::dsp {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool same_speed(double a, double b) { return std::abs(a - b) <= kFlowIndexSpeedTolerance_rpm; }

// Whether a bin at f_hz lies within +-half_width_hz of one of the lines (the notch's rule).
bool in_line_window(double f_hz, std::span<const double> lines_hz, double half_width_hz) {
  for (double line : lines_hz)
    if (!(std::abs(f_hz - line) > half_width_hz)) return true;
  return false;
}

// The brick-wall spectrum of x in `band` with the line windows removed (when `notch`), inverse
// transformed: the filtered signal.
std::vector<double> masked_bandpass(std::span<const double> x, double fs, const Band& band,
                                    std::span<const double> lines_hz, double half_width_hz, FftPlanCache& cache) {
  const std::size_t n = x.size();
  const BinRange keep = brickwall_bins(n, fs, band.lo_hz, band.hi_hz);
  auto fft = cache.acquire(n);
  std::copy(x.begin(), x.end(), fft->real().begin());
  fft->forward();
  auto X = fft->spectrum();
  const double df = fs / static_cast<double>(n);
  for (std::size_t k = 0; k < X.size(); ++k) {
    const bool kept = k >= keep.first && k <= keep.last && !in_line_window(static_cast<double>(k) * df, lines_hz, half_width_hz);
    if (!kept) X[k] = {0.0, 0.0};
  }
  fft->inverse();
  std::vector<double> out(n);
  const auto y = fft->real();
  const double scale = 1.0 / static_cast<double>(n);  // as brickwall_bandpass: no line, the same bytes
  for (std::size_t i = 0; i < n; ++i) out[i] = y[i] * scale;
  return out;
}

double rsd_percent(std::span<const double> f, double bed_weight_N) {
  return rsd_percent_of_bed_weight(standard_deviation(f), bed_weight_N);
}

double ratio_minus_one(double a, double b) { return b > 0 && std::isfinite(a) ? a / b - 1.0 : kNaN; }
}  // namespace

SeedSpread seed_spread(std::span<const double> values) {
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  return mean_and_sample_sd(v);
}

std::vector<double> drum_locked_lines_hz(double line_hz, const Band& band) {
  if (!(line_hz > 0)) throw std::invalid_argument("drum-locked line " + format_number(line_hz, 6) + " Hz must be > 0");
  std::vector<double> lines;
  for (int k = 1; k * line_hz <= band.hi_hz; ++k)
    if (k * line_hz >= band.lo_hz) lines.push_back(k * line_hz);
  return lines;
}

double notched_bin_fraction(std::size_t n, double fs, const Band& band, std::span<const double> lines_hz,
                            double half_width_hz) {
  if (!(half_width_hz >= 0))
    throw std::invalid_argument("notch half width " + format_number(half_width_hz, 6) + " Hz must be >= 0");
  const BinRange keep = brickwall_bins(n, fs, band.lo_hz, band.hi_hz);
  const double df = fs / static_cast<double>(n);
  std::size_t notched = 0;
  for (std::size_t k = keep.first; k <= keep.last; ++k)
    notched += in_line_window(static_cast<double>(k) * df, lines_hz, half_width_hz) ? 1 : 0;
  return static_cast<double>(notched) / static_cast<double>(keep.count());
}

std::vector<double> notched_brickwall_bandpass(std::span<const double> x, double fs, const Band& band,
                                               std::span<const double> lines_hz, double half_width_hz,
                                               FftPlanCache& cache) {
  if (!(half_width_hz >= 0))
    throw std::invalid_argument("notch half width " + format_number(half_width_hz, 6) + " Hz must be >= 0");
  return masked_bandpass(x, fs, band, lines_hz, half_width_hz, cache);
}

DrumLineEffect drum_line_effect(std::span<const double> load, std::span<const double> e, double fs, double w,
                                double line_hz, const Band& band, double half_width_hz, FftPlanCache& cache) {
  const std::vector<double> lines = drum_locked_lines_hz(line_hz, band);
  const std::vector<double> f = brickwall_bandpass(load, fs, band.lo_hz, band.hi_hz, cache);
  const std::vector<double> fn = notched_brickwall_bandpass(load, fs, band, lines, half_width_hz, cache);
  DrumLineEffect d;
  d.lines = lines.size();
  const double var_f = variance(f);
  // Parseval: the band's variance splits into the notched part and the lines' windows (F - F_n).
  d.share_of_in_band_variance = var_f > 0 ? std::clamp(1.0 - variance(fn) / var_f, 0.0, 1.0) : 0.0;
  d.window_fraction = notched_bin_fraction(load.size(), fs, band, lines, half_width_hz);
  d.prominence = d.window_fraction > 0 ? d.share_of_in_band_variance / d.window_fraction : kNaN;
  d.rsd_percent = rsd_percent(f, w);
  d.rsd_notched_percent = rsd_percent(fn, w);
  d.rsd_change = ratio_minus_one(standard_deviation(fn), standard_deviation(f));
  d.rsd_error_band = d.rsd_error_notched = d.rsd_error_band_notched = kNaN;
  if (!e.empty()) {
    const double sd_t = standard_deviation(brickwall_bandpass(e, fs, band.lo_hz, band.hi_hz, cache));
    const double sd_tn = standard_deviation(notched_brickwall_bandpass(e, fs, band, lines, half_width_hz, cache));
    d.rsd_error_band = ratio_minus_one(standard_deviation(f), sd_t);
    d.rsd_error_notched = ratio_minus_one(standard_deviation(fn), sd_t);
    d.rsd_error_band_notched = ratio_minus_one(standard_deviation(fn), sd_tn);
  }
  return d;
}

std::vector<double> block_rsd_percent(std::span<const double> load, double fs, const Band& band, double block_s,
                                      double w, FftPlanCache& cache) {
  if (!(block_s > 0)) throw std::invalid_argument("block_s = " + format_number(block_s, 6) + " must be > 0");
  const auto block = static_cast<std::size_t>(std::floor(block_s * fs));
  if (block < 2 || load.size() < 2 * block) return {};
  const std::vector<double> f = brickwall_bandpass(load, fs, band.lo_hz, band.hi_hz, cache);
  std::vector<double> out;
  for (std::size_t start = 0; start + block <= f.size(); start += block)
    out.push_back(rsd_percent(std::span<const double>(f).subspan(start, block), w));
  return out;
}

Band rule_band(const SpeedBandRule& rule, double speed_rpm, double max_hi_hz, double min_width_ratio) {
  const double hi = rule.hi_coefficient * std::pow(speed_rpm / 60.0, rule.exponent);
  return {rule.lo_hz, std::clamp(hi, rule.lo_hz * min_width_ratio, max_hi_hz)};
}

SpeedBandRule fit_speed_rule(std::span<const Band> best, std::span<const double> speeds_rpm, double lo_hz) {
  if (best.empty() || best.size() != speeds_rpm.size())
    throw std::invalid_argument("fit_speed_rule: need as many speeds as bands, at least one");
  std::vector<double> ln_f, ln_hi;
  for (std::size_t i = 0; i < best.size(); ++i) {
    if (!(best[i].hi_hz > 0) || !(speeds_rpm[i] > 0))
      throw std::invalid_argument("fit_speed_rule: band high edge " + format_number(best[i].hi_hz, 6) +
                                  " Hz and speed " + format_number(speeds_rpm[i], 6) + " rpm must be > 0");
    ln_f.push_back(std::log(speeds_rpm[i] / 60.0));
    ln_hi.push_back(std::log(best[i].hi_hz));
  }
  const bool one_speed = std::all_of(ln_f.begin(), ln_f.end(), [&](double x) { return x == ln_f.front(); });
  if (one_speed) return {lo_hz, std::exp(seed_spread(ln_hi).mean), 0.0};
  const LinearFit line = linear_fit(ln_f, ln_hi);
  return {lo_hz, std::exp(line.intercept), line.slope};
}

}  // namespace vgdr::dsp

namespace vgdr::dsp {
namespace {

bool is_cohesive(const RunInfo& r) { return !r.is_control && r.has_truth && r.speed_rpm.has_value(); }

// The cohesive runs grouped by (material, speed), material in first-seen order, speeds ascending,
// each group's runs in seed order.
std::vector<std::vector<std::size_t>> cohesive_groups(const StudyResult& s) {
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t r = 0; r < s.runs.size(); ++r) {
    if (!is_cohesive(s.runs[r])) continue;
    auto g = std::find_if(groups.begin(), groups.end(), [&](const auto& grp) {
      const RunInfo& a = s.runs[grp.front()];
      return a.material == s.runs[r].material && same_speed(*a.speed_rpm, *s.runs[r].speed_rpm);
    });
    if (g == groups.end()) groups.push_back({r});
    else g->push_back(r);
  }
  std::vector<std::string> order;
  for (const auto& g : groups)
    if (std::find(order.begin(), order.end(), s.runs[g.front()].material) == order.end())
      order.push_back(s.runs[g.front()].material);
  auto key = [&](const std::vector<std::size_t>& g) {
    const RunInfo& a = s.runs[g.front()];
    return std::make_pair(std::find(order.begin(), order.end(), a.material) - order.begin(), *a.speed_rpm);
  };
  std::stable_sort(groups.begin(), groups.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
  for (auto& g : groups)
    std::stable_sort(g.begin(), g.end(), [&](std::size_t a, std::size_t b) {
      return s.runs[a].seed.value_or(0) < s.runs[b].seed.value_or(0);
    });
  return groups;
}

// The SD(F) and bed weights of the control runs at `speed_rpm` in band b under filter f.
std::vector<RunSd> control_sds(const StudyResult& s, std::size_t f, std::size_t b, double speed_rpm) {
  std::vector<RunSd> sd;
  for (std::size_t r = 0; r < s.runs.size(); ++r)
    if (s.runs[r].is_control && s.runs[r].speed_rpm && same_speed(*s.runs[r].speed_rpm, speed_rpm))
      sd.push_back({s.metrics_at(r, f, b).sd_load_N, s.runs[r].bed_weight_N});
  return sd;
}

GroupBand group_band(const StudyResult& s, std::span<const std::size_t> runs, std::size_t f, std::size_t b) {
  GroupBand g;
  g.band_index = b;
  g.band = s.grid.bands[b];
  std::vector<double> score, corr, err, err_bb, rsd;
  std::vector<RunSd> sd;
  bool within = true;
  for (std::size_t r : runs) {
    const BandMetrics& m = s.metrics_at(r, f, b);
    score.push_back(m.corr_broadband_truth);
    corr.push_back(m.corr_filtered_truth);
    err.push_back(m.rsd_error_band);
    err_bb.push_back(m.rsd_error_broadband);
    rsd.push_back(m.rsd_load_percent);
    sd.push_back({m.sd_load_N, s.runs[r].bed_weight_N});
    within = within && std::isfinite(m.rsd_error_band) &&
             std::abs(m.rsd_error_band) <= s.options.ranking.max_rsd_error;
  }
  g.score = seed_spread(score);
  g.corr_filtered = seed_spread(corr);
  g.rsd_error_band = seed_spread(err);
  g.rsd_error_broadband = seed_spread(err_bb);
  g.rsd_load_percent = seed_spread(rsd);
  const std::vector<RunSd> controls = control_sds(s, f, b, *s.runs[runs.front()].speed_rpm);
  g.separation_ratio = separation_ratio(sd, controls);
  g.eligible = within && (controls.empty() || g.separation_ratio >= s.options.ranking.min_separation_ratio);
  return g;
}

// The ranking of bands: an eligible band above an ineligible one, then the higher score (a tie keeps
// the earlier band).
bool ranks_above(bool eligible, double score, bool best_eligible, double best_score) {
  return (eligible && !best_eligible) || (eligible == best_eligible && score > best_score);
}

// The best band for `runs` under filter f: eligible bands first, then the highest mean score, ties by
// band order.
GroupBand best_band(const StudyResult& s, std::span<const std::size_t> runs, std::size_t f) {
  std::optional<GroupBand> best;
  for (std::size_t b = 0; b < s.grid.bands.size(); ++b) {
    GroupBand g = group_band(s, runs, f, b);
    if (!std::isfinite(g.score.mean)) continue;
    if (!best || ranks_above(g.eligible, g.score.mean, best->eligible, best->score.mean)) best = std::move(g);
  }
  return best ? *best : group_band(s, runs, f, s.grid.paper_index);
}

GroupSummary summarize_group(const StudyResult& s, const std::vector<std::size_t>& runs, std::size_t f) {
  GroupSummary g;
  g.material = s.runs[runs.front()].material;
  g.speed_rpm = *s.runs[runs.front()].speed_rpm;
  g.filter = f;
  g.runs = runs;
  g.paper = group_band(s, runs, f, s.grid.paper_index);
  g.best = best_band(s, runs, f);
  std::vector<double> lo, hi, peak;
  for (std::size_t r : runs) {
    const std::size_t one[] = {r};
    g.best_per_seed.push_back(best_band(s, one, f).band);
    lo.push_back(g.best_per_seed.back().lo_hz);
    hi.push_back(g.best_per_seed.back().hi_hz);
    peak.push_back(s.runs[r].truth_peak_hz);
    const BandAssessment a = assess_band(s, r, f, s.grid.paper_index, s.options.adequacy);
    if (a.adequate) ++g.paper_adequate_seeds;
    for (const std::string& why : a.reasons) g.paper_reasons.push_back(s.runs[r].label + ": " + why);
  }
  g.best_lo_hz = seed_spread(lo);
  g.best_hi_hz = seed_spread(hi);
  g.truth_peak_hz = seed_spread(peak);
  return g;
}

std::vector<LowEdgeRow> low_edge_rows(const StudyResult& s) {
  std::vector<double> speeds;
  for (const RunInfo& r : s.runs)
    if (is_cohesive(r) && std::none_of(speeds.begin(), speeds.end(), [&](double v) { return same_speed(v, *r.speed_rpm); }))
      speeds.push_back(*r.speed_rpm);
  std::sort(speeds.begin(), speeds.end());
  std::vector<LowEdgeRow> rows;
  for (std::size_t f = 0; f < s.options.filters.size(); ++f) {
    for (double rpm : speeds) {
      for (std::size_t b = 0; b < s.grid.bands.size(); ++b) {
        if (s.grid.bands[b].hi_hz != s.options.grid.paper_hi_hz) continue;
        std::vector<double> score, err, wob;
        for (std::size_t r = 0; r < s.runs.size(); ++r) {
          if (!is_cohesive(s.runs[r]) || !same_speed(*s.runs[r].speed_rpm, rpm)) continue;
          const BandMetrics& m = s.metrics_at(r, f, b);
          score.push_back(m.corr_broadband_truth);
          err.push_back(m.rsd_error_band);
          wob.push_back(m.wobble_residual_fraction);
        }
        rows.push_back({f, rpm, s.grid.bands[b].lo_hz, seed_spread(score), seed_spread(err), seed_spread(wob)});
      }
    }
  }
  return rows;
}

// The speed rule of filter f fitted on the groups' best bands, leaving out `without` (empty: none).
std::optional<SpeedBandRule> fit_rule(const StudyResult& s, const std::vector<GroupSummary>& groups, std::size_t f,
                                      const std::string& without) {
  std::vector<Band> best;
  std::vector<double> rpm;
  for (const GroupSummary& g : groups) {
    if (g.filter != f || (!without.empty() && g.material == without)) continue;
    best.push_back(g.best.band);
    rpm.push_back(g.speed_rpm);
  }
  if (best.empty()) return std::nullopt;
  return fit_speed_rule(best, rpm, s.options.grid.paper_lo_hz);
}

// The best fixed band of filter f (FixedBandChoice) over the groups, leaving out `without` (empty:
// none); nothing without a group.
std::optional<FixedBandChoice> choose_fixed_band(const StudyResult& s, const std::vector<GroupSummary>& groups,
                                                 std::size_t f, const std::string& without) {
  std::optional<FixedBandChoice> best;
  for (std::size_t b = 0; b < s.grid.bands.size(); ++b) {
    FixedBandChoice c{b, s.grid.bands[b], true, 0.0};
    std::size_t n = 0;
    bool finite = true;
    for (const GroupSummary& g : groups) {
      if (g.filter != f || (!without.empty() && g.material == without)) continue;
      const GroupBand gb = group_band(s, g.runs, f, b);
      finite = finite && std::isfinite(gb.score.mean);
      c.eligible_everywhere = c.eligible_everywhere && gb.eligible;
      c.mean_score += gb.score.mean;
      ++n;
    }
    if (n == 0 || !finite) continue;
    c.mean_score /= static_cast<double>(n);
    if (!best || ranks_above(c.eligible_everywhere, c.mean_score, best->eligible_everywhere, best->mean_score))
      best = c;
  }
  return best;
}

// Per material: what `fit(filter, without)` gives, at [filter * 2 + (0: fitted on every material, 1:
// fitted without this one, nothing unless leave_one_out)].
template <class T, class Fit>
std::map<std::string, std::vector<std::optional<T>>> per_material(const std::vector<GroupSummary>& groups,
                                                                   std::size_t n_filters, bool leave_one_out, Fit fit) {
  std::map<std::string, std::vector<std::optional<T>>> out;
  for (const GroupSummary& g : groups) {
    if (out.count(g.material)) continue;
    auto& m = out[g.material];
    for (std::size_t f = 0; f < n_filters; ++f) {
      m.push_back(fit(f, std::string()));
      m.push_back(leave_one_out ? fit(f, g.material) : std::nullopt);
    }
  }
  return out;
}

}  // namespace
}  // namespace vgdr::dsp

namespace vgdr::dsp {
namespace {

// What the summary derives per cohesive run from its RunSignalExtras and the fitted rules.
struct RunExtras {
  double block_cv = kNaN;                  // SD / mean of the block RSDs
  std::vector<double> rule_rsd_percent;    // [filter * 2 + (0: rule, 1: rule without the material)]
};

double coefficient_of_variation(const std::vector<double>& v) {
  const SeedSpread s = seed_spread(v);
  return s.mean > 0 ? s.sd / s.mean : kNaN;
}

RunExtras run_extras(const StudyResult& s, std::size_t r, const RunSignalExtras& signals,
                     const std::vector<std::optional<SpeedBandRule>>& rules) {
  const RunInfo& info = s.runs[r];
  RunExtras x;
  x.block_cv = coefficient_of_variation(signals.block_rsd_percent);
  for (std::size_t k = 0; k < rules.size(); ++k) {
    x.rule_rsd_percent.push_back(kNaN);
    if (!rules[k] || rules[k]->lo_hz != signals.profile_lo_hz) continue;
    const Band b = rule_band(*rules[k], *info.speed_rpm, s.options.grid.hi_max_hz);
    x.rule_rsd_percent.back() = profile_rsd_percent(signals, k / 2, b.hi_hz);
  }
  return x;
}

// The flow index of one seed's runs (speed -> run) with `rsd_of(run)`; NaN unless every speed of
// kFlowIndexSpeeds_rpm has a run.
template <class RsdOf>
double seed_flow_index(const std::vector<std::pair<double, std::size_t>>& by_speed, RsdOf rsd_of) {
  std::vector<SpeedRsd> m;
  for (const auto& [rpm, r] : by_speed)
    for (double fi_rpm : kFlowIndexSpeeds_rpm)
      if (same_speed(rpm, fi_rpm)) m.push_back({rpm, rsd_of(r)});
  if (m.size() != std::size(kFlowIndexSpeeds_rpm)) return kNaN;
  for (const SpeedRsd& x : m)
    if (!std::isfinite(x.rsd_percent)) return kNaN;
  return flow_index(m).value;
}

}  // namespace
}  // namespace vgdr::dsp

namespace vgdr::dsp {
namespace {

const GroupSummary* find_group(const std::vector<GroupSummary>& groups, const std::string& material, double rpm,
                               std::size_t f) {
  for (const GroupSummary& g : groups)
    if (g.filter == f && g.material == material && same_speed(g.speed_rpm, rpm)) return &g;
  return nullptr;
}

// Per material: per seed, its cohesive runs as (speed, run index).
std::map<std::string, std::map<long long, std::vector<std::pair<double, std::size_t>>>> runs_by_seed(
    const StudyResult& s) {
  std::map<std::string, std::map<long long, std::vector<std::pair<double, std::size_t>>>> out;
  for (std::size_t r = 0; r < s.runs.size(); ++r)
    if (is_cohesive(s.runs[r])) out[s.runs[r].material][s.runs[r].seed.value_or(0)].push_back({*s.runs[r].speed_rpm, r});
  return out;
}

// Per material: [filter * 2 + (0: chosen on every material, 1: without this one)] (per_material).
using SpeedRules = std::map<std::string, std::vector<std::optional<SpeedBandRule>>>;
using FixedBands = std::map<std::string, std::vector<std::optional<FixedBandChoice>>>;

std::vector<FlowIndexRow> flow_index_rows(const StudyResult& s, const std::vector<GroupSummary>& groups,
                                          const std::vector<RunExtras>& extras, const SpeedRules& rules,
                                          const FixedBands& fixed, std::vector<std::string>& notes) {
  const std::size_t paper = s.grid.paper_index;
  const std::string choices[] = {"paper band", "best band per speed", "speed rule", "speed rule, fitted without it",
                                 "best fixed band", "best fixed band, chosen without it"};
  std::vector<FlowIndexRow> rows;
  for (std::size_t f = 0; f < s.options.filters.size(); ++f) {
    for (const auto& material_seeds : runs_by_seed(s)) {
      // Named references, not structured bindings: the lambdas below capture them (C++17 forbids
      // capturing a structured binding; clang rejects it).
      const std::string& material = material_seeds.first;
      const auto& seeds = material_seeds.second;
      const std::optional<SpeedBandRule>* rule = &rules.at(material)[f * 2];
      const std::optional<FixedBandChoice>* fix = &fixed.at(material)[f * 2];
      auto rsd_in = [&](std::size_t r, std::size_t b) { return s.metrics_at(r, f, b).rsd_load_percent; };
      std::vector<std::vector<double>> fi(6), truth(6);
      for (const auto& [seed, by_speed] : seeds) {
        const double t = seed_flow_index(by_speed, [&](std::size_t r) { return s.metrics_at(r, f, paper).rsd_truth_broadband_percent; });
        fi[0].push_back(seed_flow_index(by_speed, [&](std::size_t r) { return rsd_in(r, paper); }));
        fi[1].push_back(seed_flow_index(by_speed, [&](std::size_t r) {
          return rsd_in(r, find_group(groups, material, *s.runs[r].speed_rpm, f)->best.band_index);
        }));
        for (std::size_t k = 0; k < 2; ++k) {
          fi[2 + k].push_back(seed_flow_index(by_speed, [&](std::size_t r) { return extras[r].rule_rsd_percent[f * 2 + k]; }));
          fi[4 + k].push_back(fix[k] ? seed_flow_index(by_speed, [&](std::size_t r) { return rsd_in(r, fix[k]->band_index); })
                                     : kNaN);
        }
        for (auto& v : truth) v.push_back(t);
      }
      if (std::none_of(fi[0].begin(), fi[0].end(), [](double v) { return std::isfinite(v); })) {
        if (f == 0) notes.push_back(material + ": no seed has all four flow-index speeds (5, 10, 15, 20 rpm)");
        continue;
      }
      for (std::size_t c = 0; c < 6; ++c) {
        FlowIndexRow row{f, material, choices[c], {}, {}, seed_spread(fi[c]), seed_spread(truth[c]), {}};
        if (c == 0) row.band = s.grid.bands[paper];
        if ((c == 2 || c == 3) && rule[c - 2]) row.rule = *rule[c - 2];
        if (c >= 4 && fix[c - 4]) row.band = fix[c - 4]->band;
        std::vector<double> err;
        for (std::size_t i = 0; i < fi[c].size(); ++i) err.push_back(ratio_minus_one(fi[c][i], truth[c][i]));
        row.relative_error = seed_spread(err);
        rows.push_back(row);
      }
    }
  }
  return rows;
}

// Per filter: does the out-of-sample `choice` ("speed rule, fitted without it", "best fixed band,
// chosen without it") beat the paper band on every material's flow index?
std::vector<bool> beats_paper_on_all(const std::vector<FlowIndexRow>& rows, std::size_t filters,
                                     const std::string& choice) {
  std::vector<bool> out(filters, false);
  for (std::size_t f = 0; f < filters; ++f) {
    bool any = false, all = true;
    for (const FlowIndexRow& p : rows) {
      if (p.filter != f || p.choice != "paper band") continue;
      for (const FlowIndexRow& q : rows) {
        if (q.filter != f || q.material != p.material || q.choice != choice) continue;
        any = true;
        all = all && std::abs(q.relative_error.mean) < std::abs(p.relative_error.mean);
      }
    }
    out[f] = any && all;
  }
  return out;
}

}  // namespace

void validate(const SeedSummaryOptions& o) {
  if (!(o.block_s > 0)) throw std::invalid_argument("block_s = " + format_number(o.block_s, 6) + " must be > 0");
  if (!(o.line_half_width_hz >= 0))
    throw std::invalid_argument("line_half_width_hz = " + format_number(o.line_half_width_hz, 6) + " must be >= 0");
  if (o.rule_profile_points < 2)
    throw std::invalid_argument("rule_profile_points = " + std::to_string(o.rule_profile_points) + " must be >= 2");
}

RunSignalExtras run_signal_extras(const RunInfo& info, const StudyRun& run, const FilterStudyOptions& options,
                                  const SeedSummaryOptions& o, FftPlanCache& cache) {
  validate(o);
  RunSignalExtras x;
  if (!is_cohesive(info)) return x;
  const std::vector<double> e = truth_equivalent_load(run.truth, info.truth_to_load_factor);
  const Band paper{options.grid.paper_lo_hz, options.grid.paper_hi_hz};
  if (info.structure.wobble_hz)
    x.lines = drum_line_effect(run.load_N, e, run.sample_rate_hz, run.bed_weight_N, *info.structure.wobble_hz, paper,
                               o.line_half_width_hz, cache);
  x.block_rsd_percent = block_rsd_percent(run.load_N, run.sample_rate_hz, paper, o.block_s, run.bed_weight_N, cache);
  x.profile_lo_hz = paper.lo_hz;
  x.profile_hi_hz = log_spaced(paper.lo_hz * kRuleMinWidthRatio, options.grid.hi_max_hz, o.rule_profile_points);
  for (FilterKind filter : options.filters) {
    std::vector<double> rsd;
    for (double hi : x.profile_hi_hz) {
      try {
        rsd.push_back(rsd_percent(band_pass(run.load_N, run.sample_rate_hz, {paper.lo_hz, hi}, filter,
                                            options.butterworth, cache),
                                  run.bed_weight_N));
      } catch (const std::invalid_argument&) {
        if (filter != FilterKind::brickwall) throw;
        rsd.push_back(kNaN);  // a band narrower than the record's bin spacing holds no bin (brickwall_bins)
      }
    }
    x.profile_rsd_percent.push_back(std::move(rsd));
  }
  return x;
}

double profile_rsd_percent(const RunSignalExtras& x, std::size_t filter, double hi_hz) {
  const std::vector<double>& h = x.profile_hi_hz;
  if (filter >= x.profile_rsd_percent.size() || h.size() < 2 || !(hi_hz >= h.front() && hi_hz <= h.back()))
    return kNaN;
  const std::vector<double>& v = x.profile_rsd_percent[filter];
  const auto upper = std::upper_bound(h.begin(), h.end(), hi_hz);
  const std::size_t i = upper == h.end() ? h.size() - 2 : static_cast<std::size_t>(upper - h.begin()) - 1;
  const double t = (std::log(hi_hz) - std::log(h[i])) / (std::log(h[i + 1]) - std::log(h[i]));
  return v[i] + t * (v[i + 1] - v[i]);
}

SeedStudySummary summarize_over_seeds(const StudyResult& s, std::span<const StudyRun> runs,
                                      const SeedSummaryOptions& o, FftPlanCache& cache) {
  if (runs.size() != s.runs.size())
    throw std::invalid_argument("summarize_over_seeds: " + std::to_string(runs.size()) + " runs for a study of " +
                                std::to_string(s.runs.size()));
  std::vector<RunSignalExtras> extras;
  for (std::size_t r = 0; r < runs.size(); ++r) extras.push_back(run_signal_extras(s.runs[r], runs[r], s.options, o, cache));
  return summarize_over_seeds(s, extras, o);
}

SeedStudySummary summarize_over_seeds(const StudyResult& s, std::span<const RunSignalExtras> signals,
                                      const SeedSummaryOptions& o) {
  if (signals.size() != s.runs.size())
    throw std::invalid_argument("summarize_over_seeds: " + std::to_string(signals.size()) +
                                " runs' signal extras for a study of " + std::to_string(s.runs.size()));
  validate(o);
  const std::size_t n_filters = s.options.filters.size();
  SeedStudySummary out;
  const auto groups = cohesive_groups(s);
  for (const auto& g : groups)
    for (std::size_t f = 0; f < n_filters; ++f) out.groups.push_back(summarize_group(s, g, f));
  std::vector<RunExtras> extras(s.runs.size());
  for (std::size_t f = 0; f < n_filters; ++f) {
    out.rules.push_back(fit_rule(s, out.groups, f, "").value_or(SpeedBandRule{}));
    out.fixed_bands.push_back(choose_fixed_band(s, out.groups, f, "").value_or(FixedBandChoice{}));
  }
  const SpeedRules rules = per_material<SpeedBandRule>(
      out.groups, n_filters, o.leave_one_material_out,
      [&](std::size_t f, const std::string& without) { return fit_rule(s, out.groups, f, without); });
  const FixedBands fixed = per_material<FixedBandChoice>(
      out.groups, n_filters, o.leave_one_material_out,
      [&](std::size_t f, const std::string& without) { return choose_fixed_band(s, out.groups, f, without); });
  for (std::size_t r = 0; r < s.runs.size(); ++r) {
    if (!is_cohesive(s.runs[r])) continue;
    extras[r] = run_extras(s, r, signals[r], rules.at(s.runs[r].material));
  }
  for (GroupSummary& g : out.groups) {
    std::vector<double> share, change, err, err_n, cv, window, prominence;
    for (std::size_t r : g.runs) {
      if (const auto& lines = signals[r].lines) {
        share.push_back(lines->share_of_in_band_variance);
        change.push_back(lines->rsd_change);
        err.push_back(lines->rsd_error_notched);
        err_n.push_back(lines->rsd_error_band_notched);
        window.push_back(lines->window_fraction);
        prominence.push_back(lines->prominence);
      }
      cv.push_back(extras[r].block_cv);
    }
    g.line_share = seed_spread(share);
    g.notch_rsd_change = seed_spread(change);
    g.notch_rsd_error = seed_spread(err);
    g.notch_rsd_error_band = seed_spread(err_n);
    g.line_window_fraction = seed_spread(window);
    g.line_prominence = seed_spread(prominence);
    g.block_rsd_cv = seed_spread(cv);
  }
  out.low_edges = low_edge_rows(s);
  for (std::size_t r = 0; r < s.runs.size(); ++r)
    out.run_block_rsd_percent.push_back(is_cohesive(s.runs[r]) ? signals[r].block_rsd_percent : std::vector<double>{});
  out.flow_index = flow_index_rows(s, out.groups, extras, rules, fixed, out.notes);
  out.rule_beats_paper_on_all = beats_paper_on_all(out.flow_index, n_filters, "speed rule, fitted without it");
  out.fixed_beats_paper_on_all = beats_paper_on_all(out.flow_index, n_filters, "best fixed band, chosen without it");
  if (groups.empty()) out.notes.push_back("no cohesive run with a truth channel and a speed: nothing to summarise");
  return out;
}

}  // namespace vgdr::dsp
