#include "files.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "dynkern/core/error.hpp"

namespace dynkern::cli {

namespace {

std::string named(const std::string& option, const std::string& path) { return option + " '" + path + "'"; }

// The directory a new or replaced file is created in must let us create it.
void check_writable(const std::string& option, const std::string& path, const OutputTarget& t) {
  std::string where = t.file;
  int mode = W_OK;
  if (t.kind == OutputKind::Replace) {
    const std::string parent = std::filesystem::path(t.file).parent_path().string();
    where = parent.empty() ? "." : parent;
    mode = W_OK | X_OK;
  }
  if (t.kind != OutputKind::Stream && ::access(where.c_str(), mode) != 0) {
    throw IoError(option + ": cannot write '" + path + "': " + std::strerror(errno) + " ('" + where + "')");
  }
}

}  // namespace

CommandFiles& CommandFiles::input(std::string option, std::string path) {
  if (!path.empty()) inputs_.push_back({std::move(option), std::move(path)});
  return *this;
}

CommandFiles& CommandFiles::output(std::string option, std::string path) {
  if (!path.empty()) outputs_.push_back({std::move(option), std::move(path)});
  return *this;
}

const CommandFiles& CommandFiles::check() const {
  std::vector<FileIdentity> in;
  for (const File& f : inputs_) {
    try {
      require_regular_file(f.path);
    } catch (const IoError& e) {
      throw IoError(f.option + ": " + e.what());
    }
    in.push_back(file_identity(f.path));
  }
  std::vector<FileIdentity> out;
  for (const File& f : outputs_) {
    OutputTarget target;
    try {
      target = resolve_output(f.path);
    } catch (const IoError& e) {
      throw IoError(f.option + ": " + e.what());
    }
    check_writable(f.option, f.path, target);
    out.push_back(output_identity(target));
  }
  for (std::size_t o = 0; o < outputs_.size(); ++o) {
    for (std::size_t i = 0; i < inputs_.size(); ++i) {
      if (out[o].same_file(in[i])) {
        throw InvalidArgument(named(outputs_[o].option, outputs_[o].path) + " is the same file as " +
                              named(inputs_[i].option, inputs_[i].path) + ": writing it would destroy the input");
      }
    }
    for (std::size_t p = 0; p < o; ++p) {
      if (out[o].same_file(out[p]) && !(out[o].character_device && out[p].character_device)) {
        throw InvalidArgument(named(outputs_[o].option, outputs_[o].path) + " is the same file as " +
                              named(outputs_[p].option, outputs_[p].path) + ": give each output its own path");
      }
    }
  }
  return *this;
}

bool CommandFiles::writes_standard_output() const {
  for (const File& f : outputs_) {
    try {
      const OutputTarget t = resolve_output(f.path);
      if (t.kind == OutputKind::Stream && t.fd == STDOUT_FILENO) return true;
    } catch (const IoError&) {
      // reported by check()
    }
  }
  return false;
}

}  // namespace dynkern::cli
