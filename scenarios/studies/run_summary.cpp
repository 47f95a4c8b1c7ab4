#include "scenarios/studies/run_summary.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "scenarios/report/results_dir.h"

namespace vgdr::scenarios {

namespace fs = std::filesystem;
using nlohmann::json;

RunSummary RunSummary::read(const fs::path& run_dir) {
  const fs::path file = run_dir / kRunSummaryFile;
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return RunSummary(text.str(), file);
}

RunSummary::RunSummary(const std::string& text, fs::path file) : file_(std::move(file)) {
  try {
    doc_ = json::parse(text);
  } catch (const json::exception& e) {  // a syntax error, or a number beyond double (1e999)
    throw std::runtime_error(file_.string() + ": not valid JSON (" + e.what() + "); delete the run's folder and run the "
                             "study again (with --resume, where the study has it, only that run runs again)");
  }
  if (!doc_.is_object()) throw std::runtime_error(file_.string() + ": not a JSON object");
}

const json* RunSummary::find(std::initializer_list<std::string_view> path) const {
  const json* v = &doc_;
  for (std::string_view key : path) {
    if (!v->is_object()) return nullptr;
    const auto it = v->find(std::string(key));
    if (it == v->end() || it->is_null()) return nullptr;
    v = &*it;
  }
  return v;
}

void RunSummary::fail(std::initializer_list<std::string_view> path, const std::string& what) const {
  std::string key;
  for (std::string_view k : path) {
    if (!key.empty()) key += '.';
    key.append(k);
  }
  throw std::runtime_error(file_.string() + ": " + key + ": " + what);
}

std::optional<double> RunSummary::optional_number(std::initializer_list<std::string_view> path) const {
  const json* v = find(path);
  if (!v) return std::nullopt;
  if (!v->is_number()) fail(path, "not a number (" + v->dump() + ")");
  return v->get<double>();  // finite: JSON has no NaN or infinity, and the parser refuses overflow
}

double RunSummary::number(std::initializer_list<std::string_view> path) const {
  const std::optional<double> x = optional_number(path);
  if (!x) fail(path, "missing");
  return *x;
}

std::string RunSummary::text(std::initializer_list<std::string_view> path) const {
  const json* v = find(path);
  if (!v) fail(path, "missing");
  if (!v->is_string()) fail(path, "not a string (" + v->dump() + ")");
  return v->get<std::string>();
}

bool RunSummary::has(std::initializer_list<std::string_view> path) const { return find(path) != nullptr; }

}  // namespace vgdr::scenarios
