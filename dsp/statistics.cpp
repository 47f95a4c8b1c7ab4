#include "dsp/format.h"
#include "dsp/statistics.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "dsp/normalize.h"

namespace vgdr::dsp {
namespace {
double sum_of_squared_deviations(std::span<const double> x, double m) {
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return s;
}
}  // namespace

ScaledSum scaled_sum_of_squared_deviations(std::span<const double> x) {
  if (x.empty()) throw std::invalid_argument("variance: empty signal");
  const double m = mean(x);
  const double plain = sum_of_squared_deviations(x, m);
  if (std::isfinite(plain)) return {1.0, plain};
  // The halves keep v - m finite for any finite v and m; the largest |v - m| / 2 scales the sum.
  double half_scale = 0.0;
  for (double v : x) half_scale = std::max(half_scale, std::abs(0.5 * v - 0.5 * m));
  double s = 0.0;
  for (double v : x) {
    const double d = (0.5 * v - 0.5 * m) / half_scale;
    s += d * d;
  }
  return {2.0 * half_scale, s};
}

double variance(std::span<const double> x) {
  const ScaledSum s = scaled_sum_of_squared_deviations(x);
  return s.scale * s.scale * (s.sum / static_cast<double>(x.size()));
}

double standard_deviation(std::span<const double> x) {
  const ScaledSum s = scaled_sum_of_squared_deviations(x);
  return s.scale * std::sqrt(s.sum / static_cast<double>(x.size()));
}

MeanSampleSd mean_and_sample_sd(std::span<const double> x) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  MeanSampleSd m{nan, nan, x.size()};
  if (x.empty()) return m;
  double sum = 0.0;
  for (double v : x) sum += v;
  m.mean = sum / static_cast<double>(x.size());
  if (x.size() < 2) return m;
  double ss = 0.0;
  for (double v : x) ss += (v - m.mean) * (v - m.mean);
  m.sd = std::sqrt(ss / static_cast<double>(x.size() - 1));
  return m;
}

BatchMeansSd batch_means_sd(std::span<const double> x, std::size_t block_samples) {
  if (block_samples == 0) throw std::invalid_argument("batch means: block_samples = 0 must be >= 1");
  const std::size_t blocks = x.size() / block_samples;
  if (blocks < 2)
    throw std::invalid_argument("batch means: " + std::to_string(x.size()) + " samples hold " +
                                std::to_string(blocks) + " block(s) of " + std::to_string(block_samples) +
                                "; need >= 2");
  const std::span<const double> used = x.first(blocks * block_samples);
  const double m = mean(used);
  std::vector<double> v(blocks, 0.0);
  for (std::size_t k = 0; k < blocks; ++k) {
    for (const double xi : used.subspan(k * block_samples, block_samples)) v[k] += (xi - m) * (xi - m);
    v[k] /= static_cast<double>(block_samples);
  }
  const double var = mean(v);
  double ss = 0.0;
  for (const double vk : v) ss += (vk - var) * (vk - var);
  const double se_var = std::sqrt(ss / static_cast<double>(blocks - 1)) / std::sqrt(static_cast<double>(blocks));
  BatchMeansSd out;
  out.blocks = blocks;
  out.sd = std::sqrt(var);
  out.relative_se = var > 0.0 ? se_var / (2.0 * var) : 0.0;
  out.block_sd.reserve(blocks);
  for (const double vk : v) out.block_sd.push_back(std::sqrt(vk));
  return out;
}

std::optional<double> standard_error_of_mean(std::span<const std::optional<double>> ses) {
  if (ses.empty()) return std::nullopt;
  double sum_sq = 0.0;
  for (const auto& se : ses) {
    if (!se || !std::isfinite(*se)) return std::nullopt;
    sum_sq += *se * *se;
  }
  return std::sqrt(sum_sq) / static_cast<double>(ses.size());
}

const char* to_string(RsdReference reference) {
  switch (reference) {
    case RsdReference::bed_weight: return "bed_weight";
    case RsdReference::raw_mean: return "raw_mean";
    case RsdReference::load_cell_full_scale: return "load_cell_full_scale";
    case RsdReference::sd_grams: return "sd_grams";
    case RsdReference::sd_cm3: return "sd_cm3";
  }
  return "?";
}

double rsd_percent(double sd, double reference) {
  if (!std::isfinite(reference) || reference == 0.0)
    throw std::invalid_argument("rsd reference = " + format_number(reference) + " must be finite and != 0");
  return 100.0 * sd / std::abs(reference);
}

FlowIndex flow_index(std::span<const SpeedRsd> measurements) {
  FlowIndex out;
  std::vector<double> missing;
  for (double speed : kFlowIndexSpeeds_rpm) {
    const SpeedRsd* found = nullptr;
    for (const SpeedRsd& m : measurements) {
      if (std::abs(m.speed_rpm - speed) > kFlowIndexSpeedTolerance_rpm) continue;
      if (found != nullptr)
        throw std::invalid_argument("flow index: speed " + format_number(speed) + " rpm given more than once");
      found = &m;
    }
    if (found == nullptr) {
      missing.push_back(speed);
      continue;
    }
    if (!std::isfinite(found->rsd_percent))
      throw std::invalid_argument("flow index: RSD at " + format_number(speed) + " rpm is not finite");
    out.used.push_back(*found);
  }
  if (!missing.empty()) {
    std::string list;
    for (double s : missing) list += (list.empty() ? "" : ", ") + format_number(s);
    throw std::invalid_argument("flow index: missing RSD for " + list +
                                " rpm (needs 5, 10, 15 and 20 rpm)");
  }
  for (const SpeedRsd& m : measurements) {
    const bool used = std::any_of(std::begin(kFlowIndexSpeeds_rpm), std::end(kFlowIndexSpeeds_rpm),
                                  [&](double s) { return std::abs(m.speed_rpm - s) <= kFlowIndexSpeedTolerance_rpm; });
    if (!used) out.ignored_speeds.push_back(m.speed_rpm);
  }
  double sum = 0.0;
  std::vector<std::optional<double>> ses;
  for (const SpeedRsd& m : out.used) {
    sum += m.rsd_percent;
    ses.push_back(m.rsd_se_percent);
  }
  out.value = sum / 4.0;
  out.record_se_percent = standard_error_of_mean(ses);
  return out;
}

LinearFit linear_fit(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size() || x.size() < 2)
    throw std::invalid_argument("linear_fit: needs at least 2 points and equal sizes");
  const double n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sxx > 0.0)) throw std::invalid_argument("linear_fit: the x values are all equal");
  LinearFit f;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  double ss_res = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - (f.slope * x[i] + f.intercept);
    ss_res += r * r;
  }
  f.r_squared = syy > 0.0 ? 1.0 - ss_res / syy : 1.0;
  return f;
}

}  // namespace vgdr::dsp
