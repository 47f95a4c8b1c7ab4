#include "dsp/fft.h"

#include <fftw3.h>

#include <limits>
#include <new>
#include <stdexcept>
#include <string>

namespace vgdr::dsp {

Fft::Fft(std::size_t n, FftPlanning planning) : n_(n) {
  real_ = static_cast<double*>(fftw_malloc(sizeof(double) * n));
  spectrum_ = static_cast<std::complex<double>*>(fftw_malloc(sizeof(fftw_complex) * (n / 2 + 1)));
  if (real_ == nullptr || spectrum_ == nullptr) {
    fftw_free(real_);
    fftw_free(spectrum_);
    throw std::bad_alloc();
  }
  const unsigned flags = planning == FftPlanning::measure ? FFTW_MEASURE : FFTW_ESTIMATE;
  auto* out = reinterpret_cast<fftw_complex*>(spectrum_);
  const int len = static_cast<int>(n);
  // FFTW_MEASURE overwrites the arrays while planning; they hold nothing yet.
  plan_forward_ = fftw_plan_dft_r2c_1d(len, real_, out, flags);
  plan_inverse_ = fftw_plan_dft_c2r_1d(len, out, real_, flags);
  if (plan_forward_ == nullptr || plan_inverse_ == nullptr) {
    if (plan_forward_ != nullptr) fftw_destroy_plan(static_cast<fftw_plan>(plan_forward_));
    if (plan_inverse_ != nullptr) fftw_destroy_plan(static_cast<fftw_plan>(plan_inverse_));
    fftw_free(real_);
    fftw_free(spectrum_);
    throw std::runtime_error("FFTW could not create a plan for length " + std::to_string(n));
  }
}

Fft::~Fft() {
  fftw_destroy_plan(static_cast<fftw_plan>(plan_forward_));
  fftw_destroy_plan(static_cast<fftw_plan>(plan_inverse_));
  fftw_free(real_);
  fftw_free(spectrum_);
}

void Fft::forward() { fftw_execute(static_cast<fftw_plan>(plan_forward_)); }
void Fft::inverse() { fftw_execute(static_cast<fftw_plan>(plan_inverse_)); }

FftPlanCache::Lease::Lease(Lease&& other) noexcept
    : cache_(other.cache_), fft_(std::move(other.fft_)) {
  other.cache_ = nullptr;
}

FftPlanCache::Lease::~Lease() {
  if (cache_ != nullptr && fft_ != nullptr) cache_->give_back(std::move(fft_));
}

FftPlanCache::~FftPlanCache() {
  // Plans are destroyed under the planner mutex, like they were created.
  std::lock_guard lock(mutex_);
  idle_.clear();
}

FftPlanCache::Lease FftPlanCache::acquire(std::size_t n) {
  if (n == 0) throw std::invalid_argument("FftPlanCache::acquire: length must be >= 1, got 0");
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::invalid_argument("FftPlanCache::acquire: length " + std::to_string(n) +
                                " exceeds FFTW's int range");
  std::lock_guard lock(mutex_);
  auto it = idle_.find(n);
  if (it != idle_.end() && !it->second.empty()) {
    std::unique_ptr<Fft> fft = std::move(it->second.back());
    it->second.pop_back();
    return Lease(this, std::move(fft));
  }
  std::unique_ptr<Fft> fft(new Fft(n, planning_));
  ++plans_created_;
  return Lease(this, std::move(fft));
}

std::size_t FftPlanCache::plans_created() const {
  std::lock_guard lock(mutex_);
  return plans_created_;
}

void FftPlanCache::give_back(std::unique_ptr<Fft> fft) {
  std::lock_guard lock(mutex_);
  const std::size_t n = fft->size();
  try {
    idle_[n].push_back(std::move(fft));
  } catch (...) {
    fft.reset();  // out of memory for the pool: drop the instance (still under the planner mutex)
  }
}

}  // namespace vgdr::dsp
