// What passes between the DEM bed and the rig each coupling interval, as pure functions:
// the drum pose (rig -> bed) becomes a rigid motion of the drum walls; the wall loads (bed -> rig)
// become the rig's BedLoad about the pivot and the drum axis, scaled from the simulated slice to
// the real drum length. World frame: z up, drum axis along +y; moments are y-components.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "particles/dem.h"
#include "particles/wall_contact.h"
#include "rig/params.h"
#include "rig/types.h"

namespace vgdr::coupling {

// Motion of the drum walls `elapsed_s` after `pose` was taken, extrapolated at constant angular
// rates (first-order hold of the rig's motion over one coupling interval): the drum body turns by
// (theta' + phi') * elapsed about y, the drum centre moves with its velocity.
particles::RigidMotion drum_wall_motion(const rig::DrumPose& pose, double elapsed_s);

// Motion of walls fixed to the frame (e.g. non-rotating end walls): they follow the frame's rotation
// about the pivot but not the drum's spin.
particles::RigidMotion frame_wall_motion(const rig::DrumPose& pose, double elapsed_s);

// The rigid motion that carries a bed settled in its preparation frame (drum axis = world y through
// the origin, drum angle 0: particles::prepare_bed) into the drum pose `pose`: the motion of the drum
// walls at that pose, drum_wall_motion(pose, 0). Moving the particles by it leaves every contact with
// the walls as it was at the end of settling.
inline particles::RigidMotion settled_bed_to_pose(const rig::DrumPose& pose) { return drum_wall_motion(pose, 0.0); }

// y-component of (r x F) for r, F in the world frame: r_z F_x - r_x F_z.
inline double moment_y(const Eigen::Vector3d& r, const Eigen::Vector3d& f) { return r.z() * f.x() - r.x() * f.z(); }

// The rig's bed load from the engine's accumulated wall loads: the mean over `steps` of the wall
// forces and moments about the world origin, multiplied by `axial_scale` (real drum length /
// simulated slice length). `drum_walls` turn with the drum (the mantle, rotating end caps),
// `frame_walls` are fixed to the frame (end caps with end_walls = "fixed"). Every wall's load acts on
// the rig as a whole, so force_N and the moment about the pivot (at `pivot_m`, M_p = M_0 - p x F) sum
// both groups; only the drum walls' load turns the drum on its bearings, so the torque about the drum
// axis (through `drum_centre_m`) sums the drum walls alone: a fixed end wall's friction torque is
// carried by the frame, not by the drum's spin equation. `wall_count` is the number of walls in the
// bed's wall set: the engine sizes `accumulated` only up to the highest wall id that has had a
// contact, so a wall id in [accumulated.size(), wall_count) carries no load. Preconditions: steps > 0,
// axial_scale > 0, no wall id in both groups. Throws std::logic_error (an invariant broken by the
// caller, not a bad input) for steps == 0, a wall id >= wall_count or more accumulators than walls.
rig::BedLoad bed_load_from_wall_loads(const std::vector<particles::WallLoad>& accumulated,
                                      const std::vector<std::uint32_t>& drum_walls,
                                      const std::vector<std::uint32_t>& frame_walls, std::size_t wall_count,
                                      std::uint64_t steps, const Eigen::Vector3d& pivot_m,
                                      const Eigen::Vector3d& drum_centre_m, double axial_scale,
                                      double bed_mass_kg);

// How a simulated bed maps onto a rig: the scale that multiplies its wrench.
struct BedRigMatch {
  double axial_scale = 1.0;     // real drum inner length / simulated length
  double rig_inner_radius_m = 0.0;
  double rig_inner_length_m = 0.0;
};

// Checks that a bed drum (inner radius and length; periodic slice or closed drum) fits the rig's
// drum and returns the scale. Refuses (std::invalid_argument naming the mismatch) a bed whose
// radius differs from the rig drum's inner radius by more than `radius_tolerance` (relative), a
// closed drum whose length differs from the rig drum's inner length by more than that, and a
// periodic slice longer than the rig drum's inner length by more than that (its axial scale would
// be below 1): only a periodic slice may stand for a longer drum.
BedRigMatch match_bed_to_rig(double bed_radius_m, double bed_length_m, bool periodic_slice,
                             const rig::RigParams& rig, double radius_tolerance = 1e-3);

}  // namespace vgdr::coupling
