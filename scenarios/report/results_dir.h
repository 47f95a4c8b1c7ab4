// Atomic results folders: everything is written under a temporary sibling directory and renamed
// into place only when complete, so a results folder is never half-written or half-overwritten.
#pragma once
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace vgdr::scenarios {

// A results folder under construction. Preconditions: the parent of `final_dir` exists or can be
// created and is writable (checked by the constructor, which throws std::runtime_error naming the
// path before any work is done). `commit()` syncs everything in the staging folder to disk, renames
// it onto `final_dir` and syncs that rename (throws std::runtime_error when a sync fails); an
// existing `final_dir` is moved aside first and removed only after the rename succeeded. If the
// object is destroyed without commit(), the staging folder is deleted and `final_dir` untouched.
class ResultsDir {
 public:
  explicit ResultsDir(std::filesystem::path final_dir);
  // A results folder whose staging folder has a fixed name, ".<name>.partial" beside `final_dir`, and
  // is kept when the object dies without commit() (a failure, an interruption), so that the work in it
  // can be continued (`vgdr sweep --resume`). `resume` false: refuses (std::runtime_error naming the
  // folder) when such a staging folder exists, so an interrupted run is never overwritten by accident;
  // true: refuses when there is none to continue.
  struct KeepPartial {
    bool resume = false;
  };
  ResultsDir(std::filesystem::path final_dir, KeepPartial keep);
  ResultsDir(const ResultsDir&) = delete;
  ResultsDir& operator=(const ResultsDir&) = delete;
  ~ResultsDir();

  // Path of a file inside the staging folder (write here).
  std::filesystem::path path(std::string_view file_name) const;
  const std::filesystem::path& staging_dir() const { return staging_; }
  const std::filesystem::path& final_dir() const { return final_; }

  void commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
  bool committed_ = false;
  bool keep_partial_ = false;
};

// The fixed staging folder of ResultsDir(final_dir, KeepPartial{}): ".<name>.partial" beside it.
std::filesystem::path partial_dir_for(const std::filesystem::path& final_dir);

// Removes from `folder` the temporaries of ResultsDir and write_file_atomically (".<name>.tmp-<pid>-<ticks>")
// that a killed process left behind. Precondition: no process is still writing into `folder`.
void remove_abandoned_temporaries(const std::filesystem::path& folder);

// Removes the staging folders ".<name>.tmp-<pid>-<ticks>" of the results folder `final_dir` that
// killed processes left beside it, except `keep` (the caller's own): for a run started again or
// resumed after a kill. Other results folders' temporaries in the same parent are left alone.
// Precondition: no other process is writing `final_dir`.
void remove_abandoned_staging_folders(const std::filesystem::path& final_dir, const std::filesystem::path& keep);

// Writes `contents` to `file` atomically (temporary file in the same folder, synced to disk, then
// rename).
void write_file_atomically(const std::filesystem::path& file, std::string_view contents);

// Creates `file`, lets `write` fill it, closes it and syncs it to disk; throws std::runtime_error
// naming the file if it cannot be opened, if any write (including the final flush) failed, or if the
// sync fails. For files that are renamed into place afterwards (checkpoints).
void write_checked_file(const std::filesystem::path& file, const std::function<void(std::ostream&)>& write);

// fsync(2) of a file or folder (a folder: its entries, e.g. after a rename). Throws
// std::runtime_error naming the path on failure.
void sync_path(const std::filesystem::path& path);

}  // namespace vgdr::scenarios
