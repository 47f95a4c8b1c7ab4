#include "scenarios/results_dir.h"

#include <unistd.h>

#include <chrono>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace vgdr::scenarios {
namespace fs = std::filesystem;

namespace {
// A hidden sibling name: ".<name>.<tag>-<pid>-<ticks>" (built by appends: GCC 12 warns falsely
// on chains of operator+ here).
std::string hidden_name(const fs::path& p, const char* tag);

std::string unique_suffix() {
  const auto ticks = std::chrono::steady_clock::now().time_since_epoch().count();
  return std::to_string(::getpid()) + "-" + std::to_string(ticks);
}
std::string hidden_name(const fs::path& p, const char* tag) {
  std::string s(".");
  s.append(p.filename().string()).append(".").append(tag).append("-").append(unique_suffix());
  return s;
}
}  // namespace

ResultsDir::ResultsDir(fs::path final_dir) : final_(std::move(final_dir)) {
  if (final_.empty()) throw std::runtime_error("results folder: empty path given for --out");
  fs::path parent = fs::absolute(final_).parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) {
    throw std::runtime_error("results folder '" + final_.string() + "': cannot create parent folder '" +
                             parent.string() + "': " + ec.message());
  }
  if (fs::exists(final_) && !fs::is_directory(final_)) {
    throw std::runtime_error("results folder '" + final_.string() + "' exists and is not a folder");
  }
  staging_ = parent / hidden_name(final_, "tmp");
  fs::create_directory(staging_, ec);
  if (ec || ::access(staging_.c_str(), W_OK) != 0) {
    throw std::runtime_error("results folder '" + final_.string() + "': parent folder '" + parent.string() +
                             "' is not writable" + (ec ? ": " + ec.message() : std::string()));
  }
}

ResultsDir::~ResultsDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

fs::path ResultsDir::path(std::string_view file_name) const { return staging_ / fs::path(file_name); }

void ResultsDir::commit() {
  if (committed_) return;
  fs::path old;
  if (fs::exists(final_)) {
    old = final_.parent_path() / hidden_name(final_, "old");
    fs::rename(final_, old);
  }
  try {
    fs::rename(staging_, final_);
  } catch (...) {
    if (!old.empty()) fs::rename(old, final_);  // put the previous results back
    throw;
  }
  committed_ = true;
  if (!old.empty()) {
    std::error_code ec;
    fs::remove_all(old, ec);
  }
}

void write_file_atomically(const fs::path& file, std::string_view contents) {
  const fs::path tmp = file.parent_path() / hidden_name(file, "tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + tmp.string() + "'");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) throw std::runtime_error("write failed for '" + tmp.string() + "'");
  }
  fs::rename(tmp, file);
}

}  // namespace vgdr::scenarios
