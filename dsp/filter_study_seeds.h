// The filter study repeated over seeds, summarised per material and drum speed: the paper band and the
// best band with their spread over seeds; the drum-locked lines' share of the in-band variance and what
// a notch at them changes; the stationarity of each record (block RSDs); the low edge at the paper's
// high edge; and a band whose high edge follows the drum speed, against the fixed band, on the flow
// index. Pure functions of a StudyResult and the runs it was made from. docs/filter-study.md, section
// "The study over presets, speeds and seeds".
#pragma once
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dsp/filter_study.h"
#include "dsp/statistics.h"

namespace vgdr::dsp {

// A result's spread over seeds: mean and sample SD (n - 1) of the finite values (mean_and_sample_sd;
// n = the finite values used); NaN mean without any, NaN SD with fewer than 2.
using SeedSpread = MeanSampleSd;
SeedSpread seed_spread(std::span<const double> values);

// The drum-locked lines inside `band`: k * line_hz for k = 1, 2, ... with lo <= k line_hz <= hi.
// Precondition: line_hz > 0.
std::vector<double> drum_locked_lines_hz(double line_hz, const Band& band);

// The fraction of the brick-wall bins of `band` (n samples at sample_rate_hz) that lie within
// +-half_width_hz of a line in `lines_hz`: the bins notched_brickwall_bandpass removes. Preconditions
// as brickwall_bins; half_width_hz >= 0.
double notched_bin_fraction(std::size_t n, double sample_rate_hz, const Band& band, std::span<const double> lines_hz,
                            double half_width_hz);

// The paper's brick-wall band-pass (brickwall_bandpass) that also removes the bins within
// +-half_width_hz of each line in `lines_hz` (a notch at the drum-locked lines). Preconditions as
// brickwall_bandpass; half_width_hz >= 0.
std::vector<double> notched_brickwall_bandpass(std::span<const double> x, double sample_rate_hz, const Band& band,
                                               std::span<const double> lines_hz, double half_width_hz,
                                               FftPlanCache& cache);

// What the drum-locked lines do to one run's RSD in `band` (brick-wall). F: the band-passed load,
// F_n: the same with the lines notched, T / T_n: the truth-equivalent load e through the same filters.
struct DrumLineEffect {
  std::size_t lines = 0;                 // lines inside the band
  double share_of_in_band_variance = 0;  // power of F in the lines' windows / var F, [0, 1]
  // The band's bins inside the lines' windows / the band's bins: the share a spectrum without lines
  // (flat across the band) would give; at 5 rpm with 100 s records the windows of the 30 multiples of
  // 1/6 Hz hold about 30 % of the 0.1-5 Hz bins.
  double window_fraction = 0;
  double prominence = 0;                 // share_of_in_band_variance / window_fraction: ~1 without a line
                                         // above the continuum (NaN without a line in the band)
  double rsd_percent = 0;                // 100 SD(F) / bed weight
  double rsd_notched_percent = 0;        // 100 SD(F_n) / bed weight
  double rsd_change = 0;                 // SD(F_n) / SD(F) - 1
  double rsd_error_band = 0;             // SD(F) / SD(T) - 1 (NaN without truth)
  double rsd_error_notched = 0;          // SD(F_n) / SD(T) - 1: the notched RSD against the bed's (NaN without truth)
  double rsd_error_band_notched = 0;     // SD(F_n) / SD(T_n) - 1: both notched (NaN without truth)
};
// `e` empty: no truth (the error fields are NaN). Without a line in the band the notched values equal
// the plain ones, the share and the window fraction are 0. Preconditions: load_N.size() >= 2, e empty or of the same size,
// line_hz > 0, half_width_hz >= 0; bed_weight_N > 0 (else the RSDs are NaN).
DrumLineEffect drum_line_effect(std::span<const double> load_N, std::span<const double> e, double sample_rate_hz,
                                double bed_weight_N, double line_hz, const Band& band, double half_width_hz,
                                FftPlanCache& cache);

// The RSD [%] of the brick-wall band-passed load in consecutive blocks of block_s seconds (a tail
// shorter than a block is left out): a start-up transient or a drift shows as a trend. Empty when the
// record holds fewer than 2 blocks. Preconditions: block_s > 0, bed_weight_N > 0.
std::vector<double> block_rsd_percent(std::span<const double> load_N, double sample_rate_hz, const Band& band,
                                      double block_s, double bed_weight_N, FftPlanCache& cache);

// A band whose high edge follows the drum: [lo_hz, hi_coefficient * f_rev^exponent] with f_rev = rpm / 60
// the revolution frequency in Hz, the high edge clamped to [lo_hz * min_width_ratio, max_hi_hz]. The
// power law holds both plain rules: exponent 1, a high edge proportional to the drum speed
// (hi_coefficient high-edge periods per revolution); exponent 0, one high edge at every speed.
struct SpeedBandRule {
  double lo_hz = 0.1;            // [Hz], > 0
  double hi_coefficient = 0.0;   // the high edge at f_rev = 1 Hz [Hz^(1 - exponent)], > 0
  double exponent = 1.0;         // d ln(high edge) / d ln(drum speed), dimensionless
};
inline constexpr double kRuleMinWidthRatio = 2.0;  // a rule band's high edge is at least this x its low edge
Band rule_band(const SpeedBandRule& rule, double speed_rpm, double max_hi_hz,
               double min_width_ratio = kRuleMinWidthRatio);
// The rule with low edge lo_hz whose high edge fits `best` bands found at `speeds_rpm` (equal sizes,
// >= 1): the least-squares line ln hi = ln hi_coefficient + exponent ln f_rev (linear_fit); with every
// speed the same, exponent 0 and the geometric mean of the high edges. Throws std::invalid_argument for
// no bands, unequal sizes, or a non-positive edge or speed.
SpeedBandRule fit_speed_rule(std::span<const Band> best, std::span<const double> speeds_rpm, double lo_hz);

struct SeedSummaryOptions {
  double block_s = 10.0;                   // block length of block_rsd_percent [s] (1 / paper low edge), > 0
  double line_half_width_hz = 0.02;        // notch and share window around each drum-locked line [Hz], >= 0
  bool leave_one_material_out = true;      // also fit the rule without each material (out-of-sample)
  // High edges of each run's RSD profile (RunSignalExtras), log-spaced from kRuleMinWidthRatio x the
  // paper's low edge to grid.hi_max_hz, >= 2: 160 over 0.2-50 Hz are 3.5 % apart.
  std::size_t rule_profile_points = 160;
};
// Throws std::invalid_argument naming the field (block_s, line_half_width_hz, rule_profile_points).
void validate(const SeedSummaryOptions& options);

// What the summary reads of one cohesive run's signals beyond its band metrics; a pure function of the
// run, so a study keeps it in place of the record (empty for a control or a run without truth). The
// load's RSD in [paper low edge, hi] is kept as a profile over hi, from which the speed rules' bands
// (rule_band: the paper's low edge, a high edge that depends on rules fitted to every run) are read.
struct RunSignalExtras {
  std::optional<DrumLineEffect> lines;       // in the paper band, brick-wall; with a wobble line
  std::vector<double> block_rsd_percent;     // block_rsd_percent in the paper band [%]
  double profile_lo_hz = 0.0;                // the profile's low edge [Hz] (the paper's)
  std::vector<double> profile_hi_hz;         // its high edges [Hz], ascending
  // per filter (options.filters): the RSD [%] at each high edge; NaN where the brick-wall band holds no
  // FFT bin of the record (narrower than its bin spacing)
  std::vector<std::vector<double>> profile_rsd_percent;
};
// Preconditions: `info` is run_filter_study's (evaluate_study_run's) description of `run` with `options`.
RunSignalExtras run_signal_extras(const RunInfo& info, const StudyRun& run, const FilterStudyOptions& options,
                                  const SeedSummaryOptions& o, FftPlanCache& cache);
// The load's RSD [%] of filter `filter` in [x.profile_lo_hz, hi_hz], linear in ln hi between the
// profile's high edges; NaN outside them or for a filter the profile lacks.
double profile_rsd_percent(const RunSignalExtras& x, std::size_t filter, double hi_hz);

// One band's numbers over the seeds of a (material, speed) group.
struct GroupBand {
  std::size_t band_index = 0;
  Band band;
  bool eligible = false;          // |rsd_error_band| <= ranking.max_rsd_error on every seed, separation met
  SeedSpread score;               // r(F, e), the ranking score
  SeedSpread corr_filtered;       // r(F, T)
  SeedSpread rsd_error_band;      // SD(F) / SD(T) - 1
  SeedSpread rsd_error_broadband; // SD(F) / SD(e) - 1
  SeedSpread rsd_load_percent;
  double separation_ratio = 0.0;  // separation_ratio from the controls at the speed; NaN without controls
};

// Per (material, speed, filter): the runs (seeds) of the group and what they say.
struct GroupSummary {
  std::string material;
  double speed_rpm = 0.0;
  std::size_t filter = 0;             // index into options.filters
  std::vector<std::size_t> runs;      // indices into StudyResult::runs, in seed order
  GroupBand paper;
  GroupBand best;                     // the group's best band: eligible first, then by mean score
  std::vector<Band> best_per_seed;    // each seed's best band by the same rule on its run alone
  SeedSpread best_lo_hz, best_hi_hz;  // spread of best_per_seed's edges
  std::size_t paper_adequate_seeds = 0;   // seeds for which assess_band passes the paper band
  std::vector<std::string> paper_reasons; // "<run label>: <reason>" for each failed check
  SeedSpread truth_peak_hz;
  // The drum-locked lines in the paper band (brick-wall; for the Butterworth the same numbers, as the
  // notch is the brick-wall's): share of the in-band variance, the RSD change a notch makes, and the
  // RSD error of the notched load against the band-limited truth, plain and notched alike; the share
  // a spectrum without lines would give (the windows' share of the bins) and the lines' prominence.
  SeedSpread line_share, notch_rsd_change, notch_rsd_error, notch_rsd_error_band;
  SeedSpread line_window_fraction, line_prominence;
  SeedSpread block_rsd_cv;            // SD / mean of each seed's block RSDs (paper band), stationarity
};

// Per filter, speed and low edge (with the paper's high edge): the low edge's effect over all cohesive
// runs at that speed.
struct LowEdgeRow {
  std::size_t filter = 0;
  double speed_rpm = 0.0;
  double lo_hz = 0.0;
  SeedSpread score;
  SeedSpread rsd_error_band;
  SeedSpread wobble_residual_fraction;
};

// One band of the grid for every speed, what a user who wants one filter for all speeds would take:
// among the bands with a finite mean score in every (material, speed) group of a filter, those
// eligible (GroupBand::eligible) in every group first, then the highest mean over the groups of their
// mean score r(F, e); ties by band order.
struct FixedBandChoice {
  std::size_t band_index = 0;
  Band band;
  bool eligible_everywhere = false;  // eligible in every group it was chosen on
  double mean_score = 0.0;           // mean over those groups of their mean r(F, e)
};

// Per filter, material and band choice: the flow index (mean RSD over kFlowIndexSpeeds_rpm) of each
// seed against the flow index of the bed signal itself (the truth-equivalent load's RSD, broadband).
struct FlowIndexRow {
  std::size_t filter = 0;
  std::string material;
  // "paper band", "best band per speed", "speed rule", "speed rule, fitted without it", "best fixed band",
  // "best fixed band, chosen without it"
  std::string choice;
  SpeedBandRule rule;            // for the rule choices
  Band band;                     // for the paper band and the fixed-band choices ({0, 0} otherwise)
  SeedSpread flow_index_percent; // of the band-passed load
  SeedSpread truth_flow_index_percent;
  SeedSpread relative_error;     // flow index / truth flow index - 1
};

struct SeedStudySummary {
  std::vector<GroupSummary> groups;      // material-major, then speed, then filter
  std::vector<SpeedBandRule> rules;      // per filter: fitted on every group's best band
  std::vector<LowEdgeRow> low_edges;
  // Per run of the study (empty for controls): its block RSDs in the paper band (block_rsd_percent).
  std::vector<std::vector<double>> run_block_rsd_percent;
  std::vector<FlowIndexRow> flow_index;  // empty for a material without all four flow-index speeds
  // Per filter: whether the speed rule fitted without each material beats the paper band's flow-index
  // error (|relative_error.mean|) on every material that has a flow index; false without any.
  std::vector<bool> rule_beats_paper_on_all;
  std::vector<FixedBandChoice> fixed_bands;  // per filter: chosen on every material's groups
  // Per filter: the same for the best fixed band chosen without each material.
  std::vector<bool> fixed_beats_paper_on_all;
  std::vector<std::string> notes;        // what could not be computed, and why
};

// Summarises `study` made by run_filter_study(runs, study.options, ...) (same runs, same order).
// Throws std::invalid_argument when the sizes disagree or an option is out of range (naming it).
SeedStudySummary summarize_over_seeds(const StudyResult& study, std::span<const StudyRun> runs,
                                      const SeedSummaryOptions& options, FftPlanCache& cache);
// The same from each run's run_signal_extras (same order as study.runs), without the records: what the
// first overload computes (it calls this one).
SeedStudySummary summarize_over_seeds(const StudyResult& study, std::span<const RunSignalExtras> signals,
                                      const SeedSummaryOptions& options);

}  // namespace vgdr::dsp
