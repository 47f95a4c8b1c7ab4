// Finished runs of an earlier calibration that a new calibration takes instead of running them again
// (`vgdr calibrate --reuse-runs DIR`, docs/calibration.md). The case it is for: a powder calibrated
// for K alone at the scenario's friction, then for K and mu_s_pp (--fit mu_pp) over a design whose
// friction values include the scenario's own; the runs of that column are the K-only calibration's runs.
// Two runs are the same run when everything that fixes a run is the same: the scenario text, the --set
// items (the thread count included), the speed, the seed, K, and the friction the run reads (compared
// as the parsed numbers). A reused run folder is copied, so neither study depends on the other's files.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace vgdr::scenarios {

// An earlier calibration whose runs may be reused.
struct ReuseSource {
  std::filesystem::path dir;  // its output folder or its staging folder ".<name>.partial"
  bool fit_mu_pp = false;     // its runs carry their own mu_s_pp (folders "K<k>_mu<mu>_<rpm>_seed<s>")
};

// Reads `dir`/calibration_request.json and checks it against `request` (this calibration's request,
// as stored for --resume): the same scenario_text and the same set items. Throws std::invalid_argument
// naming --reuse-runs, the folder and what differs (or that no calibration request is there).
ReuseSource reuse_source(const std::filesystem::path& dir, const nlohmann::json& request);

// What identifies one run of this calibration for the reuse: its folder name, the same name without
// the "_mu<mu>" part (its K-only twin), whether it sets a friction of its own, and whether the friction
// it reads equals the scenario's (mu_s_pp and mu_d_pp, as parsed).
struct ReuseQuery {
  std::string name;             // "K<k>[_mu<mu>]_<rpm tag>_seed<s>"
  std::string name_without_mu;  // "K<k>_<rpm tag>_seed<s>"
  bool sets_mu = false;
  bool friction_is_scenarios = false;
};

// The finished run of `source` that is the same run as `q`, or nothing: the folder of the same name
// when both studies agree on setting a friction, the K-only twin when only this one does and its
// friction is the scenario's; finished means its summary.json exists.
std::optional<std::filesystem::path> reusable_run(const ReuseSource& source, const ReuseQuery& q);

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
