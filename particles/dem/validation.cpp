// Validation of DemParams and of the engine set-up (material, particles, domain, time step).
#include "particles/dem.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "particles/dem/engine_internal.h"
#include "particles/timestep.h"

namespace vgdr::particles {

using dem_detail::fail;
using dem_detail::vec_str;

void validate(const DemParams& p, const char* prefix) {
  if (!(p.timestep_s > 0.0) || !std::isfinite(p.timestep_s)) fail(prefix, "timestep_s", p.timestep_s, "finite and > 0");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(p.gravity_m_s2[a])) fail(prefix, "gravity_m_s2", p.gravity_m_s2[a], "finite");
  if (!(p.skin_m > 0.0) || !std::isfinite(p.skin_m)) fail(prefix, "skin_m", p.skin_m, "finite and > 0");
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(p.domain_lo_m[a])) fail(prefix, "domain_lo_m", p.domain_lo_m[a], "finite");
    if (!(p.domain_hi_m[a] > p.domain_lo_m[a]) || !std::isfinite(p.domain_hi_m[a]))
      fail(prefix, "domain_hi_m", p.domain_hi_m[a], "finite and > domain_lo_m in every component");
  }
  if (!(p.timestep_safety_fraction > 0.0 && p.timestep_safety_fraction <= 1.0))
    fail(prefix, "timestep_safety_fraction", p.timestep_safety_fraction, "in (0, 1]");
  if (p.num_threads < 0 || p.num_threads > 256) fail(prefix, "num_threads", p.num_threads, "in [0, 256]");
}

void DemEngine::check_setup() const {
  validate(material_);
  validate(params_);
  const std::size_t n = p_.size();
  for (const auto* a : p_.double_arrays())
    if (a->size() != n) throw std::invalid_argument("particles: SoA arrays have different lengths");
  if (p_.id.size() != n) throw std::invalid_argument("particles: id array has a different length");
  double r_min = std::numeric_limits<double>::infinity(), r_max = 0.0, m_min = r_min;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(p_.radius[i] > 0.0) || !std::isfinite(p_.radius[i])) {
      std::ostringstream os;
      os << "particles.radius of particle " << p_.id[i] << " = " << p_.radius[i] << " is invalid: must be > 0";
      throw std::invalid_argument(os.str());
    }
    if (!(p_.mass[i] > 0.0) || !(p_.inv_inertia[i] >= 0.0) || !std::isfinite(p_.inv_mass[i]) ||
        !std::isfinite(p_.inv_inertia[i])) {
      std::ostringstream os;
      os << "particles.mass of particle " << p_.id[i] << " = " << p_.mass[i] << " is invalid: must be > 0";
      throw std::invalid_argument(os.str());
    }
    const Eigen::Vector3d x = p_.position(i);
    for (int a = 0; a < 3; ++a) {
      const bool periodic_axis = params_.periodic_y && a == 1;
      const bool inside = periodic_axis ? (x[a] >= params_.domain_lo_m[a] && x[a] < params_.domain_hi_m[a])
                                        : (x[a] >= params_.domain_lo_m[a] && x[a] <= params_.domain_hi_m[a]);
      if (!inside) {
        std::ostringstream os;
        os << "particles: particle " << p_.id[i] << " at " << vec_str(x) << " is outside the domain box "
           << vec_str(params_.domain_lo_m) << " .. " << vec_str(params_.domain_hi_m);
        throw std::invalid_argument(os.str());
      }
    }
    r_min = std::min(r_min, p_.radius[i]);
    r_max = std::max(r_max, p_.radius[i]);
    m_min = std::min(m_min, p_.mass[i]);
  }
  if (n > 0 && material_.cohesion_range_m > r_min) {
    fail("material", "cohesion_range_m", material_.cohesion_range_m,
         "<= the smallest particle radius (" + std::to_string(r_min) + " m)");
  }
  if (params_.periodic_y && n > 0) {
    const double cut = 2.0 * r_max + material_.cohesion_range_m + params_.skin_m;
    const double L = params_.domain_hi_m.y() - params_.domain_lo_m.y();
    if (L < 2.0 * cut) {
      fail("dem", "domain_hi_m", params_.domain_hi_m.y(),
           "such that the periodic length along y >= 2 x (2 r_max + cohesion range + skin) = " +
               std::to_string(2.0 * cut) + " m (minimum image)");
    }
  }
  if (n > 0) {
    const double K2 = unloading_stiffness(material_.K1_N_m, material_.restitution);
    const double dt_crit = critical_timestep(material_.K1_N_m, K2, m_min);
    const double dt_max = params_.timestep_safety_fraction * dt_crit;
    if (params_.timestep_s > dt_max && !params_.allow_unsafe_timestep) {
      fail("dem", "timestep_s", params_.timestep_s,
           "<= timestep_safety_fraction x critical_timestep = " + std::to_string(params_.timestep_safety_fraction) +
               " x " + std::to_string(dt_crit) + " s (lightest mass " + std::to_string(m_min) +
               " kg, K2 = " + std::to_string(K2) + " N/m); set allow_unsafe_timestep to override");
    }
  }
}

}  // namespace vgdr::particles
