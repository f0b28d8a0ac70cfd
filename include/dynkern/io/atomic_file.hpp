#pragma once
/// \file
/// Whole-or-nothing file output: data go to a temporary file beside the
/// target, which is renamed over the target only on `commit()`. A writer that
/// throws or is destroyed before committing leaves no partial file behind.
///
/// The target is resolved first (`resolve_output`, dynkern/io/paths.hpp):
/// through a symbolic link the file it points to is replaced (the link
/// stays); a character device or FIFO (/dev/null, a named pipe) and standard
/// output ("-", /dev/stdout) are written in place, as the data come, since
/// they cannot be replaced. Temporary files are named
/// `<target>.tmp.<pid>.<k>`; stale ones of processes that no longer exist
/// are removed when the next writer of the same target starts, and
/// `remove_temporary_files_on_signals()` removes the live ones when the
/// process is interrupted.

#include <initializer_list>
#include <memory>
#include <ostream>
#include <string>

#include "dynkern/io/paths.hpp"

namespace dynkern {

class AtomicOutputFile {
 public:
  /// Resolves `path` and opens its temporary file (or the device or
  /// descriptor); throws `IoError` "cannot write '<path>': <reason>" when
  /// that fails. `binary` is accepted for symmetry with file streams (POSIX
  /// makes no difference).
  explicit AtomicOutputFile(std::string path, bool binary = false);
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;
  /// Removes the temporary file unless `commit()` succeeded.
  ~AtomicOutputFile();

  /// The stream to write to.
  std::ostream& stream() { return stream_; }

  /// Writes out what is buffered and closes the file, without renaming it
  /// yet. Throws `IoError` naming the path and the reason of the first
  /// failed write ("File too large", "No space left on device") and removes
  /// the temporary file. Idempotent.
  void finish();

  /// `finish()`, then renames the temporary file over the target; throws
  /// `IoError` when any step fails.
  void commit();

  /// The path as given.
  const std::string& path() const { return path_; }
  /// Where the data go.
  const OutputTarget& target() const { return target_; }

 private:
  class Buffer;
  void discard() noexcept;

  std::string path_;
  OutputTarget target_;
  std::string temp_path_;
  int fd_ = -1;
  int slot_ = -1;  // in the registry of live temporary files
  std::unique_ptr<Buffer> buffer_;
  std::ostream stream_;
  enum class State { Open, Finished, Committed, Discarded } state_ = State::Open;
};

/// Commits several outputs as one: finishes all of them first (so that a
/// failed write is reported before any target is replaced), then renames
/// each. Null pointers are skipped. Only a failing rename — after every
/// write succeeded — can leave the earlier targets replaced.
void commit_all(std::initializer_list<AtomicOutputFile*> files);

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the
/// temporary files of every live `AtomicOutputFile` and then end the process
/// with the signal's default action (so the exit status still says which
/// signal). SIGXFSZ raised by the process's own write beyond `ulimit -f` is
/// absorbed instead, so that the write fails with EFBIG ("File too large")
/// and is reported like any failed write; sent by another process it is
/// handled like SIGTERM. Signals ignored when this is called stay ignored.
/// For programs: the dynkern tool calls it first thing; the library never
/// installs signal handlers by itself.
void remove_temporary_files_on_signals();

}  // namespace dynkern
