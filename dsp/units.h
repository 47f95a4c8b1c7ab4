// Physical constants and unit conversions shared by every module (header-only, no dependencies).
#pragma once

namespace vgdr {

// Standard gravity [m/s^2] (CGPM 1901): the default of a scenario's dem.gravity_m_s2 (the one g of
// a simulated run: bed, rig, truth channels and the RSD's bed weight), and the g of kilogram-force
// readings and of `vgdr analyze --bed-mass-kg` for a real recording.
inline constexpr double kStandardGravity_m_s2 = 9.80665;
// One pound-force in newtons (exact by definition: 0.45359237 kg * 9.80665 m/s^2).
inline constexpr double kNewtonsPerPoundForce = 4.4482216152605;

}  // namespace vgdr
