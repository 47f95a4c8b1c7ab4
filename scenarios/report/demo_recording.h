// A demonstration load-cell recording with known content, generated without any simulation: a
// stick-slip avalanche sawtooth (random intervals and sizes from a seeded engine) seen through a
// second-order load-cell/frame mode, a drum-locked wobble, base vibration, sensor noise and a dead
// load. Used by `vgdr demo-recording`, by the golden-file test of `vgdr analyze`, and as an input
// anyone can analyse before running a simulation.
#pragma once
#include <cstdint>
#include <vector>

namespace vgdr::scenarios {

struct DemoRecordingParams {
  double sample_rate_hz = 2000.0;         // load-cell sampling rate
  double duration_s = 100.0;              // record length
  double speed_rpm = 15.0;                // drum speed (sets the wobble frequency)
  double dead_load_N = 11.0;              // frame + drum + counterweight + mean bed load on the cell
  double bed_weight_N = 19.6;             // weight of the powder bed (RSD reference)
  double avalanche_mean_interval_s = 0.6; // mean time between avalanches (gamma distributed, shape 4)
  double avalanche_mean_drop_N = 0.08;    // mean load drop per avalanche (exponentially distributed)
  double mode_frequency_hz = 20.0;        // frame / load-cell mode
  double mode_damping_ratio = 0.05;       // of that mode
  double wobble_amplitude_N = 0.03;       // drum-locked component
  double wobble_harmonic = 2.0;           // cycles per drum revolution
  double vibration_frequency_hz = 180.0;  // base vibration
  double vibration_amplitude_N = 0.02;
  double noise_sd_N = 0.005;              // white sensor noise
  std::uint64_t seed = 1;
};

struct DemoRecording {
  std::vector<double> time_s;
  std::vector<double> load_N;          // what the load cell reads
  std::vector<double> avalanche_load_N;  // the avalanche sawtooth alone (ground truth, no mode/noise)
};

// Preconditions: positive rates, durations and frequencies (throws std::invalid_argument naming
// the field otherwise); mode_frequency_hz < sample_rate_hz / 4.
DemoRecording make_demo_recording(const DemoRecordingParams& p);

}  // namespace vgdr::scenarios
