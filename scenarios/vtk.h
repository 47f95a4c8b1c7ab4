// Legacy-VTK snapshots for ParaView: particles as points (radius, velocity) and walls as triangle
// meshes, world frame, SI units. File series: particles_000000.vtk, walls_000000.vtk, ...
#pragma once
#include <filesystem>

#include "particles/bed.h"

namespace vgdr::scenarios {

// Writes particles_<index>.vtk and walls_<index>.vtk into `folder`.
void write_vtk_snapshot(const std::filesystem::path& folder, int index, const particles::Bed& bed, double time_s);

}  // namespace vgdr::scenarios
