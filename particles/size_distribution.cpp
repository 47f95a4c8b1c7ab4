#include "particles/size_distribution.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace vgdr::particles {
namespace {
[[noreturn]] void fail(const char* prefix, const char* field, double v, const char* allowed) {
  std::ostringstream os;
  os.precision(17);
  os << prefix << '.' << field << " = " << v << " is invalid: must be " << allowed;
  throw std::invalid_argument(os.str());
}
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

Rng::Rng(std::uint64_t seed) {
  for (auto& s : s_) s = splitmix64(seed);
}
std::uint64_t Rng::next_u64() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0]; s_[3] ^= s_[1]; s_[1] ^= s_[2]; s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}
double Rng::uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
double Rng::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
double Rng::normal() {
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

void validate(const SizeDistribution& d, const char* prefix) {
  switch (d.kind) {
    case SizeDistributionKind::monodisperse:
      if (!(d.diameter_m > 0.0) || !std::isfinite(d.diameter_m)) fail(prefix, "diameter_m", d.diameter_m, "finite and > 0");
      break;
    case SizeDistributionKind::lognormal:
      if (!(d.diameter_m > 0.0) || !std::isfinite(d.diameter_m)) fail(prefix, "diameter_m", d.diameter_m, "finite and > 0");
      if (!(d.geometric_std > 1.0) || !std::isfinite(d.geometric_std)) fail(prefix, "geometric_std", d.geometric_std, "finite and > 1");
      [[fallthrough]];
    case SizeDistributionKind::uniform:
      if (!(d.min_diameter_m > 0.0) || !std::isfinite(d.min_diameter_m)) fail(prefix, "min_diameter_m", d.min_diameter_m, "finite and > 0");
      if (!(d.max_diameter_m >= d.min_diameter_m) || !std::isfinite(d.max_diameter_m))
        fail(prefix, "max_diameter_m", d.max_diameter_m, ">= min_diameter_m and finite");
      if (d.kind == SizeDistributionKind::lognormal && (d.diameter_m < d.min_diameter_m || d.diameter_m > d.max_diameter_m))
        fail(prefix, "diameter_m", d.diameter_m, "within [min_diameter_m, max_diameter_m] (the median must lie inside the truncation)");
      break;
  }
}

double max_diameter(const SizeDistribution& d) {
  return d.kind == SizeDistributionKind::monodisperse ? d.diameter_m : d.max_diameter_m;
}
double min_diameter(const SizeDistribution& d) {
  return d.kind == SizeDistributionKind::monodisperse ? d.diameter_m : d.min_diameter_m;
}

std::vector<double> sample_radii(const SizeDistribution& d, std::size_t n, std::uint64_t seed) {
  validate(d);
  std::vector<double> r(n);
  Rng rng(seed);
  const double mu = std::log(d.diameter_m);
  const double sigma = d.kind == SizeDistributionKind::lognormal ? std::log(d.geometric_std) : 0.0;
  for (auto& ri : r) {
    switch (d.kind) {
      case SizeDistributionKind::monodisperse: ri = 0.5 * d.diameter_m; break;
      case SizeDistributionKind::uniform: ri = 0.5 * rng.uniform(d.min_diameter_m, d.max_diameter_m); break;
      case SizeDistributionKind::lognormal: {
        double dia = 0.0;
        do {
          dia = std::exp(mu + sigma * rng.normal());
        } while (dia < d.min_diameter_m || dia > d.max_diameter_m);
        ri = 0.5 * dia;
        break;
      }
    }
  }
  return r;
}

}  // namespace vgdr::particles
