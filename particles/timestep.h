// Time-step limits for the latching-spring contact (Walton–Braun). SI units.
#pragma once

namespace vgdr::particles {

// Duration of one binary collision of reduced mass m* with the latching spring (no cohesion):
//   t_c = pi/2 sqrt(m*/K1) + pi/2 sqrt(m*/K2)   (quarter period loading + quarter period recovery).
// Preconditions: all arguments > 0.
double contact_duration(double K1_N_m, double K2_N_m, double reduced_mass_kg);

// Critical time step: the half period pi sqrt(m*/K2) of the stiffer (recovery) spring for the lightest
// pair, m* = min_mass/2. It is <= contact_duration, so dt = fraction * critical_timestep resolves
// every contact with at least 1/fraction steps and keeps leap-frog stable (omega dt = pi fraction < 2).
// Throws std::invalid_argument for non-positive arguments.
double critical_timestep(double K1_N_m, double K2_N_m, double min_mass_kg);

}  // namespace vgdr::particles
