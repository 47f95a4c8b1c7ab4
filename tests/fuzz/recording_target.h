// What the recording fuzz target does with one input, written once: its libFuzzer entry point
// (tests/fuzz/fuzz_recording.cpp) and the regression test that replays every kept input
// (tests/scenarios/fuzz/fuzz_inputs_test.cpp) call this same function. It returns the reader's refusal
// message for an input it refuses (every refusal must be a std::exception naming the input), or ""
// for an input it accepts; anything else (a crash, a sanitizer report, an abort) is a finding.
#pragma once
#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>

#include "dsp/analysis.h"
#include "dsp/recording.h"

namespace vgdr::fuzz {

// The source name every message must start with.
inline constexpr const char* kRecordingSource = "fuzz.csv";
// Sample rate given to headerless inputs [Hz]: 20 Hz, so 200 rows make the 10 s one period of the
// default 0.1 Hz band edge, and 5 Hz stays below Nyquist.
inline constexpr double kFuzzSampleRate_hz = 20.0;

inline bool all_finite(const dsp::AnalysisResult& r) {
  if (!std::isfinite(r.raw_mean) || !std::isfinite(r.raw_sd) || !std::isfinite(r.mean) ||
      !std::isfinite(r.variance) || !std::isfinite(r.sd) || !std::isfinite(r.rsd_percent) ||
      !std::isfinite(r.rsd_reference_value))
    return false;
  if (r.rsd_se_percent && !std::isfinite(*r.rsd_se_percent)) return false;
  for (double v : r.rsd_block_percent)
    if (!std::isfinite(v)) return false;
  for (double v : r.filtered)
    if (!std::isfinite(v)) return false;
  return true;
}

// The recording reader (dsp::parse_recording) on `text`, twice: with the default options (a time
// column gives the rate) and with kFuzzSampleRate_hz; an accepted record is analysed (0.1-5 Hz).
inline std::string recording_one(std::string_view text) {
  std::string refusal;
  for (int pass = 0; pass < 2; ++pass) {
    dsp::LoadOptions options;
    options.min_duration_s = 0.0;
    if (pass == 1) {
      options.sample_rate_hz = kFuzzSampleRate_hz;
      options.min_duration_s = 10.0;
      options.default_unit = dsp::LoadUnit::kilogram;
    }
    try {
      const dsp::Recording rec = dsp::parse_recording(text, kRecordingSource, options);
      if (pass == 1) {
        dsp::AnalysisOptions a;
        if (rec.unit == dsp::LoadUnit::counts) a.counts_calibration = dsp::CountsCalibration{1e-3, 0.0};
        try {
          if (!all_finite(dsp::analyze(rec, a))) std::abort();  // a NaN or inf result: the finding
        } catch (const std::invalid_argument& e) {
          refusal = e.what();
        }
      }
    } catch (const std::exception& e) {
      refusal = e.what();
    }
  }
  return refusal;
}

}  // namespace vgdr::fuzz
