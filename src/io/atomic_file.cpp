#include "dynkern/io/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "dynkern/core/error.hpp"

namespace dynkern {

namespace {
std::string temporary_name(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}
}  // namespace

AtomicOutputFile::AtomicOutputFile(std::string path, bool binary)
    : path_(std::move(path)), temp_path_(temporary_name(path_)) {
  auto mode = std::ios::out | std::ios::trunc;
  if (binary) mode |= std::ios::binary;
  stream_.open(temp_path_, mode);
  if (!stream_) {
    throw IoError("cannot write '" + path_ + "': " + std::strerror(errno));
  }
}

AtomicOutputFile::~AtomicOutputFile() {
  if (!committed_) {
    stream_.close();
    std::remove(temp_path_.c_str());
  }
}

void AtomicOutputFile::commit() {
  stream_.flush();
  const bool ok = static_cast<bool>(stream_);
  stream_.close();
  if (!ok || stream_.fail()) {
    std::remove(temp_path_.c_str());
    committed_ = true;
    throw IoError("cannot write '" + path_ + "': write failed");
  }
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(temp_path_.c_str());
    committed_ = true;
    throw IoError("cannot write '" + path_ + "': " + why);
  }
  committed_ = true;
}

}  // namespace dynkern
