// A finished study run's summary.json (written by `vgdr run` or `vgdr hopper` into the run's folder; a study
// counts a run folder holding it as finished), read once where a study takes it in, with errors that name
// the file and the key. The studies (sweep, bond-sweep, calibrate, filter-study, hopper-matrix) read their
// runs' results only through this (calibrate --reuse-runs reads another study's summaries and skips a
// damaged one as not reusable), so a damaged or truncated summary (a full disk, a hand edit, a bad
// restore) stops the study with "<run>/summary.json: <key>: <what>" instead of a bare JSON exception.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vgdr::scenarios {

class RunSummary {
 public:
  // Parses `run_dir`/summary.json; throws std::runtime_error naming the file when it cannot be read, is
  // not valid JSON (a number beyond double's range included) or is not a JSON object.
  static RunSummary read(const std::filesystem::path& run_dir);
  // The same from text already read (`file` names it in errors).
  RunSummary(const std::string& text, std::filesystem::path file);

  // The number at the key path, e.g. number({"bed", "dilation_percent"}) (finite: JSON has none other,
  // and a number beyond double's range is refused when the file is read); throws std::runtime_error
  // "<file>: bed.dilation_percent: missing" (or "not a number (<value>)").
  double number(std::initializer_list<std::string_view> path) const;
  // The same, or nothing where the key path is absent or null (a field older summaries lack, or that is
  // null by design, e.g. rsd_se_percent of a record too short for it); a present non-number still throws.
  std::optional<double> optional_number(std::initializer_list<std::string_view> path) const;
  // The string at the key path; throws as number() does.
  std::string text(std::initializer_list<std::string_view> path) const;
  // Whether the key path is present (and not null).
  bool has(std::initializer_list<std::string_view> path) const;

  const std::filesystem::path& file() const { return file_; }

 private:
  // The value at the path, or nullptr where a key on it is absent or a value on it is null.
  const nlohmann::json* find(std::initializer_list<std::string_view> path) const;
  [[noreturn]] void fail(std::initializer_list<std::string_view> path, const std::string& what) const;

  nlohmann::json doc_;
  std::filesystem::path file_;
};

}  // namespace vgdr::scenarios
