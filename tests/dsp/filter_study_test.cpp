#include "dsp/filter_study.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <random>

#include "dsp/statistics.h"
#include "synthetic.h"

namespace vgdr::dsp {
namespace {
using ::testing::HasSubstr;
using test::Tone;

// Test records: 100 s at 500 Hz (0.01 Hz bins, Nyquist 250 Hz above the 180 Hz vibration line).
constexpr double kFs = 500.0;
constexpr std::size_t kN = 50000;

// Multiplies the spectrum of x by response(f) (circular, exact for periodic records).
std::vector<double> shape(std::span<const double> x, const std::function<std::complex<double>(double)>& response,
                          FftPlanCache& cache) {
  auto fft = cache.acquire(x.size());
  std::copy(x.begin(), x.end(), fft->real().begin());
  fft->forward();
  const auto spec = fft->spectrum();
  for (std::size_t k = 0; k < spec.size(); ++k)
    spec[k] *= response(static_cast<double>(k) * kFs / static_cast<double>(x.size()));
  fft->inverse();
  std::vector<double> y(x.size());
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = fft->real()[i] / static_cast<double>(x.size());
  return y;
}

std::vector<double> white(double sd, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, sd);
  std::vector<double> x(kN);
  for (double& v : x) v = g(rng);
  return x;
}

// Gaussian noise with a flat spectrum on [lo_hz, hi_hz] only, scaled to SD `sd` exactly.
std::vector<double> band_noise(double lo_hz, double hi_hz, double sd, std::uint64_t seed, FftPlanCache& cache) {
  auto x = shape(white(1.0, seed), [&](double f) { return (f >= lo_hz && f <= hi_hz) ? 1.0 : 0.0; }, cache);
  const double s = standard_deviation(x);
  for (double& v : x) v *= sd / s;
  return x;
}

// The constructed GDR record. Truth: the bed-weight moment about the pivot [N m], an avalanche-like
// band-limited signal on [truth_lo_hz, truth_hi_hz]. Load [N]: dead weight + the frame's
// mass-spring response H(f) = 1 / (1 - (f/fn)^2 + 2 i zeta f/fn) to (moment / lever arm + broadband
// impact forcing + drum wobble), plus a 180 Hz vibration line and white measurement noise.
struct RecordSpec {
  double truth_lo_hz = 0.3, truth_hi_hz = 3.0;
  double truth_sd_Nm = 0.05;      // -> 0.2 N of load through the 0.25 m lever
  double frame_mode_hz = 20.0;
  double damping_ratio = 0.05;
  double forcing_sd_N = 0.1;      // white impact forcing, rings the frame mode
  double wobble_hz = 0.12;
  double wobble_amplitude_N = 0.02;
  double vibration_amplitude_N = 0.3;
  double noise_sd_N = 0.05;
  std::uint64_t seed = 1;
  bool has_truth = true;
};
constexpr double kLeverArm_m = 0.25;
constexpr double kDeadWeight_N = 30.0;
constexpr double kBedWeight_N = 20.0;

StudyRun make_run(const std::string& material, bool control, const RecordSpec& r, FftPlanCache& cache) {
  StudyRun run;
  run.material = material;
  run.speed_rpm = 15.0;
  run.is_control = control;
  run.sample_rate_hz = kFs;
  run.bed_weight_N = control && !r.has_truth ? 0.0 : kBedWeight_N;
  run.structure.frame_mode_hz = r.frame_mode_hz;
  run.structure.vibration_hz = 180.0;
  run.structure.wobble_hz = r.wobble_hz;
  std::vector<double> moment(kN, 0.0);
  if (r.truth_sd_Nm > 0) moment = band_noise(r.truth_lo_hz, r.truth_hi_hz, r.truth_sd_Nm, r.seed, cache);
  std::vector<double> force = white(r.forcing_sd_N, r.seed + 100);
  for (std::size_t i = 0; i < kN; ++i) {
    const double t = static_cast<double>(i) / kFs;
    force[i] += moment[i] / kLeverArm_m + r.wobble_amplitude_N * std::sin(2 * std::numbers::pi * r.wobble_hz * t + 0.4);
  }
  run.load_N = shape(
      force,
      [&](double f) {
        const double u = f / r.frame_mode_hz;
        return 1.0 / std::complex<double>(1.0 - u * u, 2.0 * r.damping_ratio * u);
      },
      cache);
  const auto noise = white(r.noise_sd_N, r.seed + 200);
  for (std::size_t i = 0; i < kN; ++i) {
    const double t = static_cast<double>(i) / kFs;
    run.load_N[i] += kDeadWeight_N + r.vibration_amplitude_N * std::sin(2 * std::numbers::pi * 180.0 * t) + noise[i];
  }
  if (r.has_truth) {
    run.truth.resize(kN);
    for (std::size_t i = 0; i < kN; ++i) run.truth[i] = 5.0 + moment[i];  // static moment + fluctuation
    run.truth_name = "truth_weight_moment_about_pivot_Nm";
    run.truth_to_load_factor = 1.0 / kLeverArm_m;
  }
  return run;
}

// Two cohesive powders and two controls (empty drum: no truth; free-flowing beads: a weak truth).
std::vector<StudyRun> constructed_runs(double frame_mode_hz, FftPlanCache& cache) {
  RecordSpec cohesive;
  cohesive.frame_mode_hz = frame_mode_hz;
  RecordSpec weaker = cohesive;
  weaker.truth_sd_Nm = 0.025;
  weaker.seed = 2;
  RecordSpec empty = cohesive;
  empty.truth_sd_Nm = 0.0;
  empty.has_truth = false;
  empty.seed = 3;
  RecordSpec beads = cohesive;
  beads.truth_sd_Nm = 0.003;
  beads.truth_lo_hz = 0.05;
  beads.truth_hi_hz = 20.0;
  beads.seed = 4;
  return {make_run("lactose", false, cohesive, cache), make_run("fast_flo", false, weaker, cache),
          make_run("empty_drum", true, empty, cache), make_run("glass_beads", true, beads, cache)};
}

std::size_t filter_index(const StudyResult& s, FilterKind k) {
  return static_cast<std::size_t>(std::find(s.options.filters.begin(), s.options.filters.end(), k) -
                                  s.options.filters.begin());
}

const BandAssessment& paper_assessment(const StudyResult& s, std::size_t run, FilterKind k) {
  for (const auto& a : s.paper_band_assessments)
    if (a.run_index == run && a.filter == k) return a;
  throw std::logic_error("no assessment");
}

// ---- The constructed record ------------------------------------------------------------------

TEST(FilterStudyConstructed, RanksTrueBandFirstAndPaperBandNearTop) {
  FftPlanCache cache;
  const auto runs = constructed_runs(20.0, cache);
  const StudyResult s = run_filter_study(runs, {}, cache);
  ASSERT_EQ(s.runs.size(), 4u);
  for (FilterKind k : {FilterKind::brickwall, FilterKind::butterworth}) {
    SCOPED_TRACE(to_string(k));
    const std::size_t f = filter_index(s, k);
    const BandAggregate& best = s.aggregate_at(f, s.ranking[f].front());
    EXPECT_TRUE(best.eligible);
    EXPECT_EQ(best.rank, 1u);
    // The truth occupies 0.3-3 Hz and the wobble sits at 0.12 Hz: the winner starts between the
    // wobble and the truth (grid edge 0.178 or 0.316 Hz) and ends above 3 Hz but below the frame mode.
    EXPECT_GT(best.band.lo_hz, 0.12);
    EXPECT_LT(best.band.lo_hz, 0.35);
    EXPECT_GT(best.band.hi_hz, 2.6);
    EXPECT_LT(best.band.hi_hz, 12.0);
    EXPECT_GT(best.mean_corr_broadband, 0.98);
    // The paper band is eligible, near the top, and within 0.01 of the best correlation.
    const BandAggregate& paper = s.aggregate_at(f, s.grid.paper_index);
    EXPECT_TRUE(paper.eligible) << paper.ineligible_reason;
    EXPECT_LE(paper.rank, 12u);
    EXPECT_GT(paper.mean_corr_broadband, best.mean_corr_broadband - 0.01);
    EXPECT_LT(paper.max_abs_rsd_error_band, 0.05);
    EXPECT_GT(paper.separation_ratio, 2.0);
    // Bands reaching past the 20 Hz frame mode fail on separation (the empty drum rings there).
    const BandAggregate& wide = s.aggregate_at(f, s.ranking[f].back());
    EXPECT_FALSE(wide.eligible);
    // For every cohesive run the paper band is adequate.
    EXPECT_TRUE(paper_assessment(s, 0, k).adequate) << ::testing::PrintToString(paper_assessment(s, 0, k).reasons);
    EXPECT_TRUE(paper_assessment(s, 1, k).adequate) << ::testing::PrintToString(paper_assessment(s, 1, k).reasons);
  }
  // Frame leakage of the paper band: brick-wall removes the 19-21 Hz window entirely.
  const std::size_t bw = filter_index(s, FilterKind::brickwall);
  EXPECT_EQ(s.metrics_at(0, bw, s.grid.paper_index).frame_leakage_db, -std::numeric_limits<double>::infinity());
  const std::size_t bu = filter_index(s, FilterKind::butterworth);
  EXPECT_LT(s.metrics_at(0, bu, s.grid.paper_index).frame_leakage_db, -60.0);
  // The truth peak lies inside 0.3-3 Hz; the given factor 1/L was used.
  EXPECT_GT(s.runs[0].truth_peak_hz, 0.3);
  EXPECT_LT(s.runs[0].truth_peak_hz, 3.0);
  EXPECT_EQ(s.runs[0].scaling, TruthScalingMethod::given_factor);
  EXPECT_DOUBLE_EQ(s.runs[0].truth_to_load_factor, 4.0);
  // The regression slope agrees with 1/L within 3 % (H(f) is 1 to +2.3 % over 0.3-3 Hz).
  EXPECT_NEAR(s.runs[0].regression_slope, 4.0, 0.12);
  EXPECT_FALSE(s.runs[2].has_truth);
}

TEST(FilterStudyConstructed, FrameModeAt4HzMakesPaperBandInadequate) {
  FftPlanCache cache;
  const auto runs = constructed_runs(4.0, cache);
  const StudyResult s = run_filter_study(runs, {}, cache);
  for (FilterKind k : {FilterKind::brickwall, FilterKind::butterworth}) {
    SCOPED_TRACE(to_string(k));
    const std::size_t f = filter_index(s, k);
    const BandMetrics& m = s.metrics_at(0, f, s.grid.paper_index);
    EXPECT_GT(m.frame_leakage_db, -3.0);  // the mode is inside 0.1-5 Hz
    EXPECT_GT(m.rsd_error_band, 0.10);    // H(3 Hz) = 2.3: the bed signal is amplified
    const BandAssessment& a = paper_assessment(s, 0, k);
    EXPECT_FALSE(a.adequate);
    const std::string all = ::testing::PrintToString(a.reasons);
    EXPECT_THAT(all, HasSubstr("frame mode 4 Hz lies inside the band"));
    EXPECT_THAT(all, HasSubstr("RSD off by +"));
    // The error is the rig's gain on the bed signal (|H| > 1 below the mode), not added ringing.
    EXPECT_GT(m.residual_truth_correlation, 0.5);
    EXPECT_THAT(all, HasSubstr("gain error"));
    EXPECT_FALSE(s.aggregate_at(f, s.grid.paper_index).eligible);
  }
}

TEST(FilterStudyConstructed, AvalancheAbove5HzAndStrongWobbleAreReported) {
  FftPlanCache cache;
  RecordSpec fast;  // avalanches at 6-9 Hz (a fast, free-flowing regime)
  fast.truth_lo_hz = 6.0;
  fast.truth_hi_hz = 9.0;
  RecordSpec wobbly;  // a drum wobble at 0.5 Hz as strong as the bed signal
  wobbly.wobble_hz = 0.5;
  wobbly.wobble_amplitude_N = 0.25;
  wobbly.seed = 9;
  const std::vector<StudyRun> runs{make_run("fast", false, fast, cache), make_run("wobbly", false, wobbly, cache)};
  FilterStudyOptions o;
  o.filters = {FilterKind::brickwall};
  const StudyResult s = run_filter_study(runs, o, cache);
  const BandAssessment& a = paper_assessment(s, 0, FilterKind::brickwall);
  EXPECT_FALSE(a.adequate);
  const std::string fast_reasons = ::testing::PrintToString(a.reasons);
  EXPECT_THAT(fast_reasons, HasSubstr("above the band's high edge 5 Hz"));
  EXPECT_THAT(fast_reasons, HasSubstr("of the bed-signal variance lies in"));
  EXPECT_THAT(fast_reasons, HasSubstr("holds no measurable bed signal"));
  EXPECT_THAT(fast_reasons, ::testing::Not(HasSubstr("RSD off")));  // no ratio of round-off
  EXPECT_GT(s.runs[0].truth_peak_hz, 5.0);
  EXPECT_LT(s.metrics_at(0, 0, s.grid.paper_index).truth_fraction_in_band, 1e-12);
  const BandAssessment& w = paper_assessment(s, 1, FilterKind::brickwall);
  EXPECT_FALSE(w.adequate);
  EXPECT_THAT(::testing::PrintToString(w.reasons), HasSubstr("drum wobble at 0.5 Hz inside the band"));
  // Wobble power A^2/2 = 0.03125 N^2 against var T ~ 0.04 N^2: residual fraction ~0.78 (+-25 %).
  const BandMetrics& m = s.metrics_at(1, 0, s.grid.paper_index);
  EXPECT_NEAR(m.wobble_residual_fraction, 0.03125 / (m.sd_truth_band_N * m.sd_truth_band_N), 0.02);
  EXPECT_DOUBLE_EQ(m.wobble_leakage_db, 0.0);
}

// ---- Hand-computable metrics -------------------------------------------------------------------

StudyRun tone_run(std::vector<Tone> load_tones, std::vector<Tone> truth_tones, double noise_sd = 0.0,
                  bool control = false, std::string material = "tone") {
  StudyRun r;
  r.material = std::move(material);
  r.is_control = control;
  r.sample_rate_hz = kFs;
  r.load_N = test::make_signal(load_tones, 10.0, noise_sd, 77, kN, kFs);
  if (!truth_tones.empty()) {
    r.truth = test::make_signal(truth_tones, 0.0, 0.0, 0, kN, kFs);
    r.truth_to_load_factor = 1.0;
  }
  r.bed_weight_N = 20.0;
  return r;
}

FilterStudyOptions small_grid(std::vector<FilterKind> filters = {FilterKind::brickwall}) {
  FilterStudyOptions o;
  o.filters = std::move(filters);
  o.grid.lo_count = 2;  // low edges 0.01, 0.1 (paper), 1 Hz
  o.grid.hi_count = 2;  // high edges 1, 5 (paper), 50 Hz
  return o;
}

std::size_t band_index(const StudyResult& s, double lo, double hi) {
  for (std::size_t b = 0; b < s.grid.bands.size(); ++b)
    if (s.grid.bands[b].lo_hz == lo && s.grid.bands[b].hi_hz == hi) return b;
  throw std::logic_error("band not in grid");
}

TEST(FilterStudyMetrics, PureToneKeptGivesCorrelationOneAndZeroRsdError) {
  FftPlanCache cache;
  // Load: a 2 Hz bed tone + a 20 Hz frame-mode tone; truth: the 2 Hz tone (factor 1).
  const std::vector<StudyRun> runs{tone_run({{2.0, 1.0}, {20.0, 0.5}}, {{2.0, 1.0}})};
  auto o = small_grid();
  o.frame_half_width_hz = 1.0;
  const StudyResult s = run_filter_study(runs, o, cache);
  ASSERT_EQ(s.grid.bands.size(), 8u);  // (0.01|0.1|1) x (1|5|50) minus 1-1 Hz
  const BandMetrics& in = s.metrics_at(0, 0, band_index(s, 1.0, 5.0));
  EXPECT_NEAR(in.corr_filtered_truth, 1.0, 1e-12);
  EXPECT_NEAR(in.corr_broadband_truth, 1.0, 1e-12);
  EXPECT_NEAR(in.rsd_error_band, 0.0, 1e-10);
  EXPECT_NEAR(in.sd_load_N, 1.0 / std::sqrt(2.0), 1e-10);
  EXPECT_NEAR(in.rsd_load_percent, 100.0 / std::sqrt(2.0) / 20.0, 1e-9);
  EXPECT_NEAR(in.truth_fraction_in_band, 1.0, 1e-10);
  EXPECT_GT(in.snr_db, 150.0);  // residual is round-off only
  EXPECT_EQ(in.frame_leakage_db, -std::numeric_limits<double>::infinity());
  // 1-50 Hz keeps the 20 Hz window whole: leakage exactly 0 dB; the residual is the frame tone,
  // var = 0.125 against var T = 0.5.
  const BandMetrics& wide = s.metrics_at(0, 0, band_index(s, 1.0, 50.0));
  EXPECT_EQ(wide.frame_leakage_db, 0.0);
  EXPECT_NEAR(wide.snr_db, 10 * std::log10(0.5 / 0.125), 1e-9);
  EXPECT_NEAR(wide.frame_residual_fraction, 0.25, 1e-9);
  EXPECT_NEAR(wide.residual_truth_correlation, 0.0, 1e-9);  // 20 Hz residual vs 2 Hz truth
  EXPECT_NEAR(wide.corr_filtered_truth, std::sqrt(0.5 / 0.625), 1e-9);
  EXPECT_NEAR(wide.rsd_error_band, std::sqrt(0.625 / 0.5) - 1.0, 1e-9);
  // A band without the tone: the truth fraction is round-off (0), so the metrics relative to the
  // band-limited truth are NaN rather than ratios of round-off; r(F, e) is ~0.
  const BandMetrics& out = s.metrics_at(0, 0, band_index(s, 0.01, 1.0));
  EXPECT_NEAR(out.truth_fraction_in_band, 0.0, 1e-20);
  EXPECT_TRUE(std::isnan(out.rsd_error_band));
  EXPECT_TRUE(std::isnan(out.corr_filtered_truth));
  EXPECT_TRUE(std::isnan(out.snr_db));
  EXPECT_NEAR(out.rsd_error_broadband, -1.0, 1e-9);
}

TEST(FilterStudyMetrics, TruthFractionAndBroadbandRsdErrorOfTwoTones) {
  FftPlanCache cache;
  // Load = truth = 2 Hz + 10 Hz tones of equal amplitude; 1-5 Hz keeps half of the variance.
  const std::vector<Tone> tones{{2.0, 1.0}, {10.0, 1.0, 0.7}};
  const std::vector<StudyRun> runs{tone_run(tones, tones)};
  const StudyResult s = run_filter_study(runs, small_grid(), cache);
  const BandMetrics& m = s.metrics_at(0, 0, s.grid.paper_index);
  EXPECT_NEAR(m.truth_fraction_in_band, 0.5, 1e-10);
  EXPECT_NEAR(m.rsd_error_band, 0.0, 1e-10);
  EXPECT_NEAR(m.rsd_error_broadband, std::sqrt(0.5) - 1.0, 1e-10);
  EXPECT_NEAR(m.corr_broadband_truth, std::sqrt(0.5), 1e-10);
  EXPECT_NEAR(m.rsd_truth_broadband_percent, 100.0 * 1.0 / 20.0, 1e-9);  // SD of two unit tones = 1
}

TEST(FilterStudyMetrics, SnrForKnownNoiseLevel) {
  FftPlanCache cache;
  // Load = 2 Hz unit tone + white noise sigma = 0.5; truth = the tone. In 1-5 Hz the residual is
  // the noise in 401 bins: var R = sigma^2 * 2 * 401 / N in expectation (+-5 % for 401 bins).
  const double sigma = 0.5;
  const std::vector<StudyRun> runs{tone_run({{2.0, 1.0}}, {{2.0, 1.0}}, sigma)};
  const StudyResult s = run_filter_study(runs, small_grid(), cache);
  const double expected = 10 * std::log10(0.5 / (sigma * sigma * 2.0 * 401.0 / kN));
  EXPECT_NEAR(s.metrics_at(0, 0, band_index(s, 1.0, 5.0)).snr_db, expected, 0.5);
}

TEST(FilterStudyMetrics, ButterworthLeakageEqualsSquaredMagnitudeResponse) {
  FftPlanCache cache;
  // 20 Hz tone through the zero-phase Butterworth 1-5 Hz ... the response |H|^4 (forward-backward).
  const std::vector<StudyRun> runs{tone_run({{2.0, 1.0}, {20.0, 1.0}}, {{2.0, 1.0}})};
  FilterStudyOptions o = small_grid({FilterKind::butterworth});
  o.grid.hi_min_hz = 1.0;
  o.grid.hi_max_hz = 15.0;  // high edges 1, 5, 15 Hz
  const StudyResult s = run_filter_study(runs, o, cache);
  const auto sos = design_butterworth_bandpass(4, 1.0, 15.0, kFs);
  const double h = std::abs(frequency_response(sos, 20.0, kFs));
  EXPECT_NEAR(s.metrics_at(0, 0, band_index(s, 1.0, 15.0)).frame_leakage_db, 40.0 * std::log10(h), 0.3);
}

TEST(FilterStudyMetrics, SeparationRatioOfThreeConstantSdSignals) {
  FftPlanCache cache;
  // In-band tones of amplitude sqrt2 * {2, 3} (cohesive) and sqrt2 * 1 (control): SDs 2, 3, 1.
  const double r2 = std::sqrt(2.0);
  const std::vector<StudyRun> runs{tone_run({{2.0, 2 * r2}}, {{2.0, 2 * r2}}, 0.0, false, "a"),
                                   tone_run({{2.0, 3 * r2}}, {{2.0, 3 * r2}}, 0.0, false, "b"),
                                   tone_run({{2.0, r2}}, {}, 0.0, true, "control")};
  const StudyResult s = run_filter_study(runs, small_grid(), cache);
  EXPECT_NEAR(s.aggregate_at(0, s.grid.paper_index).separation_ratio, 2.0, 1e-9);
  const RunSd sd[] = {{2.0, 1.0}, {3.0, 1.0}}, ctl[] = {{1.0, 1.0}}, zero[] = {{0.0, 1.0}};
  EXPECT_DOUBLE_EQ(separation_ratio(sd, ctl), 2.0);
  EXPECT_TRUE(std::isnan(separation_ratio(sd, {})));
  EXPECT_EQ(separation_ratio(sd, zero), std::numeric_limits<double>::infinity());
}

// The separation is a ratio of RSDs: a control bed twice as heavy with the same SD(F) has half the RSD,
// and an empty drum (no bed) is measured against each cohesive bed's own weight.
TEST(FilterStudyMetrics, SeparationRatioComparesRsdsNotForces) {
  const RunSd cohesive[] = {{3.0, 1.0}, {4.0, 2.0}};  // RSDs 3 and 2 (SD per weight)
  const RunSd heavy_beads[] = {{1.5, 3.0}};           // RSD 0.5; SD(F) alone would give 3 / 1.5 = 2
  EXPECT_DOUBLE_EQ(separation_ratio(cohesive, heavy_beads), 4.0);  // min(3 / 0.5, 2 / 0.5)
  const RunSd empty_drum[] = {{0.5, 0.0}};            // RSD 0.5 against weight 1, 0.25 against 2
  EXPECT_DOUBLE_EQ(separation_ratio(cohesive, empty_drum), 6.0);   // min(3 / 0.5, 2 / 0.25)
  const RunSd both[] = {{1.5, 3.0}, {0.5, 0.0}};
  EXPECT_DOUBLE_EQ(separation_ratio(cohesive, both), 4.0);
  const RunSd flat[] = {{0.0, 1.0}}, zero_control[] = {{0.0, 1.0}};
  EXPECT_TRUE(std::isnan(separation_ratio(flat, zero_control)));
}

TEST(FilterStudyMetrics, RegressionRecoversTheFactorWhenNoneIsGiven) {
  FftPlanCache cache;
  StudyRun r = tone_run({}, {{1.5, 0.02}, {3.0, 0.01}});
  // load = 30 N + (-4 N per N m) * truth + noise
  const auto noise = test::make_signal({}, 30.0, 0.01, 5, kN, kFs);
  for (std::size_t i = 0; i < kN; ++i) r.load_N[i] = noise[i] - 4.0 * r.truth[i];
  r.truth_to_load_factor.reset();
  const StudyResult s = run_filter_study(std::vector<StudyRun>{r}, small_grid(), cache);
  EXPECT_EQ(s.runs[0].scaling, TruthScalingMethod::regression);
  EXPECT_NEAR(s.runs[0].truth_to_load_factor, -4.0, 0.01);
  EXPECT_NEAR(s.metrics_at(0, 0, s.grid.paper_index).corr_filtered_truth, 1.0, 1e-3);
}

TEST(FilterStudyMetrics, ThreadCountDoesNotChangeResults) {
  FftPlanCache cache;
  const std::vector<StudyRun> runs{tone_run({{2.0, 1.0}, {20.0, 0.3}}, {{2.0, 1.0}}, 0.1),
                                   tone_run({{0.5, 1.0}}, {}, 0.1, true, "control")};
  FilterStudyOptions one = small_grid({FilterKind::brickwall, FilterKind::butterworth});
  FilterStudyOptions three = one;
  three.threads = 3;
  const StudyResult a = run_filter_study(runs, one, cache), b = run_filter_study(runs, three, cache);
  ASSERT_EQ(a.metrics.size(), b.metrics.size());
  for (std::size_t i = 0; i < a.metrics.size(); ++i) {
    EXPECT_EQ(a.metrics[i].band.lo_hz, b.metrics[i].band.lo_hz);
    EXPECT_EQ(a.metrics[i].filter, b.metrics[i].filter);
    EXPECT_EQ(a.metrics[i].sd_load_N, b.metrics[i].sd_load_N);
    const double x = a.metrics[i].snr_db, y = b.metrics[i].snr_db;  // NaN for the control
    EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << x << " vs " << y;
  }
  EXPECT_EQ(a.ranking, b.ranking);
}

TEST(FilterStudyMetrics, HelperFunctions) {
  const double x[] = {1, 2, 3, 4}, y[] = {2, 4, 6, 8}, z[] = {4, 3, 2, 1}, c[] = {5, 5, 5, 5};
  EXPECT_DOUBLE_EQ(pearson_correlation(x, y), 1.0);
  EXPECT_DOUBLE_EQ(pearson_correlation(x, z), -1.0);
  EXPECT_TRUE(std::isnan(pearson_correlation(x, c)));
  EXPECT_DOUBLE_EQ(power_ratio_db(10.0, 1.0), 10.0);
  EXPECT_EQ(power_ratio_db(0.0, 1.0), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(power_ratio_db(1.0, 0.0), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(power_ratio_db(0.0, 0.0)));
}

// ---- Grid and validation -----------------------------------------------------------------------

TEST(FilterStudyGrid, DefaultGridContainsPaperBandExactly) {
  const BandGrid g = make_band_grid({});
  EXPECT_EQ(g.lo_edges_hz.size(), 9u);   // 0.1 Hz is already a log-spaced edge of 0.01-1 Hz
  EXPECT_EQ(g.hi_edges_hz.size(), 10u);  // 5 Hz inserted into 1-50 Hz
  EXPECT_EQ(g.bands.size(), 9u * 10u - 1u);  // only lo = hi = 1 Hz is skipped
  EXPECT_EQ(g.bands[g.paper_index].lo_hz, 0.1);
  EXPECT_EQ(g.bands[g.paper_index].hi_hz, 5.0);
  EXPECT_EQ(g.lo_edges_hz.front(), 0.01);
  EXPECT_EQ(g.hi_edges_hz.back(), 50.0);
  for (std::size_t i = 1; i < 9; ++i) EXPECT_NEAR(g.lo_edges_hz[i] / g.lo_edges_hz[i - 1], std::pow(10.0, 0.25), 1e-12);
  for (const Band& b : g.bands) EXPECT_LT(b.lo_hz, b.hi_hz);
}

void expect_invalid(const FilterStudyOptions& o, const std::string& field) {
  try {
    validate(o);
    ADD_FAILURE() << "no exception for " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr(field));
  }
}

TEST(FilterStudyGrid, ValidationNamesTheField) {
  FilterStudyOptions o;
  o.grid.lo_min_hz = 0;
  expect_invalid(o, "grid.lo_min_hz = 0 must be finite and > 0");
  o = {};
  o.grid.hi_max_hz = 0.5;
  expect_invalid(o, "grid.hi_max_hz");
  o = {};
  o.grid.paper_hi_hz = 0.05;
  expect_invalid(o, "grid.paper_hi_hz");
  o = {};
  o.filters.clear();
  expect_invalid(o, "filters");
  o = {};
  o.ranking.max_rsd_error = -1;
  expect_invalid(o, "ranking.max_rsd_error");
  o = {};
  o.adequacy.min_truth_fraction = 2;
  expect_invalid(o, "adequacy.min_truth_fraction");
  o = {};
  o.wobble_half_width_hz = 0;
  expect_invalid(o, "wobble_half_width_hz");

  StudyRun r = tone_run({{2.0, 1.0}}, {{2.0, 1.0}});
  r.structure.frame_mode_hz = -1;
  EXPECT_THAT([&] { validate(r); }, ::testing::ThrowsMessage<std::invalid_argument>(
                                        HasSubstr("run 'tone': structure.frame_mode_hz = -1")));
  r = tone_run({{2.0, 1.0}}, {{2.0, 1.0}});
  r.truth.pop_back();
  EXPECT_THAT([&] { validate(r); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("truth has")));
  // hi_max_hz must stay below Nyquist.
  FftPlanCache cache;
  FilterStudyOptions fast;
  fast.grid.hi_max_hz = 300.0;
  r = tone_run({{2.0, 1.0}}, {{2.0, 1.0}});
  EXPECT_THROW(run_filter_study(std::vector<StudyRun>{r}, fast, cache), std::invalid_argument);
}

TEST(FilterStudyRecording, StudyRunFromRecordingTakesTheTruthChannel) {
  Recording rec;
  rec.sample_rate_hz = kFs;
  rec.load = std::vector<double>(100, 1.0);
  rec.speed_rpm = 10.0;
  rec.extra_channels.push_back({"truth_com_x_m", std::vector<double>(100, 0.0)});
  StudyRunSpec spec;
  spec.material = "lactose";
  spec.truth_channel = "truth_com_x_m";
  spec.bed_weight_N = 20.0;
  const StudyRun run = study_run_from_recording(rec, spec);
  EXPECT_EQ(label(run), "lactose 10 rpm");
  EXPECT_EQ(run.truth.size(), 100u);
  spec.truth_channel = "truth_weight_moment_about_pivot_Nm";
  EXPECT_THAT([&] { study_run_from_recording(rec, spec); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("channels: truth_com_x_m")));
}

}  // namespace
}  // namespace vgdr::dsp
