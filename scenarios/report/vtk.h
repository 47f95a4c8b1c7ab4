// Legacy-VTK snapshots for ParaView: particles as points (radius, velocity) and walls as triangle
// meshes, world frame, SI units. File series: particles_000000.vtk, walls_000000.vtk, ...
#pragma once
#include <filesystem>

#include "particles/bed.h"

namespace vgdr::scenarios {

// Writes particles_<index>.vtk and walls_<index>.vtk into `folder`.
void write_vtk_snapshot(const std::filesystem::path& folder, int index, const particles::Bed& bed, double time_s);

// Removes from `folder` the snapshot files (particles_<i>.vtk, walls_<i>.vtk) with i >= first_index,
// e.g. those a killed run wrote after its last checkpoint. Other files are left alone.
void remove_vtk_snapshots_from(const std::filesystem::path& folder, int first_index);

}  // namespace vgdr::scenarios
