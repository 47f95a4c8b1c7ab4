// Avalanche detection in a band-passed load signal.
//
// Detector (hysteresis peak-trough, "peakdet"): with threshold h = threshold_sd_factor * SD(x)
// (or a fixed h = threshold_absolute in the signal's unit, when that is > 0),
// the signal alternates between two states. Seeking a maximum, it tracks the running maximum M;
// once x drops below M - h an avalanche has started at M. Seeking a minimum, it tracks the running
// minimum m; once x rises above m + h the avalanche is complete: one event from M (onset) to m
// (end), amplitude M - m (> h). A drop still in progress at the end of the record is not counted.
// The hysteresis h makes noise smaller than h unable to split or create events.
#pragma once
#include <cstddef>
#include <span>
#include <vector>

namespace vgdr::dsp {

// Which way an avalanche moves the signal: `drops` (the default: the load falls during an
// avalanche) or `rises` (the detector runs on -x; amplitudes stay positive).
enum class AvalanchePolarity { drops, rises };

struct AvalancheOptions {
  double threshold_sd_factor = 0.5;  // h = factor * SD of the signal; > 0
  double threshold_absolute = 0.0;   // > 0: h = this, in the signal's unit (the SD factor is ignored);
                                     // for a physical criterion, e.g. a 1 deg drop of the bed's angle
  AvalanchePolarity polarity = AvalanchePolarity::drops;
  std::size_t histogram_bins = 20;   // amplitude histogram over [0, max amplitude]; >= 1
};
void validate(const AvalancheOptions& options);

struct AvalancheEvent {
  double onset_time_s = 0.0;  // time of the maximum the drop starts from
  double end_time_s = 0.0;    // time of the minimum it ends at
  double amplitude = 0.0;     // max - min, in the signal's unit (> threshold)
};

struct AvalancheStats {
  double threshold = 0.0;  // h, signal unit
  std::vector<AvalancheEvent> events;
  double mean_amplitude = 0.0;   // 0 when no events
  double sd_amplitude = 0.0;     // population SD
  double mean_interval_s = 0.0;  // mean time between consecutive onsets; 0 with < 2 events
  double sd_interval_s = 0.0;    // population SD of those intervals
  double rate_hz = 0.0;          // events / record duration
  // histogram_bins + 1 edges over [0, max amplitude] ([0, 2h] when there are no events)
  std::vector<double> histogram_edges;
  std::vector<std::size_t> histogram_counts;  // histogram_bins counts (last bin closed)
};

// Runs the detector on x sampled at sample_rate_hz, x[0] at start_time_s. Preconditions:
// sample_rate_hz > 0, x not empty.
AvalancheStats detect_avalanches(std::span<const double> x, double sample_rate_hz, double start_time_s,
                                 const AvalancheOptions& options = {});

}  // namespace vgdr::dsp
