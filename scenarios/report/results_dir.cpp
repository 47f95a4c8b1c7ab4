#include "scenarios/report/results_dir.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <chrono>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace vgdr::scenarios {
namespace fs = std::filesystem;

namespace {
fs::path without_trailing_separator(fs::path p);
// A hidden sibling name: ".<name>.<tag>-<pid>-<ticks>" (built by appends: GCC 12 warns falsely
// on chains of operator+ here).
std::string hidden_name(const fs::path& p, const char* tag);

// The cause of the failed open or write that has just happened (errno, reset before it).
std::string io_error_text() { return errno != 0 ? std::strerror(errno) : "I/O error"; }

std::string unique_suffix() {
  const auto ticks = std::chrono::steady_clock::now().time_since_epoch().count();
  return std::to_string(::getpid()) + "-" + std::to_string(ticks);
}
std::string hidden_name(const fs::path& p, const char* tag) {
  std::string s(".");
  s.append(p.filename().string()).append(".").append(tag).append("-").append(unique_suffix());
  return s;
}

// Checks what both constructors need: a non-empty path, a creatable parent, no file in the way.
void check_final_dir(const fs::path& final_dir) {
  if (final_dir.empty()) throw std::runtime_error("results folder: empty path given for --out");
  fs::path parent = fs::absolute(final_dir).parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) {
    throw std::runtime_error("results folder '" + final_dir.string() + "': cannot create parent folder '" +
                             parent.string() + "': " + ec.message());
  }
  if (fs::exists(final_dir) && !fs::is_directory(final_dir)) {
    throw std::runtime_error("results folder '" + final_dir.string() + "' exists and is not a folder");
  }
}

void check_writable(const fs::path& final_dir, const fs::path& staging, const std::error_code& ec) {
  if (ec || ::access(staging.c_str(), W_OK) != 0) {
    throw std::runtime_error("results folder '" + final_dir.string() + "': parent folder '" +
                             fs::absolute(final_dir).parent_path().string() + "' is not writable" +
                             (ec ? ": " + ec.message() : std::string()));
  }
}
}  // namespace

void remove_abandoned_temporaries(const fs::path& folder) {
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 1 && name[0] == '.' && name.find(".tmp-") != std::string::npos) fs::remove_all(e.path());
  }
}

void remove_abandoned_staging_folders(const fs::path& final_dir, const fs::path& keep) {
  const fs::path abs = fs::absolute(without_trailing_separator(final_dir));
  std::string prefix(".");
  prefix.append(abs.filename().string()).append(".tmp-");  // hidden_name(final_dir, "tmp") without its suffix
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(abs.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && name != keep.filename().string()) fs::remove_all(e.path());
  }
}

fs::path partial_dir_for(const fs::path& final_dir) {
  fs::path abs = fs::absolute(final_dir).lexically_normal();
  if (!abs.has_filename()) abs = abs.parent_path();  // "results/x/" -> "results/x"
  std::string name(".");
  name.append(abs.filename().string()).append(".partial");  // appends: see hidden_name
  return abs.parent_path() / name;
}

namespace {
// "results/x/" -> "results/x" (the folder itself, not a path inside it), other paths unchanged.
fs::path without_trailing_separator(fs::path p) {
  p = p.lexically_normal();
  if (!p.has_filename() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p;
}
}  // namespace

ResultsDir::ResultsDir(fs::path final_dir) : final_(without_trailing_separator(std::move(final_dir))) {
  check_final_dir(final_);
  staging_ = fs::absolute(final_).parent_path() / hidden_name(final_, "tmp");
  std::error_code ec;
  fs::create_directory(staging_, ec);
  check_writable(final_, staging_, ec);
}

ResultsDir::ResultsDir(fs::path final_dir, KeepPartial keep)
    : final_(without_trailing_separator(std::move(final_dir))), keep_partial_(true) {
  check_final_dir(final_);
  staging_ = partial_dir_for(final_);
  const bool exists = fs::exists(staging_);
  if (exists && !keep.resume) {
    throw std::runtime_error("results folder '" + final_.string() + "': the runs of an interrupted or failed start are in '" +
                             staging_.string() + "'; continue them with --resume (finished runs are kept), or delete that folder to start again");
  }
  if (!exists && keep.resume) {
    throw std::runtime_error("--resume: nothing to continue for '" + final_.string() + "' (no folder '" +
                             staging_.string() + "')");
  }
  std::error_code ec;
  if (!exists) fs::create_directory(staging_, ec);
  check_writable(final_, staging_, ec);
}

ResultsDir::~ResultsDir() {
  if (!committed_ && !keep_partial_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

fs::path ResultsDir::path(std::string_view file_name) const { return staging_ / fs::path(file_name); }

namespace {
// fsync of every file and folder under `dir`, and of `dir` itself.
void sync_tree(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() || e.is_directory()) sync_path(e.path());
  }
  sync_path(dir);
}
}  // namespace

void ResultsDir::commit() {
  if (committed_) return;
  // Everything staged reaches the disk before the rename, and the rename after it: after a power cut
  // (not only a killed process) the results folder is the old one or the complete new one.
  sync_tree(staging_);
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
  sync_path(fs::absolute(final_).parent_path());
  if (!old.empty()) {
    std::error_code ec;
    fs::remove_all(old, ec);
  }
}

void sync_path(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot open '" + path.string() + "' to sync it: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw std::runtime_error("cannot sync '" + path.string() + "' to disk: " + std::strerror(err));
}

void write_staged_file(const fs::path& file, const std::function<void(std::ostream&)>& write) {
  errno = 0;  // what a failed open or write sets names the cause (e.g. no space left)
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot create '" + file.string() + "': " + io_error_text());
  write(out);
  out.close();  // flushes: a failure of the last buffer shows here
  if (!out) throw std::runtime_error("write failed for '" + file.string() + "': " + io_error_text());
}

void write_checked_file(const fs::path& file, const std::function<void(std::ostream&)>& write) {
  write_staged_file(file, write);
  sync_path(file);
}

std::string results_not_written_message(const fs::path& final_dir, const std::string& cause, const std::string& note) {
  std::string msg = "results folder '";
  msg.append(final_dir.string()).append("' not written (an existing one is kept as it was");
  if (!note.empty()) msg.append("; ").append(note);
  return msg.append("): ").append(cause);
}

void write_file_atomically(const fs::path& file, std::string_view contents) {
  const fs::path tmp = file.parent_path() / hidden_name(file, "tmp");
  try {
    write_checked_file(tmp, [&](std::ostream& out) {
      out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    });
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, file);
}

}  // namespace vgdr::scenarios
