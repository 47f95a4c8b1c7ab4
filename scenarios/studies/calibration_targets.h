// The targets of `vgdr calibrate` from its flags: recordings of a real (or simulated) GDR, each analysed
// by exactly the pipeline of `vgdr analyze` with the scenario's band and filter, RSD relative to the
// bed weight, its record-length SE as the target's SE; or RSD values per speed, or a flow index, given
// as numbers; and optionally the dilation. Every check happens here, before any simulation starts.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "scenarios/schema/scenario.h"
#include "scenarios/studies/calibration_fit.h"

namespace vgdr::scenarios {

// The target flags of `vgdr calibrate` as given.
struct CalibrationTargetFlags {
  std::vector<std::string> recordings;       // --recordings a.csv,b.csv,... (the `vgdr analyze` format)
  std::vector<double> recording_speeds_rpm;  // --rpm, one per recording (else each file's "# speed_rpm")
  std::optional<double> bed_mass_kg;         // --bed-mass-kg (else each file's "# bed_mass_kg"), kg
  std::string target_rsd;                    // --target-rsd SPEED:RSD[:SE],...
  std::string target_flow_index;             // --target-flow-index X[:SE], %
  std::string target_dilation;               // --target-dilation-percent D[:SE], %
  double target_relative_se = 0.05;          // --target-relative-se: SE of a number given without one
};

// Recordings of one powder must come from one rig and one bed: beds whose masses differ by more than
// this fraction are refused as mixed.
inline constexpr double kMaxBedMassMismatch = 0.01;

// The flow index's speeds (Faqih et al. 2006), rpm.
inline const std::vector<double> kFlowIndexSpeedsRpm{5, 10, 15, 20};

struct CalibrationTargets {
  std::vector<RsdTarget> per_speed;              // sorted by speed; empty with a flow-index target
  std::optional<ValueTarget> flow_index;         // %, the mean RSD over kFlowIndexSpeedsRpm
  std::optional<ValueTarget> dilation_percent;   // %, against the runs' mean dilation over the speeds
  std::vector<double> speeds_rpm;                // the speeds the simulations run at
  std::optional<double> bed_mass_kg;             // the recordings' bed mass (their RSD reference), kg
  std::optional<std::string> rig;                // the recordings' "# rig" line, when they carry one
};

// The targets; throws std::invalid_argument naming the flag or file and what is allowed for: no target
// or two target flags at once (--recordings, --target-rsd, --target-flow-index), --rpm or --bed-mass-kg
// without --recordings, --rpm of another count than the recordings, a recording without a speed or
// without a bed mass, recordings of different rigs ("# rig" lines) or bed masses (kMaxBedMassMismatch),
// a recording too short for the band (fewer than two periods of its low edge: no record-length SE),
// fewer than two speeds or one speed twice, a target that is not a positive finite number.
CalibrationTargets calibration_targets(const CalibrationTargetFlags& f, const AnalysisSection& analysis);

}  // namespace vgdr::scenarios
