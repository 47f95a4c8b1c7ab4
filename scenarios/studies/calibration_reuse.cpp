#include "scenarios/studies/calibration_reuse.h"

#include <unistd.h>

#include <fstream>
#include <stdexcept>
#include <system_error>

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string flag_text(const fs::path& dir) { return "--reuse-runs " + dir.string(); }

// The field `key` of both requests, or an error naming it.
void require_same(const json& theirs, const json& ours, const char* key, const fs::path& dir, const char* what) {
  if (!theirs.contains(key) || theirs.at(key) != ours.at(key))
    throw std::invalid_argument(flag_text(dir) + ": that calibration ran " + what + " than this one (its request's \"" +
                                key + "\" differs), so its runs are not this calibration's runs");
}

fs::path log_of(const fs::path& run_dir) {
  fs::path log = run_dir;
  log += ".log";
  return log;
}

}  // namespace

ReuseSource reuse_source(const fs::path& dir, const json& request) {
  const fs::path file = dir / "calibration_request.json";
  std::ifstream in(file);
  if (!in)
    throw std::invalid_argument(flag_text(dir) + ": no calibration_request.json there (give the output folder of an "
                                "earlier `vgdr calibrate`, or its staging folder .<name>.partial)");
  json theirs;
  try {
    theirs = json::parse(in);
  } catch (const json::exception& e) {
    throw std::invalid_argument(flag_text(dir) + ": calibration_request.json is not valid JSON: " + e.what());
  }
  require_same(theirs, request, "scenario_text", dir, "another scenario text");
  require_same(theirs, request, "set", dir, "other --set items (or another --threads-per-run)");
  return ReuseSource{fs::absolute(dir).lexically_normal()};
}

std::optional<CalibrationRunIdentity> run_identity(const json& summary) {
  try {
    const json& m = summary.at("material");
    CalibrationRunIdentity id;
    id.speed_rpm = summary.at("speed_rpm").get<double>();
    id.seed = summary.at("scenario").at("seed").get<std::int64_t>();
    id.bond_number = m.at("bond_number").get<double>();
    id.mu_s_pp = m.at("mu_s_pp").get<double>();
    id.mu_d_pp = m.at("mu_d_pp").get<double>();
    return id;
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

std::optional<fs::path> reusable_run(const ReuseSource& source, const std::string& name,
                                     const std::string& name_without_mu, const CalibrationRunIdentity& identity) {
  for (const std::string& candidate : {name, name_without_mu}) {
    const fs::path run = source.dir / candidate;
    std::ifstream in(run / "summary.json");
    if (!in) continue;
    json summary;
    try {
      summary = json::parse(in);
    } catch (const json::exception&) {
      continue;  // not a finished run's summary
    }
    if (run_identity(summary) == identity) return run;
  }
  return std::nullopt;
}

void copy_run_folder(const fs::path& from, const fs::path& to) {
  std::string tmp_name(".");
  tmp_name.append(to.filename().string()).append(".tmp-reuse-").append(std::to_string(::getpid()));
  const fs::path tmp = to.parent_path() / tmp_name;
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::copy(from, tmp, fs::copy_options::recursive, ec);
  if (!ec) {
    std::ofstream marker(tmp / kReusedFromFile);
    marker << fs::absolute(from).lexically_normal().string() << '\n';
    if (!marker.flush()) ec = std::make_error_code(std::errc::io_error);
  }
  if (!ec && fs::exists(log_of(from))) {
    fs::path tmp_log = tmp;
    tmp_log += ".log";
    fs::copy_file(log_of(from), tmp_log, fs::copy_options::overwrite_existing, ec);
    if (!ec) fs::rename(tmp_log, log_of(to), ec);
  }
  if (!ec) fs::rename(tmp, to, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove_all(tmp, ignored);
    throw std::runtime_error("--reuse-runs: cannot copy the run " + from.string() + " to " + to.string() + ": " +
                             ec.message());
  }
}

std::optional<std::string> reused_from(const fs::path& run_dir) {
  std::ifstream in(run_dir / kReusedFromFile);
  std::string line;
  if (!in || !std::getline(in, line)) return std::nullopt;
  return line;
}

}  // namespace vgdr::scenarios
