#include "rig/adc.h"

#include <cmath>

namespace vgdr::rig {

double adc_resolution_N(const AdcParams& adc) {
  const double max_code = std::ldexp(1.0, adc.bits) - 1.0;
  return (adc.input_max_N - adc.input_min_N) / max_code;
}

AdcReading adc_convert(const AdcParams& adc, double load_N) {
  const double max_code = std::ldexp(1.0, adc.bits) - 1.0;
  const double lsb = adc_resolution_N(adc);
  AdcReading r;
  double code = std::nearbyint((load_N - adc.input_min_N) / lsb);
  if (!(load_N >= adc.input_min_N && load_N <= adc.input_max_N)) {
    r.clipped = true;
    code = load_N > adc.input_max_N ? max_code : 0.0;  // NaN reads as the low end code, clipped
  }
  if (code > max_code) code = max_code;
  if (code < 0.0) code = 0.0;
  r.counts = static_cast<std::int32_t>(code);
  r.load_N = adc.input_min_N + code * lsb;
  return r;
}

}  // namespace vgdr::rig
