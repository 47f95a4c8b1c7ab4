// Finished runs of an earlier calibration that a new calibration takes instead of running them again
// (`vgdr calibrate --reuse-runs DIR`, docs/calibration.md). The case it is for: a powder calibrated
// for K alone at the scenario's friction, then for K and mu_s_pp (--fit mu_pp) over a design whose
// friction values include the scenario's own; the runs of that column are the K-only calibration's runs.
// Two runs are the same run when everything that fixes a run is the same: the settings every run of
// the calibration shares (the scenario text and the --set items, the thread count included, or, where
// the texts differ, the values they resolve to but for the documentary keys: two powders' scenarios
// that differ only in their names, descriptions and paper values), checked once per earlier calibration
// from its request, and per run the speed, the seed, K and the friction, checked against what the
// earlier run's summary.json says it read. A reused run folder is copied, so neither study depends on
// the other's files; a run of another scenario keeps that scenario's names in its record's header and
// summary (its data are the same).
#pragma once
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "scenarios/schema/scenario.h"

namespace vgdr::scenarios {

// An earlier calibration whose runs may be reused: its output folder or its staging folder
// ".<name>.partial" (absolute), and whether its scenario text and --set items are this calibration's
// (false: another text with the same shared settings).
struct ReuseSource {
  std::filesystem::path dir;
  bool same_scenario_text = true;
};

// The settings every run of a calibration shares, as text: scenario_physics_text of the scenario read
// with the calibration's --set items, without the keys the calibration sets per run (run.speed_rpm,
// run.seed, material.bond_number, material.mu_s_pp, material.mu_d_pp: those are checked per run,
// run_identity).
std::string shared_run_settings(const Scenario& with_set_items);

// Reads `dir`/calibration_request.json and checks it against `request` (this calibration's request,
// as stored for --resume): the same scenario_text and the same set items, or else the same shared run
// settings (`shared_settings`, this calibration's shared_run_settings) from its scenario file read with
// its set items, where that file still holds the text its request stored. Throws std::invalid_argument
// naming --reuse-runs, the folder and what differs (the first differing setting with both values, or
// that the file is gone or changed, or that no calibration request is there).
ReuseSource reuse_source(const std::filesystem::path& dir, const nlohmann::json& request,
                         const std::string& shared_settings);

// What a calibration run reads besides the scenario and the --set items: its speed, seed, K and friction
// (SI; the numbers as the run parsed them).
struct CalibrationRunIdentity {
  double speed_rpm = 0.0;
  std::int64_t seed = 0;
  double bond_number = 0.0;
  double mu_s_pp = 0.0;
  double mu_d_pp = 0.0;
  bool operator==(const CalibrationRunIdentity&) const = default;
};

// The identity a finished run's summary.json records (speed_rpm, scenario.seed, material.bond_number,
// material.mu_s_pp, material.mu_d_pp), or nothing when a field is missing.
std::optional<CalibrationRunIdentity> run_identity(const nlohmann::json& summary);

// The folder of `source`'s finished run that is the same run as the one this calibration names
// `name` (its K-only twin `name_without_mu` is looked up too: a K-only calibration's run at the same
// K, speed and seed): the first of the two whose summary.json records `identity`.
std::optional<std::filesystem::path> reusable_run(const ReuseSource& source, const std::string& name,
                                                  const std::string& name_without_mu,
                                                  const CalibrationRunIdentity& identity);

// The file a copied run folder holds: the absolute path of the folder it was copied from.
inline constexpr const char* kReusedFromFile = "reused_from.txt";

// Copies the run folder `from` (and its log "<from>.log", when there is one) to `to` (and "<to>.log"),
// with kReusedFromFile naming `from`: into a hidden temporary sibling, then renamed into place, so `to`
// is never half-copied. Throws std::runtime_error naming both folders when the copy fails; `to` must
// not exist.
void copy_run_folder(const std::filesystem::path& from, const std::filesystem::path& to);

// The folder a run folder was copied from (its kReusedFromFile), or nothing for a run made here.
std::optional<std::string> reused_from(const std::filesystem::path& run_dir);

}  // namespace vgdr::scenarios
