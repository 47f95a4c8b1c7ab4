// Constructed filter-study runs whose answers are closed-form, shared by the summary's tests
// (tests/dsp/filter_study_seeds_test.cpp) and its report's (tests/scenarios/report/): material "m" at the
// four flow-index speeds, seeds 1 and 2, 60 s at 100 Hz (1/60 Hz bins, every tone on a bin); the bed
// tone (the truth) at bin 3 rpm + 1 with amplitude a (1 + step x seed), the drum-locked wobble (2 per
// revolution, bin 2 rpm) of amplitude b in the load only.
#pragma once
#include <span>
#include <string>
#include <vector>

#include "dsp/filter_study.h"
#include "tests/dsp/synthetic.h"

namespace vgdr::dsp::test {

inline constexpr double kSeedStudyFs_hz = 100.0;
inline constexpr double kSeedStudyDuration_s = 60.0;
inline constexpr double kSeedStudyBedWeight_N = 10.0;

// One constructed run of `material` at `rpm` (wobble line 2 per revolution) labelled `seed`, 60 s at
// 100 Hz: the load cell sees `load_tones` on a 3 N offset, the truth channel `truth_tones` (one N per unit).
inline StudyRun tone_run(const std::string& material, double rpm, long long seed, std::span<const Tone> load_tones,
                         std::span<const Tone> truth_tones) {
  const double fs = kSeedStudyFs_hz;
  const auto n = static_cast<std::size_t>(fs * kSeedStudyDuration_s);
  StudyRun r;
  r.material = material;
  r.speed_rpm = rpm;
  r.seed = seed;
  r.sample_rate_hz = fs;
  r.load_N = make_signal(load_tones, 3.0, 0.0, 1, n, fs);
  r.truth = make_signal(truth_tones, 0.0, 0.0, 1, n, fs);
  r.truth_to_load_factor = 1.0;
  r.bed_weight_N = kSeedStudyBedWeight_N;
  r.structure = {20.0, 45.0, 2 * rpm / 60.0};
  return r;
}

inline std::vector<StudyRun> seed_study_runs(double a, double b, double step = 0.1) {
  const double t = kSeedStudyDuration_s;
  std::vector<StudyRun> runs;
  for (long long seed : {1LL, 2LL}) {
    for (double rpm : {5.0, 10.0, 15.0, 20.0}) {
      const double as = a * (1.0 + step * static_cast<double>(seed));
      const Tone bed[] = {{(3 * rpm + 1) / t, as}};
      const Tone both[] = {{(3 * rpm + 1) / t, as}, {2 * rpm / t, b}};
      runs.push_back(tone_run("m", rpm, seed, both, bed));
    }
  }
  return runs;
}

// A 4 x 4 band grid (the paper band inserted) below the runs' 50 Hz Nyquist frequency.
inline FilterStudyOptions seed_study_grid() {
  FilterStudyOptions o;
  o.grid.lo_min_hz = 0.05;
  o.grid.lo_max_hz = 0.5;
  o.grid.lo_count = 3;
  o.grid.hi_min_hz = 1.0;
  o.grid.hi_max_hz = 20.0;
  o.grid.hi_count = 3;
  return o;
}

}  // namespace vgdr::dsp::test
