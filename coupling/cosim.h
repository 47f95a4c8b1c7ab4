// The bed <-> rig co-simulation: a conventional serial staggered scheme with one exchange per
// coupling interval (docs/coupling.md).
//   1. rig -> bed: the drum pose at t0 is extrapolated at constant rates over [t0, t0 + dt_c] and
//      sets the drum walls before each DEM step;
//   2. the DEM takes n = dt_c / dt_dem steps, accumulating the wall loads;
//   3. bed -> rig: their mean over the interval, converted to moments about the pivot and the drum
//      axis and scaled from the slice to the real drum, is held (zero-order hold) while CVODE
//      integrates the rig over [t0, t0 + dt_c], producing the load-cell samples.
#pragma once
#include <cstdint>
#include <vector>

#include "particles/bed.h"
#include "rig/rig_model.h"

namespace vgdr::coupling {

struct CouplingParams {
  // Coupling interval dt_c [s]: a whole number of DEM steps, and either a divisor or a whole
  // multiple of the sample interval 1/fs (larger intervals are for the convergence study).
  // Default: the 2000 Hz sample interval (see docs/coupling.md for the convergence study that
  // chose it).
  double interval_s = 5.0e-4;
};
// Throws std::invalid_argument naming coupling.interval_s when it is not a positive whole multiple
// of dem_timestep_s, or neither divides nor is a whole multiple of the sample interval.
void validate(const CouplingParams& params, double dem_timestep_s, double sample_rate_hz);

// The smallest whole number of coupling intervals that is >= t_s, in s (t_s within 1e-9 intervals
// above a multiple counts as that multiple). The coupled run advances in whole intervals, so every
// time it is asked to reach (conditioning end, record end, checkpoint, stop) is snapped up to this grid.
// Preconditions: interval_s > 0, t_s >= 0 and finite.
double ceil_to_coupling_interval_s(double t_s, double interval_s);

// The channels only a simulation knows, one per load-cell sample (at the sample's time: the bed
// state at the start of the coupling interval that contains it). Masses and moments are scaled to
// the real drum length like the wrench the rig receives.
struct TruthSample {
  double time_s = 0.0;
  double com_x_m = 0.0;                  // bed centre of mass relative to the drum centre, world x
  double com_z_m = 0.0;                  // ... world z
  double weight_moment_about_pivot_Nm = 0.0;  // y-moment of the bed's weight about the pivot
  double wall_moment_about_pivot_Nm = 0.0;    // mean wall-load moment given to the rig (this interval)
  double wall_torque_about_drum_axis_Nm = 0.0;  // the drum walls' moment about the drum axis (loads
                                                // the drive; fixed end walls load the frame instead)
  double moment_of_inertia_kg_m2 = 0.0;  // particle assembly about the drum axis (paper Fig. 10)
  double drum_omega_rad_s = 0.0;         // drum speed relative to the frame (rig)
  double kinetic_energy_J = 0.0;         // translational + rotational, scaled
  double wall_layer_omega_rad_s = 0.0;   // mean angular velocity about the drum axis of the particles
                                         // touching the mantle (bed_metrics.h, wall_layer_motion)
  double wall_layer_sliding_fraction = 0.0;  // share of their mantle contacts that slide
  double cohesive_contacts = 0.0;        // pair + wall contacts inside the square well (slice)
  double coordination_number = 0.0;
  double max_overlap_over_diameter = 0.0;
};

class CoSimulation {
 public:
  // `bed` and `rig` are borrowed and must outlive this object. `drum_walls` are the wall ids of the
  // bed that turn with the drum (the shell and, unless fixed, the end caps); `frame_walls` those fixed
  // to the frame (non-rotating end caps); the first drum wall is the mantle (cylindrical shell), whose
  // touching particles give TruthSample::wall_layer_omega_rad_s. The loads on both act on the rig as a
  // whole (moment about the pivot); only the drum walls' torque about the drum axis acts on the drum's
  // spin (bed_load_from_wall_loads). The pivot position comes from the rig; `axial_scale` = real drum
  // length / simulated slice length. Throws std::invalid_argument for a bad coupling interval
  // (validate), axial_scale <= 0, no drum wall, a wall id that is not in the bed's wall set, or one in
  // both groups.
  CoSimulation(particles::Bed& bed, std::vector<std::uint32_t> drum_walls, std::vector<std::uint32_t> frame_walls,
               rig::RigModel& rig, const CouplingParams& params, double axial_scale);

  // Once, before the first interval of a run that starts from a freshly settled bed: the rig starts
  // in its static equilibrium, tilted by its frame angle about the pivot, while the bed was settled
  // with the drum at rest in the preparation frame (drum axis through the origin). This moves the bed
  // rigidly into the rig's current pose (settled_bed_to_pose) and sets the walls to it, so that the
  // first DEM step finds the walls where the bed was settled instead of jumping by the frame angle
  // times the pivot distance. Contacts are kept; gravity is then off the settled direction by the
  // frame angle. Throws std::invalid_argument (DemEngine::move_rigidly) when a particle would leave
  // the DEM domain.
  void place_settled_bed_in_rig_pose();

  // Advances bed and rig to t_end_s (rounded down to whole intervals), appending the rig's samples
  // and one TruthSample per rig sample.
  void advance_to(double t_end_s, std::vector<rig::RigSample>& rig_out, std::vector<TruthSample>& truth_out);

  double time_s() const { return rig_->time_s(); }
  std::uint64_t steps_per_interval() const { return steps_per_interval_; }
  const rig::BedLoad& last_bed_load() const { return last_load_; }
  // After restoring the rig from a checkpoint: the load it holds (RigModel::state().bed).
  void set_last_bed_load(const rig::BedLoad& load) { last_load_ = load; }
  // The truth channels of the current bed state (the drum speed is the rig's current one).
  TruthSample truth_now() const;

 private:
  particles::Bed* bed_;
  std::vector<std::uint32_t> drum_walls_;
  std::vector<std::uint32_t> frame_walls_;
  std::vector<std::uint32_t> load_walls_;  // drum_walls_ + frame_walls_
  rig::RigModel* rig_;
  CouplingParams params_;
  double axial_scale_;
  std::uint64_t steps_per_interval_;
  Eigen::Vector3d pivot_m_;
  rig::BedLoad last_load_;
};

}  // namespace vgdr::coupling
