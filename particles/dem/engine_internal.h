// Internals of DemEngine shared by its translation units (particles/dem/*.cpp): the error and key
// helpers and the loop runner over the force chunks' rows. Not part of the engine's API.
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
void DemEngine::for_chunk_rows(bool par, F&& f) const {
  const auto rows = [&](int c) {
    const auto cu = static_cast<std::size_t>(c);
    f(std::size_t{chunk_row_begin_[cu]}, std::size_t{chunk_row_begin_[cu + 1]}, c);
  };
  if (!par) {
    for (int c = 0; c < chunks_; ++c) rows(c);
    return;
  }
#pragma omp parallel num_threads(chunks_)
  {
    const int nt = omp_get_num_threads();
    for (int c = omp_get_thread_num(); c < chunks_; c += nt) rows(c);
  }
}

}  // namespace vgdr::particles
