#include "particles/hopper/vessel_walls.h"

#include <algorithm>

#include "particles/mesh.h"

namespace vgdr::particles::hopper {

VesselWalls add_vessel_walls(WallSet& walls, const HopperGeometry& g) {
  VesselWalls v;
  const double d = g.particle_diameter_m(), R0 = g.orifice_radius_m(), R_top = g.top_radius_m();
  const double chord_error_m = std::min(kDefaultMaxChordErrorM * 5.0, 0.01 * d);
  if (g.flat_bottom()) {
    AnnulusSpec bottom;
    bottom.inner_radius_m = R0;
    bottom.outer_radius_m = R_top;
    bottom.z_m = 0.0;
    bottom.normal_sign = +1;
    bottom.max_chord_error_m = chord_error_m;
    v.bottom = walls.add_wall("bottom", make_annulus(bottom));
  } else {
    ConeHopperSpec cone;
    cone.wall_angle_from_horizontal_deg = g.wall_angle_from_horizontal_deg();
    cone.orifice_diameter_m = 2.0 * R0;
    cone.height_m = g.cone_height_m();
    cone.max_chord_error_m = chord_error_m;
    v.bottom = walls.add_wall("cone", make_cone_hopper(cone));
  }
  v.vessel.push_back(v.bottom);
  if (g.bin_height_m() > 0.0) {
    DrumShellSpec shell;
    shell.radius_m = R_top;
    shell.y_min_m = 0.0;
    shell.y_max_m = g.bin_height_m();
    shell.max_chord_error_m = chord_error_m;
    v.vessel.push_back(walls.add_wall("bin", make_drum_shell(shell)));
    // Body y -> world z (rotation +90 deg about x), raised to the cone top.
    v.bin_rest.rotation << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    v.bin_rest.translation_m = Eigen::Vector3d(0, 0, g.cone_height_m());
    walls.set_motion(v.vessel.back(), v.bin_rest);
  }
  v.lid = walls.add_wall("lid", make_plate(Eigen::Vector3d(0, 0, g.vessel_top_m()), -Eigen::Vector3d::UnitZ(),
                                           R_top + d, R_top + d));
  v.vessel.push_back(v.lid);
  v.gate = walls.add_wall("gate", make_plate(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), R0 + 2 * d, R0 + 2 * d));
  return v;
}

void open_gate(WallSet& walls, const VesselWalls& v) {
  RigidMotion away;
  away.translation_m = Eigen::Vector3d(0, 0, -1e3);
  walls.set_motion(v.gate, away);
}

void displace_vessel(WallSet& walls, const VesselWalls& v, double dz_m, double vz_m_s) {
  for (std::uint32_t w : v.vessel) {
    RigidMotion m = (w == v.bottom || w == v.lid) ? RigidMotion{} : v.bin_rest;
    m.translation_m.z() += dz_m;
    m.velocity_m_s = Eigen::Vector3d(0, 0, vz_m_s);
    walls.set_motion(w, m);
  }
}

}  // namespace vgdr::particles::hopper
