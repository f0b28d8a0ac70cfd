#pragma once
/// \file
/// Whole-or-nothing file output: data go to a temporary file beside the
/// target, which is renamed over the target only on `commit()`. A writer that
/// throws or is destroyed before committing leaves no partial file behind.

#include <fstream>
#include <string>

namespace dynkern {

class AtomicOutputFile {
 public:
  /// Opens a temporary file in the directory of `path`; throws `IoError`
  /// when it cannot be created.
  explicit AtomicOutputFile(std::string path, bool binary = false);
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;
  /// Removes the temporary file unless `commit()` succeeded.
  ~AtomicOutputFile();

  /// The stream to write to.
  std::ofstream& stream() { return stream_; }

  /// Flushes, closes and renames the temporary file to the target path;
  /// throws `IoError` when any step fails.
  void commit();

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string temp_path_;
  std::ofstream stream_;
  bool committed_ = false;
};

}  // namespace dynkern
