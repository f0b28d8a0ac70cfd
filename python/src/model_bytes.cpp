#include "model_bytes.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "dynkern/core/error.hpp"
#include "dynkern/model/model_io.hpp"

namespace dynkern::python {

namespace {
// Removes the temporary directory and what is in it on every path out.
struct TemporaryDirectory {
  std::filesystem::path path;
  explicit TemporaryDirectory(const std::filesystem::path& base) {
    std::string pattern = (base / "dynkern-model-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw IoError("cannot create a temporary directory in '" + base.string() + "': " + std::strerror(errno));
    }
    path = pattern;
  }
  ~TemporaryDirectory() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;
};
}  // namespace

std::string model_bytes(const Model& model) {
  const TemporaryDirectory dir(std::filesystem::temp_directory_path());
  const std::string file = (dir.path / "model.dkm").string();
  save_model(file, model);
  std::ifstream in(file, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw IoError("cannot read back '" + file + "'");
  return bytes;
}

}  // namespace dynkern::python
