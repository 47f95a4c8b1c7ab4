// Internals of DemEngine shared by its translation units (particles/dem/*.cpp): the error and key
// helpers and the static-split loop runner. Not part of the engine's API.
#pragma once
#include <omp.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "particles/dem.h"
#include "particles/field_error.h"

namespace vgdr::particles {
namespace dem_detail {

using detail::fail;

// "(x, y, z)" with 9 significant digits, for error messages.
inline std::string vec_str(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os.precision(9);
  os << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
  return os.str();
}

// Sort key of a (particle, wall) contact, also used for (lower id, higher id) particle pairs.
inline std::uint64_t wall_key(std::uint32_t particle, std::uint32_t wall) {
  return (std::uint64_t{particle} << 32) | wall;
}

}  // namespace dem_detail

template <class F>
void DemEngine::for_ranges(bool par, std::size_t n, F&& f) const {
  if (!par) {
    f(std::size_t{0}, n, 0);
    return;
  }
#pragma omp parallel num_threads(chunks_)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    f(n * t / nt, n * (t + 1) / nt, static_cast<int>(t));
  }
}

}  // namespace vgdr::particles
