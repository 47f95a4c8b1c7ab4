// Atomic results folders: everything is written under a temporary sibling directory and renamed
// into place only when complete, so a results folder is never half-written or half-overwritten.
#pragma once
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace vgdr::scenarios {

// The file of a run's results folder (`vgdr run`, `vgdr hopper`; `vgdr analyze` writes it with its prefix)
// that holds the run's results. A study counts a run folder holding it as finished: the folder is
// committed whole (ResultsDir), so it never holds the file of an unfinished run.
inline constexpr const char* kRunSummaryFile = "summary.json";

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

// Creates `file`, lets `write` fill it and closes it; throws std::runtime_error naming the file and the
// cause (e.g. "No space left on device") if it cannot be opened or any write, the final flush included,
// failed. Not synced: for the files of a ResultsDir staging folder, which commit() syncs; every results
// file goes through this (or write_checked_file), so a full disk fails the run instead of committing a
// folder of empty or cut-off files.
void write_staged_file(const std::filesystem::path& file, const std::function<void(std::ostream&)>& write);

// write_staged_file, then the file synced to disk (throws naming it when the sync fails). For files
// that are renamed into place afterwards (checkpoints).
void write_checked_file(const std::filesystem::path& file, const std::function<void(std::ostream&)>& write);

// The error of a results folder whose writing failed after its run: "results folder '<final_dir>' not
// written (an existing one is kept as it was[; <note>]): <cause>".
std::string results_not_written_message(const std::filesystem::path& final_dir, const std::string& cause,
                                        const std::string& note = {});

// fsync(2) of a file or folder (a folder: its entries, e.g. after a rename). Throws
// std::runtime_error naming the path on failure.
void sync_path(const std::filesystem::path& path);

}  // namespace vgdr::scenarios
