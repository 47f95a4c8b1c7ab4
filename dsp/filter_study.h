// The filter-choice study: over a grid of pass bands and both filters (the paper's FFT brick-wall
// and the zero-phase Butterworth), how faithfully does the band-passed load-cell signal reproduce
// the bed signal it is meant to measure (a simulation truth channel)? Pure functions, no I/O.
// Method, metric definitions and the ranking rule: docs/filter-study.md.
//
// Notation per run: L = load-cell signal [N]; e = truth-equivalent load [N] = k (truth - mean truth)
// with k from the caller or from a least-squares fit of L on truth; for one band and filter,
// F = filter(L), T = filter(e) (the same filter), residual R = F - T.
#pragma once
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dsp/analysis.h"
#include "dsp/bandpass.h"
#include "dsp/fft.h"
#include "dsp/recording.h"
#include "dsp/spectrum.h"

namespace vgdr::dsp {

// Where the truth-to-load factor k [N per truth unit] came from.
enum class TruthScalingMethod {
  given_factor,  // StudyRun::truth_to_load_factor (e.g. +-1/L for a moment about the pivot, L = lever arm)
  regression,    // least-squares slope of L on truth over the unfiltered record (with intercept)
};
const char* to_string(TruthScalingMethod method);

// Frequencies of the rig's own signals, where leakage through the filter is measured.
struct StructuralFrequencies {
  double frame_mode_hz = 20.0;     // frame (load-cell spring) mode [Hz], > 0
  double vibration_hz = 180.0;     // floor/motor vibration peak [Hz], > 0
  std::optional<double> wobble_hz; // drum-locked wobble [Hz] (harmonic * rpm / 60), > 0 when set
};

// One run: a load-cell record with (optionally) a truth channel of the same length.
struct StudyRun {
  std::string material;                // e.g. "lactose", "empty_drum", "glass_beads"
  std::optional<double> speed_rpm;     // drum speed [rpm], for labels and the per-speed summaries
  std::optional<long long> seed;       // the run's scenario seed, when a study repeats runs over seeds
  bool is_control = false;             // control (empty drum, free-flowing beads) vs cohesive
  double sample_rate_hz = 0.0;         // [Hz], > 0
  std::vector<double> load_N;          // load-cell signal [N], >= 2 samples
  std::vector<double> truth;           // truth channel (any unit), same length as load_N, or empty
  std::string truth_name;              // e.g. "truth_weight_moment_about_pivot_Nm"
  // Equivalent load per unit of truth [N per truth unit], finite and != 0. Absent: regression.
  std::optional<double> truth_to_load_factor;
  double bed_weight_N = 0.0;           // RSD reference [N], >= 0; 0 (empty drum): RSDs are NaN
  StructuralFrequencies structure;
};
// "lactose 15 rpm" (material alone when the speed is unknown), "lactose 15 rpm seed 2" with a seed.
std::string label(const StudyRun& run);
// Throws std::invalid_argument naming the field (sample_rate_hz, load_N, truth, truth_to_load_factor,
// bed_weight_N, structure.frame_mode_hz, structure.vibration_hz, structure.wobble_hz), prefixed by
// the run's label.
void validate(const StudyRun& run);

// Recording -> StudyRun: the load in newtons (to_newtons), the truth from extra channel
// `truth_channel` (empty name: no truth). Throws std::invalid_argument when the channel is absent
// (listing the channels present) or when the record is in counts.
struct StudyRunSpec {
  std::string material;
  std::optional<long long> seed;  // StudyRun::seed
  bool is_control = false;
  std::string truth_channel = "truth_weight_moment_about_pivot_Nm";
  std::optional<double> truth_to_load_factor;  // [N per truth unit]; absent: regression
  double bed_weight_N = 0.0;                   // [N]
  StructuralFrequencies structure;
};
StudyRun study_run_from_recording(const Recording& recording, const StudyRunSpec& spec);

struct Band {
  double lo_hz = 0.0;  // low edge [Hz]
  double hi_hz = 0.0;  // high edge [Hz]
};

// Log-spaced band edges. The paper band is inserted into both edge lists (exact values), so it is
// always one of the bands.
struct BandGridOptions {
  double lo_min_hz = 0.01;    // smallest low edge [Hz], > 0
  double lo_max_hz = 1.0;     // largest low edge [Hz], >= lo_min_hz
  std::size_t lo_count = 9;   // number of log-spaced low edges, >= 1 (1: lo_min_hz only)
  double hi_min_hz = 1.0;     // smallest high edge [Hz], > 0
  double hi_max_hz = 50.0;    // largest high edge [Hz], >= hi_min_hz; < Nyquist of every run
  std::size_t hi_count = 9;   // number of log-spaced high edges, >= 1
  double paper_lo_hz = 0.1;   // reference band [Hz] (Faqih et al. 2006), 0 < paper_lo < paper_hi
  double paper_hi_hz = 5.0;
};

struct BandGrid {
  std::vector<double> lo_edges_hz;  // ascending, paper_lo_hz included
  std::vector<double> hi_edges_hz;  // ascending, paper_hi_hz included
  std::vector<Band> bands;          // every (lo, hi) with lo < hi, lo-major order
  std::size_t paper_index = 0;      // index of the paper band in `bands`
};

// n values from min to max, equal ratios (n = 1: {min}); endpoints exact. Precondition: 0 < min <= max.
std::vector<double> log_spaced(double min, double max, std::size_t n);
// Throws std::invalid_argument naming the field (grid.lo_min_hz, ...).
BandGrid make_band_grid(const BandGridOptions& options);

struct RankingOptions {
  // A band is eligible when |rsd_error_band| <= max_rsd_error on every cohesive run ...
  double max_rsd_error = 0.10;        // dimensionless, > 0
  // ... and its separation ratio is >= this (skipped when the study has no control run).
  double min_separation_ratio = 2.0;  // dimensionless, >= 0
  std::size_t best_count = 5;         // bands listed as "best" in reports, >= 1
};

// Thresholds of assess_band(); each failed one is a reason the band is inadequate for the run.
struct AdequacyOptions {
  double max_rsd_error = 0.10;              // |rsd_error_band|, dimensionless, > 0
  double min_correlation = 0.9;             // corr_filtered_truth, in (-1, 1]
  double min_truth_fraction = 0.5;          // share of the truth variance inside the band, [0, 1]
  double max_leakage_db = -20.0;            // frame-mode and vibration leakage [dB]
  double max_structural_residual = 0.10;    // residual power near a structural peak / var(T), >= 0
};

struct FilterStudyOptions {
  BandGridOptions grid;
  std::vector<FilterKind> filters{FilterKind::brickwall, FilterKind::butterworth};  // not empty
  ButterworthOptions butterworth;
  double frame_half_width_hz = 1.0;      // leakage window +-df around the frame mode [Hz], > 0
  double vibration_half_width_hz = 1.0;  // around the vibration peak [Hz], > 0
  double wobble_half_width_hz = 0.02;    // around the (sharp, drum-locked) wobble line [Hz], > 0
  double peak_segment_s = 20.0;          // Welch segment for the truth's peak frequency [s], > 0
  // Worker threads for the band evaluations (0: std::thread::hardware_concurrency()). Results do
  // not depend on it: every evaluation is independent and stored by index.
  unsigned threads = 1;
  RankingOptions ranking;
  AdequacyOptions adequacy;
};
// Throws std::invalid_argument naming the field (grid.*, filters, butterworth.*, *_half_width_hz,
// peak_segment_s, ranking.*, adequacy.*).
void validate(const FilterStudyOptions& options);

// The metrics of one run, band and filter. NaN where undefined (no truth, zero SD, zero bed weight,
// no structural line set, empty leakage window).
struct BandMetrics {
  Band band;
  FilterKind filter = FilterKind::brickwall;
  double sd_load_N = 0.0;             // SD(F) [N]
  double sd_truth_band_N = 0.0;       // SD(T) [N]
  double sd_truth_broadband_N = 0.0;  // SD(e) [N]
  double corr_filtered_truth = 0.0;   // Pearson(F, T)
  double corr_broadband_truth = 0.0;  // Pearson(F, e)
  double rsd_load_percent = 0.0;            // 100 SD(F) / bed_weight_N
  double rsd_truth_band_percent = 0.0;      // 100 SD(T) / bed_weight_N
  double rsd_truth_broadband_percent = 0.0; // 100 SD(e) / bed_weight_N
  double rsd_error_band = 0.0;        // SD(F) / SD(T) - 1 (= relative RSD error), dimensionless
  double rsd_error_broadband = 0.0;   // SD(F) / SD(e) - 1
  double snr_db = 0.0;                // 10 log10(var T / var R)
  double truth_fraction_in_band = 0.0;  // var T / var e
  // Pearson(R, T): near +-1 the in-band error is a gain error (the rig's dynamic response H(f) != 1
  // scaling the bed signal), near 0 it is added contamination (ringing, wobble, noise).
  double residual_truth_correlation = 0.0;
  // Leakage: power of F / power of L, both summed over the bins within +-half width of the line, dB
  // (brick-wall: from the masked spectrum, exactly -inf when no bin of the window is kept).
  double frame_leakage_db = 0.0;
  double vibration_leakage_db = 0.0;
  double wobble_leakage_db = 0.0;
  // Residual power within +-half width of each line / var T: how much of the in-band error each
  // structural signal explains (dimensionless).
  double frame_residual_fraction = 0.0;
  double vibration_residual_fraction = 0.0;
  double wobble_residual_fraction = 0.0;
};

struct RunInfo {
  std::string label;
  std::string material;
  std::optional<double> speed_rpm;
  std::optional<long long> seed;
  bool is_control = false;
  bool has_truth = false;
  std::string truth_name;
  double sample_rate_hz = 0.0;
  std::size_t n_samples = 0;
  double bed_weight_N = 0.0;
  StructuralFrequencies structure;
  TruthScalingMethod scaling = TruthScalingMethod::regression;
  double truth_to_load_factor = 0.0;    // k used [N per truth unit] (NaN without truth)
  double regression_slope = 0.0;        // least-squares slope of L on truth (diagnostic, always fitted)
  double regression_correlation = 0.0;  // Pearson(L, truth), unfiltered
  double truth_peak_hz = 0.0;           // peak of the Welch PSD of e over (0, grid.hi_max_hz]
  double truth_centroid_hz = 0.0;       // sum f P / sum P over the same range
};

// Per filter and band, over the cohesive runs with truth (non-control).
struct BandAggregate {
  std::size_t band_index = 0;
  Band band;
  FilterKind filter = FilterKind::brickwall;
  std::size_t cohesive_runs = 0;
  double mean_corr_broadband = 0.0;     // the ranking score
  double mean_corr_filtered = 0.0;
  double min_corr_filtered = 0.0;
  double max_abs_rsd_error_band = 0.0;
  double max_abs_rsd_error_broadband = 0.0;
  double min_snr_db = 0.0;
  double mean_truth_fraction = 0.0;
  double max_frame_leakage_db = 0.0;      // over all runs (controls included)
  double max_vibration_leakage_db = 0.0;
  double separation_ratio = 0.0;  // separation_ratio of the cohesive runs from the controls; NaN without controls
  bool eligible = false;
  std::string ineligible_reason;  // empty when eligible
  std::size_t rank = 0;           // 1 = best within this filter; 0 = not ranked (no cohesive run)
};

// Verdict on one band for one run.
struct BandAssessment {
  std::size_t run_index = 0;
  std::size_t band_index = 0;
  FilterKind filter = FilterKind::brickwall;
  bool adequate = true;
  std::vector<std::string> reasons;  // why not, each with its numbers; empty when adequate
};

struct StudyResult {
  FilterStudyOptions options;
  BandGrid grid;
  std::vector<RunInfo> runs;
  // metrics[(run * filters.size() + filter) * bands.size() + band]; use metrics_at().
  std::vector<BandMetrics> metrics;
  std::vector<BandAggregate> aggregates;  // [filter * bands.size() + band]
  // Per filter: band indices in rank order (eligible bands first, each group by decreasing score).
  std::vector<std::vector<std::size_t>> ranking;
  // The paper band assessed for every cohesive run with truth, for every filter.
  std::vector<BandAssessment> paper_band_assessments;

  const BandMetrics& metrics_at(std::size_t run, std::size_t filter, std::size_t band) const;
  const BandAggregate& aggregate_at(std::size_t filter, std::size_t band) const;
  std::size_t paper_rank(std::size_t filter) const;  // rank of the paper band (0: not ranked)
};

// The truth-equivalent load e [N] = factor (truth - mean(truth)) of the notation above; empty for an
// empty truth. factor: StudyRun::truth_to_load_factor or the regression slope (RunInfo).
std::vector<double> truth_equivalent_load(std::span<const double> truth, double factor);

// Pearson correlation of two equally long signals; NaN when either has zero variance.
// Precondition: x.size() == y.size() >= 1.
double pearson_correlation(std::span<const double> x, std::span<const double> y);
// 10 log10(numerator / denominator): +inf for 0 denominator, -inf for 0 numerator, NaN for 0/0.
double power_ratio_db(double numerator, double denominator);


// x [N] through `filter` over `band`: the brick-wall (FFT mask) or the zero-phase Butterworth of
// `butterworth`; the one filtering step of every band evaluation. Preconditions: those of
// brickwall_bandpass / butterworth_bandpass.
std::vector<double> band_pass(std::span<const double> x, double sample_rate_hz, const Band& band, FilterKind filter,
                              const ButterworthOptions& butterworth, FftPlanCache& cache);
// The RSD [%] a GDR reports: 100 sd_N / bed_weight_N; NaN for a bed weight <= 0 (the empty drum alone).
double rsd_percent_of_bed_weight(double sd_N, double bed_weight_N);

// Sum of psd over bins with |f - centre_hz| <= half_width_hz (bin 0 excluded).
double window_power(const Spectrum& spectrum, double centre_hz, double half_width_hz);

// One run's SD of the band-passed load [N] and the bed weight its RSD refers to [N] (0: no bed, the
// empty drum).
struct RunSd {
  double sd_load_N = 0.0;
  double bed_weight_N = 0.0;
};

// How far the cohesive runs stand above the controls in one band, on the scale a GDR reports (the RSD,
// SD(F) / bed weight): min over cohesive runs c and controls k of RSD_c / RSD_k. A control without a bed
// (weight 0: the empty drum) is taken relative to the cohesive run's weight, i.e. its SD(F) against the
// bed the drum would carry. With equal weights this is min SD(F) / max SD(F). NaN when either list is
// empty or a zero SD meets a zero SD, +inf for a zero control SD.
double separation_ratio(std::span<const RunSd> cohesive, std::span<const RunSd> controls);

// The metrics of one prepared run for one band and filter (the building block of run_filter_study).
// e = truth-equivalent load (mean removed), or empty when the run has no truth.
BandMetrics evaluate_band(std::span<const double> load_N, std::span<const double> e, double sample_rate_hz,
                          double bed_weight_N, const StructuralFrequencies& structure, const Band& band,
                          FilterKind filter, const FilterStudyOptions& options, FftPlanCache& cache);

// One run's part of a study: its description and its metrics for every filter and band of `grid`
// (metrics[filter * grid.bands.size() + band]), a pure function of the run, the options and the grid
// (make_band_grid(options.grid)); what a study keeps of a run whose record it may not keep. Throws
// std::invalid_argument from validate(run) or when grid.hi_max_hz is not below the run's Nyquist
// frequency.
struct RunEvaluation {
  RunInfo info;
  std::vector<BandMetrics> metrics;
};
RunEvaluation evaluate_study_run(const StudyRun& run, const FilterStudyOptions& options, const BandGrid& grid,
                                 FftPlanCache& cache);

// `ev` as evaluate_study_run gives it for the same run with bed_weight_N in place of the run's: the RSDs
// are the SDs over the bed weight (rsd_percent_of_bed_weight), nothing else depends on it. For a control
// whose RSD reference is another run's bed (the empty drum: the cohesive runs' weight).
void set_bed_weight(RunEvaluation& ev, double bed_weight_N);

// The study from its runs' evaluations (each made with `options`, in the study's run order): the
// aggregates, the ranking and the paper-band assessments. Throws std::invalid_argument from
// validate(options) or for an evaluation whose metrics do not match the options' filters x bands.
StudyResult assemble_filter_study(const FilterStudyOptions& options, std::vector<RunEvaluation> runs);

// Runs the study: every run x filter x band (evaluate_study_run), the aggregates, the ranking and the
// paper-band assessments (assemble_filter_study). Throws std::invalid_argument from validate() (options or a run) or when
// grid.hi_max_hz is not below a run's Nyquist frequency.
StudyResult run_filter_study(std::span<const StudyRun> runs, const FilterStudyOptions& options,
                             FftPlanCache& cache);

// Is `band_index` adequate for run `run_index` under `filter` (index into options.filters)? Checks,
// each giving a reason when failed: the truth's peak or centroid above the band's high edge; truth
// fraction in band < min_truth_fraction; frame-mode or vibration leakage > max_leakage_db; wobble,
// frame or vibration residual > max_structural_residual of var T; |rsd_error_band| > max_rsd_error;
// corr_filtered_truth < min_correlation. A band holding no measurable truth (var T <= 1e-12 var e)
// says so and skips the checks relative to T. A run without truth is "not assessed" (adequate = false).
BandAssessment assess_band(const StudyResult& study, std::size_t run_index, std::size_t filter,
                           std::size_t band_index, const AdequacyOptions& options);

}  // namespace vgdr::dsp
