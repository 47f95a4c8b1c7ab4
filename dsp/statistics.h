// Summary statistics of a (filtered) signal, the relative standard deviation and the flow index.
#pragma once
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace vgdr::dsp {

// sum (x - mean)^2 = scale^2 * sum, for finite samples without overflow: scale = 1 when the plain sum
// is finite (then sum is exactly the plain sum), else scale = max |x - mean| and sum = sum of
// ((x - mean) / scale)^2. Precondition: x not empty (throws std::invalid_argument).
struct ScaledSum {
  double scale = 1.0;
  double sum = 0.0;
};
ScaledSum scaled_sum_of_squared_deviations(std::span<const double> x);

// Population variance (1/N normalisation, as in Parseval's theorem): sum (x - mean)^2 / N, and its
// square root, from scaled_sum_of_squared_deviations: the SD of finite samples is finite; the
// variance is inf only when the true variance exceeds the largest double. Precondition: x not empty.
double variance(std::span<const double> x);
double standard_deviation(std::span<const double> x);

// Mean and sample standard deviation (n - 1 normalisation) of a few values, e.g. a result over seeds:
// sum / n, and sqrt(sum (x - mean)^2 / (n - 1)) in the order of the values. Empty: mean NaN; fewer than
// 2 values: sd NaN (not measured).
struct MeanSampleSd {
  double mean = 0.0;
  double sd = 0.0;
  std::size_t n = 0;
};
MeanSampleSd mean_and_sample_sd(std::span<const double> x);

// Sampling uncertainty of a record's standard deviation by batch means. The record is cut into
// blocks = floor(N / block_samples) consecutive blocks (a tail shorter than a block is left out);
// v_k is block k's mean square deviation from the mean of all the blocks' samples, so mean(v_k) is
// their population variance. SE(variance) = SD(v_k) / sqrt(blocks), with SD(v_k) normalised by
// blocks - 1, and the SD's relative standard error is SE(variance) / (2 variance) (first-order error
// propagation). Valid when a block is much longer than the signal's correlation time; the estimate
// itself has blocks - 1 degrees of freedom, so it is rough with few blocks. Preconditions:
// block_samples >= 1 and at least 2 blocks (throws std::invalid_argument); a zero variance gives
// relative_se = 0.
struct BatchMeansSd {
  std::size_t blocks = 0;
  double sd = 0.0;           // population SD of the samples used, in the signal's unit
  double relative_se = 0.0;  // standard error of sd, divided by sd
  std::vector<double> block_sd;  // sqrt(v_k) per block, in record order (signal unit): a start-up
                                 // transient or drift shows as a trend here
};
BatchMeansSd batch_means_sd(std::span<const double> x, std::size_t block_samples);

// Standard error of the mean of n independent estimates whose standard errors are se_i:
// sqrt(sum se_i^2) / n. Absent when `ses` is empty or any se_i is absent or not finite.
std::optional<double> standard_error_of_mean(std::span<const std::optional<double>> ses);

// Least-squares straight line y = slope x + intercept and its coefficient of determination
// R^2 = 1 - SS_res / SS_tot (1 for collinear points; 0 when y is constant and the fit is exact is
// reported as 1). Preconditions: equal sizes, at least 2 points, x not all equal (throws
// std::invalid_argument).
struct LinearFit {
  double slope = 0.0;
  double intercept = 0.0;
  double r_squared = 0.0;
};
LinearFit linear_fit(std::span<const double> x, std::span<const double> y);

// What the RSD is relative to (the paper never says; docs/filter-study.md, "The paper's R.S.D.
// normalisation", compares them on the virtual paper rig).
enum class RsdReference {
  bed_weight,            // the caller-supplied mean weight of the powder bed (vgdr's definition, default)
  raw_mean,              // the mean of the raw load signal, as the rig reads it (incl. drum, frame and
                         // counterweight share): the fallback without a bed weight, or asked for
  load_cell_full_scale,  // the load cell's rated capacity (the rig's load_cell.range_N; 5 lb in the paper)
  sd_grams,              // no normalisation: 100 gram-force, so the "RSD" is the band SD in grams of weight
  sd_cm3,                // no normalisation of the volume signal: 100 cm^3, so the "RSD" is the band SD of
                         // the density-normalised ("volume") signal in cm^3 (needs a density)
};
const char* to_string(RsdReference reference);

// RSD [%] = 100 * sd / reference. Precondition: reference != 0 and finite (throws
// std::invalid_argument naming `rsd reference`).
double rsd_percent(double sd, double reference);

// One measurement for the flow index.
struct SpeedRsd {
  double speed_rpm = 0.0;
  double rsd_percent = 0.0;
  std::optional<double> rsd_se_percent = std::nullopt;  // its record-length standard error, when known
};

struct FlowIndex {
  double value = 0.0;                  // mean RSD [%] over 5, 10, 15, 20 rpm
  // Record-length standard error of value: sqrt(sum of the four SE^2) / 4 (independent records);
  // absent unless all four used measurements carry rsd_se_percent. Not the spread between beds.
  std::optional<double> record_se_percent;
  std::vector<SpeedRsd> used;          // the four measurements used, in speed order
  std::vector<double> ignored_speeds;  // other speeds present in the input [rpm]
};

// Speeds [rpm] the flow index averages over (Faqih et al. 2006: "the low (5-20) rpm range").
inline constexpr double kFlowIndexSpeeds_rpm[4] = {5.0, 10.0, 15.0, 20.0};
// Speeds match when they differ by at most this [rpm].
inline constexpr double kFlowIndexSpeedTolerance_rpm = 0.05;

// Flow index = mean RSD of the 5, 10, 15 and 20 rpm records. Throws std::invalid_argument listing
// the missing speeds ("flow index: missing RSD for 10, 20 rpm ..."), or naming a speed given twice
// or a non-finite RSD.
FlowIndex flow_index(std::span<const SpeedRsd> measurements);

}  // namespace vgdr::dsp
