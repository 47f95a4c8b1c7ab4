// Bed measures computed from particle positions and velocities (pure functions).
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>

#include "particles/particle_state.h"
#include "particles/wall_contact.h"

namespace vgdr::coupling {

// Bulk cross-section area of the bed [m^2] by pixel counting, as the paper's image analysis does:
// particle centres are projected onto the x-z plane (the drum cross-section) and binned on a square
// grid of `cell_m` (use the mean particle diameter); the area is (occupied cells) * cell_m^2.
// Dilation (the paper's Table 3) = area / area_settled - 1. Preconditions: cell_m > 0, equal spans.
double occupied_area_m2(std::span<const double> x_m, std::span<const double> z_m, double cell_m);

// Depth [m] below the drum axis of the centroid of a circular segment that fills area_fraction of a
// circle of radius_m [m] (the cross-section of a settled bed with a flat, level surface):
// 4 R sin^3(a/2) / (3 (a - sin a)), with the segment's central angle a [rad] from
// (a - sin a) / 2 pi = area_fraction (bisection to 1e-15 rad). Throws std::invalid_argument unless
// radius_m > 0 and 0 < area_fraction < 1.
double circular_segment_centroid_depth_m(double radius_m, double area_fraction);

// Angle of the bed's centre of mass about the drum axis, deg: the angle between the downward
// vertical and the line from the drum centre to the centre of mass, in the x-z plane (0: COM straight
// below the axis; its magnitude grows as the drum carries the bed up). com_* relative to the drum
// centre, m. Returns |atan2(com_x, -com_z)|, so it does not depend on the sense of rotation.
double bed_com_angle_deg(double com_x_m, double com_z_m);

// Ground-truth statistics of a recorded bed (the quantities only a simulation knows).
struct TruthStatisticsOptions {
  double avalanche_drop_deg = 1.0;  // an avalanche = a drop of the bed's COM angle by at least this, deg,
                                    // between a maximum and the next minimum (hysteresis detector of
                                    // dsp/avalanche.h with this fixed threshold); > 0
};
struct TruthStatistics {
  double com_angle_mean_deg = 0.0;              // mean COM angle (rises with the dynamic angle of repose)
  double com_angle_sd_deg = 0.0;                // its population SD
  double moment_of_inertia_mean_kg_m2 = 0.0;    // particle assembly about the drum axis (paper Fig. 10)
  double moment_of_inertia_sd_kg_m2 = 0.0;      // its population SD (the quantity of Fig. 10)
  std::size_t avalanches = 0;                   // COM-angle drops >= avalanche_drop_deg
  double avalanche_mean_drop_deg = 0.0;         // mean size of those drops (0 when none)
  double avalanche_rate_hz = 0.0;               // avalanches / record duration
};
// Preconditions: equal, non-empty spans; sample_rate_hz > 0; options.avalanche_drop_deg > 0.
TruthStatistics truth_statistics(std::span<const double> com_x_m, std::span<const double> com_z_m,
                                 std::span<const double> moment_of_inertia_kg_m2, double sample_rate_hz,
                                 const TruthStatisticsOptions& options = {});

// Mean kinetic energy of the bed over the mean kinetic energy it would have turning rigidly with the
// drum, mean(KE) / mean(0.5 I omega^2) (I about the drum axis, omega the drum's angular velocity;
// J, kg m^2, rad/s per sample). A bed carried by the wall (rolling, cascading or slumping) moves with
// the drum except in its flowing layer, which moves faster, so the ratio is >= 1 (1.7-3.8 in the
// default drum). Below 1 part of the bed lags the wall: the bed slips on the drum wall, and the
// load-cell signal then shows that slip (a rocking of the bed at its pendulum frequency) rather than
// avalanches. The converse does not hold: a bed that slips and rocks with a large amplitude can have
// a ratio above 1. Preconditions: equal, non-empty spans; returns NaN when the drum does not turn.
double kinetic_energy_over_solid_body(std::span<const double> kinetic_energy_J,
                                      std::span<const double> moment_of_inertia_kg_m2,
                                      std::span<const double> drum_omega_rad_s);

// The wall layer: the particles that touch one wall (a particle with several contacts on that wall
// counts once). Its mean angular velocity about the drum axis is the direct measure of wall slip: a bed
// carried by the drum wall moves with it there, so the layer turns at the drum's speed; a bed sliding
// on the wall (turning about the axis no faster than it rocks) has a layer that, on average over a
// record, hardly turns at all.
struct WallLayerMotion {
  double mean_angular_velocity_rad_s = 0.0;  // mean over the layer of (r x v)_y / |r|^2, r and v the
                                             // particle centre's position and velocity relative to the
                                             // axis point, projected on the x-z plane; 0 when none touch
  std::size_t particles = 0;                 // particles in the layer
  double sliding_fraction = 0.0;             // share of its contacts at the friction limit; 0 when none
};
// `touches` as the DEM engine reports them (DemEngine::wall_touches()); the axis runs along +y through
// axis_point_m, which moves at axis_velocity_m_s (the drum centre moves with the frame), m, m/s.
// Preconditions: every touch's particle index < p.size(). Particles on the axis are skipped.
WallLayerMotion wall_layer_motion(const particles::ParticleState& p, std::span<const particles::WallTouch> touches,
                                  std::uint32_t wall, const Eigen::Vector3d& axis_point_m,
                                  const Eigen::Vector3d& axis_velocity_m_s);

// The wall layer's mean angular velocity over the drum's, mean(layer) / mean(drum), rad/s per sample:
// about 1 when the wall carries the bed, about 0 when the bed slides on it (docs/validation.md, "Wall
// slip"). Preconditions: equal, non-empty spans; returns NaN when the drum does not turn on average.
double wall_layer_speed_over_drum(std::span<const double> wall_layer_omega_rad_s,
                                  std::span<const double> drum_omega_rad_s);

}  // namespace vgdr::coupling
