#pragma once
// The files a command reads and writes, declared once before any work, so
// that no output can destroy an input or another output (docs/guide.md,
// "What a failed command leaves behind"). Usage, first thing in a command:
//
//   CommandFiles().input("--data", a.data).output("--model", a.model).check();
//
// and, for the outputs, AtomicOutputFile + commit_all at the very end.

#include <string>
#include <vector>

#include "dynkern/io/paths.hpp"

namespace dynkern::cli {

class CommandFiles {
 public:
  /// Declares a file the command reads (ignored when `path` is empty).
  CommandFiles& input(std::string option, std::string path);
  /// Declares a file the command writes (ignored when `path` is empty).
  CommandFiles& output(std::string option, std::string path);

  /// Before anything is read or written: every input must be an existing
  /// regular file, every output resolvable (its directory exists, it is not
  /// a directory) and writable, and no output may be the same file as an
  /// input or as another output — compared after resolving symbolic links,
  /// "." and "..", and by device and inode (hard links); a character device
  /// such as /dev/null may be named twice. Throws `InvalidArgument` or
  /// `IoError` naming the options and the paths.
  const CommandFiles& check() const;

  /// Whether some output is standard output ("-", /dev/stdout): the
  /// command then prints its report on standard error.
  bool writes_standard_output() const;

 private:
  struct File {
    std::string option, path;
  };
  std::vector<File> inputs_, outputs_;
};

}  // namespace dynkern::cli
