// The small glass-bead test hopper of the hopper-matrix CLI tests (the one of hopper_test.cpp, at most
// 250 grains of 3 mm, a 1 s discharge: about a second per run), written into a test folder.
#pragma once
#include <filesystem>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::testing {

inline std::filesystem::path tiny_hopper(const TempDir& tmp) {
  const std::filesystem::path f = tmp / "tiny_hopper.toml";
  write_text(f, "[hopper]\nwall_angle_deg = 60.0\nparticle_diameter_m = 3e-3\norifice_over_d = 6.0\n"
                "top_diameter_over_d = 11.0\nbin_height_over_d = 4.0\ndischarge_time_s = 1.0\nstall_stop_s = 0.2\n"
                "max_particles = 250\n[material]\npreset = \"glass_beads\"\n[dem]\nthreads = 1\n");
  return f;
}

}  // namespace vgdr::testing
