// The wall meshes of a hopper vessel (particles/hopper/vessel.h) and their motions: the cone or the
// flat bottom plate, the optional bin, a lid over the top rim and the gate plate under the orifice,
// removed at the start of the discharge; a steady vertical vibration of the vessel.
#pragma once
#include <cstdint>
#include <vector>

#include "particles/hopper/vessel.h"
#include "particles/walls.h"

namespace vgdr::particles::hopper {

struct VesselWalls {
  std::vector<std::uint32_t> vessel;  // the walls moving with the vessel: bottom, bin (if any), lid
  std::uint32_t bottom = 0;           // cone or flat bottom plate
  std::uint32_t lid = 0;              // plate over the top rim (so vibration cannot throw particles out)
  std::uint32_t gate = 0;             // plate under the orifice, closed while the fill settles
  RigidMotion bin_rest;               // the bin's pose at rest (body y -> world z, raised to the cone top)
};

// Adds the vessel's walls to `walls` (an empty set: the bottom gets wall id 0). Meshes with a chord
// error of min(5 x kDefaultMaxChordErrorM, 0.01 d).
VesselWalls add_vessel_walls(WallSet& walls, const HopperGeometry& g);

// Opens the gate: moves it far (1 km) below the domain.
void open_gate(WallSet& walls, const VesselWalls& v);

// Moves the vessel walls by dz_m vertically from rest with vertical velocity vz_m_s.
void displace_vessel(WallSet& walls, const VesselWalls& v, double dz_m, double vz_m_s);

}  // namespace vgdr::particles::hopper
