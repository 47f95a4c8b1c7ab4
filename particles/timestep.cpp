#include "particles/timestep.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace vgdr::particles {
namespace {
void require_positive(const char* field, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    std::ostringstream os;
    os << "critical_timestep: " << field << " = " << v << " is invalid: must be finite and > 0";
    throw std::invalid_argument(os.str());
  }
}
}  // namespace

double contact_duration(double K1_N_m, double K2_N_m, double reduced_mass_kg) {
  require_positive("K1_N_m", K1_N_m);
  require_positive("K2_N_m", K2_N_m);
  require_positive("reduced_mass_kg", reduced_mass_kg);
  return 0.5 * std::numbers::pi * (std::sqrt(reduced_mass_kg / K1_N_m) + std::sqrt(reduced_mass_kg / K2_N_m));
}

double critical_timestep(double K1_N_m, double K2_N_m, double min_mass_kg) {
  require_positive("K1_N_m", K1_N_m);
  require_positive("K2_N_m", K2_N_m);
  require_positive("min_mass_kg", min_mass_kg);
  return std::numbers::pi * std::sqrt(0.5 * min_mass_kg / K2_N_m);
}

}  // namespace vgdr::particles
