// The resume protocol every staged study shares (sweep, calibrate): a fixed staging folder
// ".<out name>.partial" (ResultsDir::KeepPartial) that survives an interruption, the study's request
// stored in it (a --resume must repeat it), a lock that refuses a second study on the folder while the
// study or any run it started is alive, and the farm run that brings one run folder to completion
// (kept when finished, continued from its checkpoint, else started).
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/schema/scenario.h"
#include "scenarios/studies/farm/farm_run.h"

namespace vgdr::scenarios {

// An exclusive lock on "<staging>/<file_name>", held while the study runs. The descriptor is inherited
// by the child runs (no close-on-exec), so the lock stays held while any run of a killed study is still
// alive and a --resume then cannot start the same run twice. `study` names it in the refusal.
class StudyLock {
 public:
  StudyLock(const std::filesystem::path& staging, const std::string& file_name, const std::string& study);
  StudyLock(const StudyLock&) = delete;
  StudyLock& operator=(const StudyLock&) = delete;
  ~StudyLock();
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  int fd_ = -1;
};

// The scenario part of a study's request: the absolute scenario path and its text (a --resume refuses
// a scenario that changed since).
nlohmann::json scenario_request_json(const std::filesystem::path& scenario_file);

// Stores `request` in `file` for a new study; with `resume`, refuses (std::invalid_argument naming the
// field, its stored and its given value) a request that differs from the stored one. `study` names it
// in the messages ("sweep", "calibration").
void check_or_store_request(const std::filesystem::path& file, const nlohmann::json& request, bool resume,
                            const std::string& study);

// The farm run that brings the run in `dir` to completion: nothing when it finished (summary.json is
// there; `quiet` false says so on stderr), `vgdr run --resume DIR --quiet` when it has a checkpoint
// (continues bit-identically), else a fresh start with `fresh_args`. `stop_at_s` adds --stop-at-s.
// `resolved` is the scenario as the run reads it (for its cost).
std::optional<FarmRun> unfinished_run(const std::filesystem::path& dir, const std::vector<std::string>& fresh_args,
                                      const Scenario& resolved, bool quiet,
                                      const std::optional<double>& stop_at_s = std::nullopt);

}  // namespace vgdr::scenarios
