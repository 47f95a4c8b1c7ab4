// Particle size distributions for polydisperse beds, sampled from an explicitly seeded RNG.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vgdr::particles {

enum class SizeDistributionKind { monodisperse, uniform, lognormal };

struct SizeDistribution {
  SizeDistributionKind kind = SizeDistributionKind::monodisperse;
  double diameter_m = 2e-3;          // monodisperse: the diameter; lognormal: the median diameter
  double min_diameter_m = 1.5e-3;    // uniform: lower bound; lognormal: truncation (> 0)
  double max_diameter_m = 2.5e-3;    // uniform: upper bound; lognormal: truncation (>= min)
  double geometric_std = 1.2;        // lognormal: geometric standard deviation sigma_g (> 1)
};

// Throws std::invalid_argument naming the field ("size_distribution.min_diameter_m", ...).
void validate(const SizeDistribution& d, const char* prefix = "size_distribution");

// Largest / smallest diameter the distribution can produce [m].
double max_diameter(const SizeDistribution& d);
double min_diameter(const SizeDistribution& d);

// n radii [m] drawn from the distribution with a SplitMix64/xoshiro256** stream seeded by `seed`
// (platform-independent: no std:: distributions). Uniform is uniform in diameter; lognormal has
// ln d ~ N(ln diameter_m, ln geometric_std), truncated to [min, max] by rejection.
std::vector<double> sample_radii(const SizeDistribution& d, std::size_t n, std::uint64_t seed);

// Small portable PRNG (xoshiro256**, seeded by SplitMix64) used across particles/.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  std::uint64_t next_u64();
  double uniform();                      // [0, 1), 53 random bits
  double uniform(double lo, double hi);  // [lo, hi)
  double normal();                       // standard normal, Box–Muller (no caching)
 private:
  std::uint64_t s_[4];
};

}  // namespace vgdr::particles
