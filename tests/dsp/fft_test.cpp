#include "dsp/fft.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

namespace vgdr::dsp {
namespace {

TEST(Fft, ForwardOfCosineHasTwoLinesOfHeightNOver2) {
  FftPlanCache cache;
  const std::size_t n = 1000;
  auto fft = cache.acquire(n);
  auto x = fft->real();
  for (std::size_t j = 0; j < n; ++j) x[j] = 3.0 * std::cos(2 * std::numbers::pi * 7.0 * j / n);
  fft->forward();
  const auto X = fft->spectrum();
  ASSERT_EQ(X.size(), n / 2 + 1);
  for (std::size_t k = 0; k < X.size(); ++k) {
    const double expected = k == 7 ? 3.0 * n / 2 : 0.0;
    EXPECT_NEAR(X[k].real(), expected, 1e-9 * n) << "bin " << k;
    EXPECT_NEAR(X[k].imag(), 0.0, 1e-9 * n) << "bin " << k;
  }
}

TEST(Fft, InverseIsUnnormalisedSoRoundTripGivesNTimesInput) {
  FftPlanCache cache;
  for (std::size_t n : {2u, 7u, 64u, 1001u}) {
    auto fft = cache.acquire(n);
    std::vector<double> orig(n);
    for (std::size_t j = 0; j < n; ++j) orig[j] = std::sin(0.37 * j) + 0.1 * j;
    std::copy(orig.begin(), orig.end(), fft->real().begin());
    fft->forward();
    fft->inverse();
    for (std::size_t j = 0; j < n; ++j) EXPECT_NEAR(fft->real()[j] / n, orig[j], 1e-12 * (1 + 0.1 * n)) << n;
  }
}

TEST(FftPlanCache, ReusesAnIdleInstanceAndPlansOnlyWhenAllAreBusy) {
  FftPlanCache cache;
  { auto a = cache.acquire(4096); }
  { auto b = cache.acquire(4096); }
  EXPECT_EQ(cache.plans_created(), 1u);
  {
    auto a = cache.acquire(4096);
    auto b = cache.acquire(4096);  // a is busy: a second instance
    EXPECT_NE(&*a, &*b);
    EXPECT_EQ(cache.plans_created(), 2u);
  }
  { auto c = cache.acquire(100); }
  EXPECT_EQ(cache.plans_created(), 3u);
  EXPECT_THROW(cache.acquire(0), std::invalid_argument);
}

TEST(FftPlanCache, ConcurrentLeasesFromManyThreadsGiveCorrectTransforms) {
  FftPlanCache cache;
  const std::size_t n = 2048;
  std::vector<int> ok(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 20; ++rep) {
        auto fft = cache.acquire(n);
        const std::size_t bin = 1 + static_cast<std::size_t>(t) * 10 + rep;
        for (std::size_t j = 0; j < n; ++j) fft->real()[j] = std::cos(2 * std::numbers::pi * bin * j / n);
        fft->forward();
        if (std::abs(fft->spectrum()[bin].real() - n / 2.0) < 1e-8 * n) ++ok[t];
      }
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(ok[t], 20) << "thread " << t;
  EXPECT_LE(cache.plans_created(), 4u);
}

}  // namespace
}  // namespace vgdr::dsp
