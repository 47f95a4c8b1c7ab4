#include "scenarios/studies/staged_study.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "dsp/format.h"
#include "scenarios/report/results_dir.h"
#include "scenarios/run/run_command.h"
#include "scenarios/studies/study_runs.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

StudyLock::StudyLock(const fs::path& staging, const std::string& file_name, const std::string& study)
    : file_(staging / file_name) {
  fd_ = ::open(file_.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot create the lock file " + file_.string());
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw std::runtime_error("another " + study + ", or a run it started, is still working in " + staging.string() +
                             " (lock " + file_.string() + " held); wait for it or stop it first");
  }
}

StudyLock::~StudyLock() { ::close(fd_); }

json scenario_request_json(const fs::path& scenario_file) {
  std::ifstream in(scenario_file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return {{"scenario_file", fs::absolute(scenario_file).lexically_normal().string()}, {"scenario_text", text.str()}};
}

void check_or_store_request(const fs::path& file, const json& request, bool resume, const std::string& study) {
  if (!resume) {
    write_file_atomically(file, request.dump(2) + "\n");
    return;
  }
  std::ifstream in(file);
  if (!in) throw std::runtime_error("--resume: " + file.string() + " is missing; delete its folder and start again");
  const json stored = json::parse(in);
  for (const auto& [key, value] : request.items()) {
    if (stored.contains(key) && stored[key] == value) continue;
    if (key == "scenario_text") {
      throw std::invalid_argument("--resume: the scenario file " + request["scenario_file"].get<std::string>() +
                                  " changed since the " + study + " in " + file.parent_path().string() +
                                  " started; restore it, or delete that folder to start again");
    }
    throw std::invalid_argument("--resume: the " + study + " in " + file.parent_path().string() +
                                " was started with " + key + " = " +
                                (stored.contains(key) ? stored[key].dump() : std::string("(none)")) +
                                "; this command gives " + value.dump() + " (resume with the same request)");
  }
}

std::optional<FarmRun> unfinished_run(const fs::path& dir, const std::vector<std::string>& fresh_args,
                                      const Scenario& resolved, bool quiet, const std::optional<double>& stop_at_s) {
  if (fs::exists(dir / kRunSummaryFile)) {  // finished before the interruption: kept as it is
    if (!quiet) std::cerr << "vgdr: kept finished run " << dir.filename().string() << '\n';
    return std::nullopt;
  }
  std::vector<std::string> a = fresh_args;
  if (recover_checkpoint(dir)) a = {"run", "--resume", dir.string(), "--quiet"};  // continues bit-identically
  if (stop_at_s) a.insert(a.end(), {"--stop-at-s", format_number(*stop_at_s)});
  return study_run(dir.filename().string(), a, dir, resolved);
}

}  // namespace vgdr::scenarios
