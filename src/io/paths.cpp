#include "dynkern/io/paths.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string_view>

#include "dynkern/core/error.hpp"

namespace dynkern {

namespace {

[[noreturn]] void cannot_write(const std::string& path, const std::string& why) {
  throw IoError("cannot write '" + path + "': " + why);
}

// The descriptor a path names without naming a file: "-", /dev/stdout,
// /dev/stderr, /dev/fd/N, /proc/self/fd/N, /proc/<our pid>/fd/N.
std::optional<int> named_descriptor(std::string_view p) {
  if (p == "-" || p == "/dev/stdout") return 1;
  if (p == "/dev/stderr") return 2;
  const std::string own = "/proc/" + std::to_string(::getpid()) + "/fd/";
  for (std::string_view prefix : {std::string_view("/dev/fd/"), std::string_view("/proc/self/fd/"), std::string_view(own)}) {
    if (!p.starts_with(prefix)) continue;
    const std::string_view digits = p.substr(prefix.size());
    int fd = -1;
    const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), fd);
    if (!digits.empty() && r.ec == std::errc() && r.ptr == digits.data() + digits.size()) return fd;
  }
  return std::nullopt;
}

std::string parent_of(const std::string& p) {
  const std::string parent = std::filesystem::path(p).parent_path().string();
  return parent.empty() ? "." : parent;
}

}  // namespace

OutputTarget resolve_output(const std::string& path) {
  if (path.empty()) cannot_write(path, "empty path");
  std::string p = path;
  for (int hop = 0;; ++hop) {
    if (const auto fd = named_descriptor(p)) {
      const int flags = ::fcntl(*fd, F_GETFL);
      if (flags < 0) cannot_write(path, "descriptor " + std::to_string(*fd) + " is not open");
      if ((flags & O_ACCMODE) == O_RDONLY) cannot_write(path, "descriptor " + std::to_string(*fd) + " is open only for reading");
      return {OutputKind::Stream, "", *fd};
    }
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0) {
      if (errno != ENOENT) cannot_write(path, std::strerror(errno));
      break;  // a new file
    }
    if (!S_ISLNK(st.st_mode)) {
      if (S_ISREG(st.st_mode)) return {OutputKind::Replace, p, -1};
      if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) return {OutputKind::Device, p, -1};
      if (S_ISDIR(st.st_mode)) cannot_write(path, "it is a directory");
      cannot_write(path, "not a regular file, character device or FIFO");
    }
    if (hop == 40) cannot_write(path, "too many levels of symbolic links");
    char link[PATH_MAX];
    const ssize_t size = ::readlink(p.c_str(), link, sizeof link - 1);
    if (size < 0) cannot_write(path, std::strerror(errno));
    const std::string to(link, static_cast<std::size_t>(size));
    p = to.starts_with('/') ? to : parent_of(p) + "/" + to;
  }
  const std::string parent = parent_of(p);
  struct stat st {};
  if (::stat(parent.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    cannot_write(path, "directory '" + parent + "' does not exist");
  }
  if (std::filesystem::path(p).filename().empty()) cannot_write(path, "it names a directory");
  return {OutputKind::Replace, p, -1};
}

void require_regular_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw IoError("cannot read '" + path + "': " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw IoError("cannot read '" + path + "': it is a directory");
  if (!S_ISREG(st.st_mode)) throw IoError("cannot read '" + path + "': not a regular file");
}

bool FileIdentity::same_file(const FileIdentity& other) const {
  if (exists != other.exists) return false;
  return exists ? device == other.device && inode == other.inode : where == other.where;
}

FileIdentity output_identity(const OutputTarget& target) {
  FileIdentity id;
  struct stat st {};
  const int rc = target.kind == OutputKind::Stream ? ::fstat(target.fd, &st) : ::stat(target.file.c_str(), &st);
  if (rc == 0) {
    id.exists = true;
    id.device = static_cast<std::uint64_t>(st.st_dev);
    id.inode = static_cast<std::uint64_t>(st.st_ino);
    id.character_device = S_ISCHR(st.st_mode);
    return id;
  }
  // A new file: the resolved directory and the name (so that "a/./b" and "a/b" agree).
  const std::filesystem::path p(target.file);
  char* dir = ::realpath(parent_of(target.file).c_str(), nullptr);
  id.where = (dir != nullptr ? std::string(dir) : parent_of(target.file)) + "/" + p.filename().string();
  std::free(dir);
  return id;
}

FileIdentity file_identity(const std::string& path) {
  FileIdentity id;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return id;
  id.exists = true;
  id.device = static_cast<std::uint64_t>(st.st_dev);
  id.inode = static_cast<std::uint64_t>(st.st_ino);
  id.character_device = S_ISCHR(st.st_mode);
  return id;
}

}  // namespace dynkern
