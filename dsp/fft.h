// Real-to-complex / complex-to-real FFTs of one length, with FFTW plans created once and reused.
//
// FFTW's planner (fftw_plan_*, fftw_destroy_plan) is process-global and not thread-safe; executing
// an existing plan is. FftPlanCache therefore creates and destroys every plan while holding a mutex
// that the cache object owns, and hands each caller an exclusive Fft instance (a Lease) so that two
// threads never share the buffers of one instance. Share ONE cache between the threads of a process;
// code outside vgdr that calls FFTW's planner concurrently can still race with it (FFTW's own global
// planner is a fact of life we cannot guard).
#pragma once
#include <complex>
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <vector>

namespace vgdr::dsp {

// How hard FFTW searches for a fast plan. `estimate` plans instantly; `measure` times candidate
// algorithms (for n = 200000 this costs a few hundred ms once per length and process).
enum class FftPlanning { estimate, measure };

// One length-n real FFT: real buffer of n doubles, spectrum buffer of n/2+1 complex bins, both
// fftw_malloc'ed (SIMD aligned). forward(): real -> spectrum, X_k = sum_j x_j exp(-2 pi i j k / n).
// inverse(): spectrum -> real, UNNORMALISED (the result is n times the original signal); it
// destroys the contents of the spectrum buffer. Not thread-safe: use one instance per thread.
class Fft {
 public:
  Fft(const Fft&) = delete;
  Fft& operator=(const Fft&) = delete;
  ~Fft();

  std::size_t size() const { return n_; }
  std::size_t spectrum_size() const { return n_ / 2 + 1; }
  std::span<double> real() { return {real_, n_}; }
  std::span<std::complex<double>> spectrum() { return {spectrum_, n_ / 2 + 1}; }
  void forward();
  void inverse();

 private:
  friend class FftPlanCache;
  Fft(std::size_t n, FftPlanning planning);  // precondition: caller holds the planner mutex

  std::size_t n_;
  double* real_ = nullptr;
  std::complex<double>* spectrum_ = nullptr;  // layout-compatible with fftw_complex
  void* plan_forward_ = nullptr;              // fftw_plan
  void* plan_inverse_ = nullptr;
};

// A pool of Fft instances keyed by length. acquire(n) returns an idle instance of length n, or
// plans a new one; the Lease gives it back to the pool when destroyed. Thread-safe. The cache must
// outlive every Lease it handed out.
class FftPlanCache {
 public:
  class Lease {
   public:
    Lease(Lease&& other) noexcept;
    Lease& operator=(Lease&&) = delete;
    Lease(const Lease&) = delete;
    ~Lease();
    Fft& operator*() const { return *fft_; }
    Fft* operator->() const { return fft_.get(); }

   private:
    friend class FftPlanCache;
    Lease(FftPlanCache* cache, std::unique_ptr<Fft> fft) : cache_(cache), fft_(std::move(fft)) {}
    FftPlanCache* cache_;
    std::unique_ptr<Fft> fft_;
  };

  explicit FftPlanCache(FftPlanning planning = FftPlanning::estimate) : planning_(planning) {}
  FftPlanCache(const FftPlanCache&) = delete;
  FftPlanCache& operator=(const FftPlanCache&) = delete;
  ~FftPlanCache();

  // Precondition: n >= 1 (throws std::invalid_argument otherwise).
  Lease acquire(std::size_t n);
  // Number of Fft instances planned so far (for tests of plan reuse).
  std::size_t plans_created() const;
  FftPlanning planning() const { return planning_; }

 private:
  void give_back(std::unique_ptr<Fft> fft);

  FftPlanning planning_;
  mutable std::mutex mutex_;  // guards idle_, plans_created_ and every FFTW planner call
  std::map<std::size_t, std::vector<std::unique_ptr<Fft>>> idle_;
  std::size_t plans_created_ = 0;
};

}  // namespace vgdr::dsp
