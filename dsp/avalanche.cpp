#include "dsp/avalanche.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dsp/statistics.h"

namespace vgdr::dsp {

void validate(const AvalancheOptions& o) {
  if (!std::isfinite(o.threshold_sd_factor) || o.threshold_sd_factor <= 0)
    throw std::invalid_argument("avalanche.threshold_sd_factor = " + std::to_string(o.threshold_sd_factor) +
                                " must be finite and > 0");
  if (!std::isfinite(o.threshold_absolute) || o.threshold_absolute < 0)
    throw std::invalid_argument("avalanche.threshold_absolute = " + std::to_string(o.threshold_absolute) +
                                " must be finite and >= 0");
  if (o.histogram_bins < 1)
    throw std::invalid_argument("avalanche.histogram_bins = 0 must be >= 1");
}

AvalancheStats detect_avalanches(std::span<const double> x, double fs, double t0,
                                 const AvalancheOptions& options) {
  validate(options);
  if (x.empty()) throw std::invalid_argument("detect_avalanches: empty signal");
  if (!(fs > 0)) throw std::invalid_argument("detect_avalanches: sample_rate_hz must be > 0");
  const double sign = options.polarity == AvalanchePolarity::drops ? 1.0 : -1.0;
  AvalancheStats st;
  st.threshold = options.threshold_absolute > 0 ? options.threshold_absolute
                                                : options.threshold_sd_factor * standard_deviation(x);
  const double h = st.threshold;
  auto time = [&](std::size_t i) { return t0 + static_cast<double>(i) / fs; };

  if (h > 0) {
    bool seeking_max = true;
    double extreme = sign * x[0];
    std::size_t extreme_i = 0;
    double max_v = 0.0;
    std::size_t max_i = 0;
    for (std::size_t i = 1; i < x.size(); ++i) {
      const double v = sign * x[i];
      if (seeking_max) {
        if (v > extreme) {
          extreme = v;
          extreme_i = i;
        } else if (v < extreme - h) {
          max_v = extreme;
          max_i = extreme_i;
          seeking_max = false;
          extreme = v;
          extreme_i = i;
        }
      } else {
        if (v < extreme) {
          extreme = v;
          extreme_i = i;
        } else if (v > extreme + h) {
          st.events.push_back({time(max_i), time(extreme_i), max_v - extreme});
          seeking_max = true;
          extreme = v;
          extreme_i = i;
        }
      }
    }
  }

  const std::size_t ne = st.events.size();
  st.rate_hz = static_cast<double>(ne) / (static_cast<double>(x.size()) / fs);
  if (ne > 0) {
    std::vector<double> amp(ne);
    for (std::size_t e = 0; e < ne; ++e) amp[e] = st.events[e].amplitude;
    double m = 0.0;
    for (double a : amp) m += a;
    m /= static_cast<double>(ne);
    double v = 0.0;
    for (double a : amp) v += (a - m) * (a - m);
    st.mean_amplitude = m;
    st.sd_amplitude = std::sqrt(v / static_cast<double>(ne));
  }
  if (ne > 1) {
    std::vector<double> dt(ne - 1);
    for (std::size_t e = 1; e < ne; ++e) dt[e - 1] = st.events[e].onset_time_s - st.events[e - 1].onset_time_s;
    st.mean_interval_s = 0.0;
    for (double d : dt) st.mean_interval_s += d;
    st.mean_interval_s /= static_cast<double>(dt.size());
    double v = 0.0;
    for (double d : dt) v += (d - st.mean_interval_s) * (d - st.mean_interval_s);
    st.sd_interval_s = std::sqrt(v / static_cast<double>(dt.size()));
  }
  const std::size_t nb = options.histogram_bins;
  double top = 0.0;
  for (const auto& e : st.events) top = std::max(top, e.amplitude);
  if (top <= 0) top = h > 0 ? 2 * h : 1.0;  // no events: an empty histogram over [0, 2h]
  st.histogram_edges.resize(nb + 1);
  for (std::size_t b = 0; b <= nb; ++b) st.histogram_edges[b] = top * static_cast<double>(b) / static_cast<double>(nb);
  st.histogram_counts.assign(nb, 0);
  for (const auto& e : st.events) {
    auto b = static_cast<std::size_t>(e.amplitude / top * static_cast<double>(nb));
    st.histogram_counts[std::min(b, nb - 1)]++;
  }
  return st;
}

}  // namespace vgdr::dsp
