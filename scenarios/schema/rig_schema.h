// Binds the [rig] section of a scenario file to rig::RigParams (every field, with units, ranges and
// descriptions; the same binding documents the section in docs/scenario-reference.md).
#pragma once
#include "rig/params.h"
#include "scenarios/schema/schema.h"

namespace vgdr::scenarios {

// Reads (or documents) [rig]. `drive.speed_rpm` is not read here: the run's speed comes from
// [run].speed_rpm. If the file sets load_cell.stiffness_N_m without target_mode_frequency_hz, the
// default target frequency is dropped (exactly one of the two may be set).
void bind_rig(TableReader rig, rig::RigParams& p);

}  // namespace vgdr::scenarios
