#include "particles/contact_laws.h"

#include "particles/field_error.h"

#include <sstream>
#include <stdexcept>
#include <string>

namespace vgdr::particles {
namespace {

using detail::fail;

void require_positive(const char* prefix, const char* field, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) fail(prefix, field, v, "finite and > 0");
}
void require_nonnegative(const char* prefix, const char* field, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) fail(prefix, field, v, "finite and >= 0");
}

}  // namespace

void validate(const Material& m, const char* prefix) {
  require_positive(prefix, "density_kg_m3", m.density_kg_m3);
  require_positive(prefix, "K1_N_m", m.K1_N_m);
  if (!(m.restitution > 0.0 && m.restitution <= 1.0)) fail(prefix, "restitution", m.restitution, "in (0, 1]");
  if (!(m.tangential_stiffness_ratio > 0.0 && m.tangential_stiffness_ratio <= 1.0))
    fail(prefix, "tangential_stiffness_ratio", m.tangential_stiffness_ratio, "in (0, 1]");
  require_nonnegative(prefix, "mu_s_pp", m.mu_s_pp);
  require_nonnegative(prefix, "mu_d_pp", m.mu_d_pp);
  require_nonnegative(prefix, "mu_s_pw", m.mu_s_pw);
  require_nonnegative(prefix, "mu_d_pw", m.mu_d_pw);
  if (m.mu_d_pp > m.mu_s_pp) {
    fail(prefix, "mu_d_pp", m.mu_d_pp, ("<= mu_s_pp (" + std::to_string(m.mu_s_pp) + ")").c_str());
  }
  if (m.mu_d_pw > m.mu_s_pw) {
    fail(prefix, "mu_d_pw", m.mu_d_pw, ("<= mu_s_pw (" + std::to_string(m.mu_s_pw) + ")").c_str());
  }
  require_nonnegative(prefix, "bond_number", m.bond_number);
  require_nonnegative(prefix, "cohesion_range_m", m.cohesion_range_m);
}

double unloading_stiffness(double K1_N_m, double restitution) {
  require_positive("unloading_stiffness", "K1_N_m", K1_N_m);
  if (!(restitution > 0.0 && restitution <= 1.0)) fail("unloading_stiffness", "restitution", restitution, "in (0, 1]");
  return K1_N_m / (restitution * restitution);
}

}  // namespace vgdr::particles
