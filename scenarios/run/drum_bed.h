// The drum bed at the end of a `vgdr run` as a file (`bed_final.csv` in the run's results folder),
// read back by the hopper's `fill = "drum_bed"` (particles/hopper/drum_bed_transfer.h) to pour the powder
// discharged from the GDR into a hopper, as Faqih et al. (2006, Sec. 5.5) did.
//
// Format (CSV, SI units):
//   # comment lines; "# key = value" lines carry metadata (material, drum size, time, ...)
//   x_m,y_m,z_m,radius_m
//   one line per particle centre and radius
// Frame: the DEM world frame of the drum run: origin on the drum axis at mid-length, drum axis = +y
// (the drum turns about it), z up (gravity along -z). The positions are those at the end of the run,
// the bed lying as the tumbling left it (free surface inclined at the dynamic angle of repose).
#pragma once
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "particles/particle_state.h"

namespace vgdr::scenarios {

struct DrumBedGrain {
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;  // centre, m, drum frame (above)
  double radius_m = 0.0;                   // > 0, m
};

// What bed_final.csv records besides the particles (written as "# key = value" lines).
struct DrumBedHeader {
  std::string material;          // material name of the drum run ([material] name, the preset's name)
  double bond_number_used = 0.0; // the K the drum DEM ran with (after the size rescaling)
  double drum_diameter_m = 0.0;
  double drum_length_m = 0.0;    // inner length (the slice length when periodic)
  bool periodic = false;         // periodic axial slice (y wrapped into [-L/2, L/2))
  double time_s = 0.0;           // simulated time of the snapshot (end of the record), s
  double speed_rpm = 0.0;
  std::string scenario;          // the drum run's scenario file
  std::int64_t seed = 0;
};

// The text of bed_final.csv for the particles `p` (positions and radii; velocities are not written).
std::string drum_bed_csv_text(const particles::ParticleState& p, const DrumBedHeader& header);

// A drum bed read from a file.
struct DrumBed {
  std::filesystem::path file;                 // the file it was read from (empty: none)
  std::map<std::string, std::string> meta;    // the "# key = value" lines
  std::vector<DrumBedGrain> grains;
  // The drum run's material name ("# material = ..."), empty when the file does not record it.
  std::string material() const;
};

// Reads a bed file. Throws ScenarioError "FILE: ..." / "FILE:LINE: ..." when the file cannot be
// opened, the header is not exactly x_m,y_m,z_m,radius_m, a line has not 4 finite numbers, a radius
// is <= 0, or there is no particle.
DrumBed read_drum_bed_csv(const std::filesystem::path& file);

}  // namespace vgdr::scenarios
