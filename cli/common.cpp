#include "common.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>

#include "dynkern/core/error.hpp"
#include "dynkern/core/threads.hpp"

namespace dynkern::cli {

namespace {
template <class T>
std::vector<T> parse_list(const std::string& option, const std::string& text, const char* what) {
  std::vector<T> values;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = text.find(',', pos);
    std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    T value{};
    const char* first = item.data();
    if (!item.empty() && item.front() == '+') ++first;
    const auto r = std::from_chars(first, item.data() + item.size(), value);
    if (item.empty() || r.ec != std::errc() || r.ptr != item.data() + item.size()) {
      throw_invalid(option, std::string("a comma-separated list of ") + what, "'" + text + "'");
    }
    values.push_back(value);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return values;
}
}  // namespace

std::vector<double> parse_number_list(const std::string& option, const std::string& text) {
  auto v = parse_list<double>(option, text, "numbers");
  for (double x : v) {
    if (!std::isfinite(x)) throw_invalid(option, "finite numbers", "'" + text + "'");
  }
  return v;
}

std::vector<int> parse_int_list(const std::string& option, const std::string& text) {
  return parse_list<int>(option, text, "integers");
}

void require_positive(const std::string& option, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) throw_invalid(option, "a finite value > 0", format_value(value));
}

void require_non_negative(const std::string& option, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) throw_invalid(option, "a finite value >= 0", format_value(value));
}

void require_in_range(const std::string& option, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    throw_invalid(option, "a value in [" + format_value(lo) + ", " + format_value(hi) + "]", format_value(value));
  }
}

namespace {
// Processes of this job on this node (OpenMPI, MPICH/Hydra), 1 otherwise.
int local_processes() {
  for (const char* name : {"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS"}) {
    if (const char* v = std::getenv(name)) {
      const int n = std::atoi(v);
      if (n > 0) return n;
    }
  }
  return 1;
}
}  // namespace

void apply_threads(int threads) {
  if (threads < 0) throw_invalid("--threads", ">= 0 (0 = all cores)", std::to_string(threads));
  // 0 = all cores: shared by the processes mpirun started on this node.
  const int local = local_processes();
  if (threads == 0 && local > 1) {
    set_num_threads(0);
    threads = std::max(1, num_threads() / local);
  }
  set_num_threads(threads);
}

std::string short_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", value);
  return buffer;
}

}  // namespace dynkern::cli
