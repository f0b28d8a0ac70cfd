#pragma once
// Character devices for tests that write to one, without risking the
// system's: a process running as root could — through the very bug a test
// looks for — replace /dev/null by a regular file (it happened once while
// this suite was checked against a binary without the fix). As root, a
// private node is made with mknod inside the test directory; otherwise a
// symbolic link to the system's device, which an unprivileged process
// cannot replace.

#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "support/temp_dir.hpp"

namespace dynkern::testing {

/// Makes `dir/<name>` a character device like /dev/<name> (null: 1,3; full: 1,7) and returns its path.
inline std::string private_device(const TempDir& dir, const std::string& name, unsigned minor) {
  const std::string path = dir.file(name);
  if (::geteuid() == 0 && ::mknod(path.c_str(), S_IFCHR | 0666, makedev(1, minor)) == 0) return path;
  std::filesystem::create_symlink("/dev/" + name, path);
  return path;
}

}  // namespace dynkern::testing
