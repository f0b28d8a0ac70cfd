#include "python.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace dynkern::cli {

namespace {
std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}
}  // namespace

void run_python(const std::string& script, const std::vector<std::string>& args, const std::string& purpose) {
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  char path[] = "/tmp/dynkern-script-XXXXXX";
  const int fd = ::mkstemp(path);
  if (fd < 0) throw std::runtime_error(purpose + ": cannot create a temporary file");
  ::close(fd);
  {
    std::ofstream out(path);
    out << script;
  }
  std::string command = python + " " + quote(path);
  for (const auto& a : args) command += " " + quote(a);
  command += " 2>&1";
  std::string output;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe != nullptr) {
    char buffer[512];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  }
  const int status = pipe != nullptr ? ::pclose(pipe) : -1;
  std::remove(path);
  if (status != 0) {
    std::string last = output;
    while (!last.empty() && last.back() == '\n') last.pop_back();
    const auto nl = last.rfind('\n');
    if (nl != std::string::npos) last = last.substr(nl + 1);
    if (last.find("No module named") != std::string::npos || last.empty()) {
      throw std::runtime_error(purpose + " failed: python3 with matplotlib is needed (scripts/install-deps.sh installs it)" +
                               (last.empty() ? "" : ": " + last));
    }
    throw std::runtime_error(purpose + " failed: " + last);
  }
}

}  // namespace dynkern::cli
