// Analog-to-digital conversion of the load-cell force: [input_min_N, input_max_N] maps linearly
// onto counts [0, 2^bits - 1] (round to nearest); inputs outside are clipped to the end codes and
// reported as clipped (never silently).
#pragma once
#include <cstdint>

#include "rig/params.h"

namespace vgdr::rig {

struct AdcReading {
  std::int32_t counts = 0;
  double load_N = 0.0;   // counts converted back to force (the quantised reading)
  bool clipped = false;  // input outside [input_min_N, input_max_N]
};

AdcReading adc_convert(const AdcParams& adc, double load_N);

// Force per count, N.
double adc_resolution_N(const AdcParams& adc);

}  // namespace vgdr::rig
