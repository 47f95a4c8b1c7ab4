// Atomic results folders: everything is written under a temporary sibling directory and renamed
// into place only when complete, so a results folder is never half-written or half-overwritten.
#pragma once
#include <filesystem>
#include <string>
#include <string_view>

namespace vgdr::scenarios {

// A results folder under construction. Preconditions: the parent of `final_dir` exists or can be
// created and is writable (checked by the constructor, which throws std::runtime_error naming the
// path before any work is done). `commit()` renames the staging folder onto `final_dir`; an
// existing `final_dir` is moved aside first and removed only after the rename succeeded. If the
// object is destroyed without commit(), the staging folder is deleted and `final_dir` untouched.
class ResultsDir {
 public:
  explicit ResultsDir(std::filesystem::path final_dir);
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
};

// Writes `contents` to `file` atomically (temporary file in the same folder, then rename).
void write_file_atomically(const std::filesystem::path& file, std::string_view contents);

}  // namespace vgdr::scenarios
