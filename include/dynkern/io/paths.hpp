#pragma once
/// \file
/// What a path names, decided before anything is written: where the data of
/// an output path end up (symbolic links followed, devices and standard
/// output written in place), and file identities, so that a program can
/// refuse an output that would overwrite one of its inputs or another of its
/// outputs (docs/guide.md, "What a failed command leaves behind").

#include <cstdint>
#include <string>

namespace dynkern {

/// How the data written for an output path reach it.
enum class OutputKind {
  Replace,  ///< a regular file, or a new one: a temporary file beside it, renamed over it on commit
  Device,   ///< an existing character device or FIFO (/dev/null, a named pipe): written in place
  Stream,   ///< an open descriptor: "-" and /dev/stdout (1), /dev/stderr (2), /dev/fd/N, /proc/self/fd/N
};

/// An output path, resolved.
struct OutputTarget {
  OutputKind kind = OutputKind::Replace;
  /// Replace: the file that is replaced, symbolic links followed (the
  /// temporary file and the rename are in its directory); Device: the device.
  std::string file;
  int fd = -1;  ///< Stream: the descriptor
};

/// Resolves an output path. Symbolic links are followed to their target —
/// a dangling one too: the file is then created where it points. Throws
/// `IoError` "cannot write '<path>': …" when the path is a directory, a block
/// device or a socket, when its directory does not exist, when a descriptor
/// named by it is closed or read-only, and after 40 links. O(links) system calls.
OutputTarget resolve_output(const std::string& path);

/// Throws `IoError` "cannot read '<path>': <reason>" unless `path` names an
/// existing regular file (links followed): "No such file or directory", "it
/// is a directory", "not a regular file" (a device such as /dev/zero, a FIFO).
/// The readers of models and robot files call it first, so that neither a
/// directory nor an endless device is read.
void require_regular_file(const std::string& path);

/// The identity of a file, to tell whether two paths name the same one.
struct FileIdentity {
  bool exists = false;
  std::uint64_t device = 0;  ///< st_dev, when it exists
  std::uint64_t inode = 0;   ///< st_ino, when it exists (hard links share device and inode)
  std::string where;         ///< when it does not exist: the absolute path it would be created at
  bool character_device = false;

  /// Same device and inode, or (neither existing) the same absolute path.
  bool same_file(const FileIdentity& other) const;
};

/// The identity of a resolved output.
FileIdentity output_identity(const OutputTarget& target);

/// The identity of an existing file (`stat`, links followed); `exists` is
/// false when `path` names nothing.
FileIdentity file_identity(const std::string& path);

}  // namespace dynkern
