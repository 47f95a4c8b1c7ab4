#include "scenarios/studies/calibration_reuse.h"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "scenarios/report/results_dir.h"
#include "scenarios/schema/scenario_overrides.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string flag_text(const fs::path& dir) { return "--reuse-runs " + dir.string(); }

// "<key>: theirs <a>, this one <b>" for the first line where two settings texts differ.
std::string first_difference(const std::string& theirs, const std::string& ours) {
  std::istringstream a(theirs), b(ours);
  std::string la, lb;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(a, la)), gb = static_cast<bool>(std::getline(b, lb));
    if (!ga && !gb) return "no difference";
    if (!ga || !gb || la != lb) {
      const std::string& any = ga ? la : lb;
      return any.substr(0, any.find(" = ")) + ": theirs " + (ga ? la.substr(la.find(" = ") + 3) : "absent") +
             ", this one " + (gb ? lb.substr(lb.find(" = ") + 3) : "absent");
    }
  }
}

// The shared run settings of the calibration whose request is `theirs`, from its scenario file read
// with its set items; the file must still hold the text the request stored.
std::string their_shared_settings(const json& theirs, const fs::path& dir) {
  const std::string file = theirs.value("scenario_file", "");
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (file.empty() || !in || text.str() != theirs.value("scenario_text", ""))
    throw std::invalid_argument(flag_text(dir) + ": that calibration's scenario text or --set items differ from this "
                                "one's, and its scenario file " +
                                (file.empty() ? std::string("(none in its request)") : file) +
                                " is gone or has changed since, so its settings cannot be compared with this one's");
  ScenarioOverrides o;
  o.set = theirs.value("set", std::vector<std::string>{});
  return shared_run_settings(read_scenario_with_overrides(file, o));
}

fs::path log_of(const fs::path& run_dir) {
  fs::path log = run_dir;
  log += ".log";
  return log;
}

}  // namespace

ReuseSource reuse_source(const fs::path& dir, const json& request, const std::string& shared_settings) {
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
  const ReuseSource source{fs::absolute(dir).lexically_normal(), true};
  if (theirs.value("scenario_text", json()) == request.at("scenario_text") &&
      theirs.value("set", json()) == request.at("set"))
    return source;
  const std::string settings = their_shared_settings(theirs, dir);
  if (settings != shared_settings)
    throw std::invalid_argument(flag_text(dir) + ": that calibration's runs read other settings than this one's (" +
                                first_difference(settings, shared_settings) +
                                "), so its runs are not this calibration's runs");
  return ReuseSource{source.dir, false};
}

std::string shared_run_settings(const Scenario& with_set_items) {
  static constexpr std::string_view kPerRun[] = {"run.speed_rpm", "run.seed", "material.bond_number",
                                                 "material.mu_s_pp", "material.mu_d_pp"};
  return scenario_physics_text(with_set_items, kPerRun);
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
    std::ifstream in(run / kRunSummaryFile);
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
