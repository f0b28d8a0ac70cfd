#include "common.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <type_traits>
#include <cstring>
#include <utility>

#include "dynkern/core/error.hpp"
#include "dynkern/core/limits.hpp"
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
    bool ok = false;
    if constexpr (std::is_floating_point_v<T>) {
      const NumberParse r = parse_number(item, value);
      if (r == NumberParse::Underflow || r == NumberParse::Overflow) throw InvalidArgument(option + ": " + number_error(r, item));
      ok = r == NumberParse::Ok;
    } else {
      const char* first = item.data();
      if (!item.empty() && item.front() == '+') ++first;
      const auto r = std::from_chars(first, item.data() + item.size(), value);
      ok = !item.empty() && r.ec == std::errc() && r.ptr == item.data() + item.size();
    }
    if (!ok) throw_invalid(option, std::string("a comma-separated list of ") + what, "'" + echo_input(text) + "'");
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

void validate_flags(const std::function<void()>& check) {
  // Library parameter names (messages "<name>: expected ...") and their flags.
  static const std::pair<const char*, const char*> kFlags[] = {
      {"sigma_rbfs", "--sigma-rbfs"},   {"sigma", "--sigma"},
      {"delta", "--delta"},             {"lambda", "--lambda"},
      {"rank", "--rank"},               {"taper radius", "--taper-radius"},
      {"taper smoothness", "--taper-smoothness"}, {"tile_size", "--tile-size"},
      {"max_factor_bytes", "--max-factor-mib"},   {"ignore_q", "--ignore-q"},
      {"features", "--rank"},  // rff's feature count D
  };
  // Grid names anywhere in a message and their flags.
  static const std::pair<const char*, const char*> kGrids[] = {
      {"median multiples and the sigma grid", "--sigma-grid-median and --sigma/--sigma-grid"},
      {"median multiples and the sigma_rbfs grid", "--sigma-grid-median and --sigma-rbfs/--sigma-rbfs-grid"},
      {"sigma_rbfs grid", "--sigma-rbfs-grid"},
      {"sigma grid", "--sigma-grid"},         {"lambda grid", "--lambda-grid"},
      {"delta grid", "--delta-grid"},         {"taper radius grid", "--taper-radius-grid"},
  };
  try {
    check();
  } catch (const InvalidArgument& e) {
    std::string what = e.what();
    for (const auto& [name, flag] : kGrids) {
      if (const std::size_t at = what.find(name); at != std::string::npos) {
        throw InvalidArgument(what.replace(at, std::strlen(name), flag));
      }
    }
    for (const auto& [name, flag] : kFlags) {
      const std::string prefix = std::string(name) + ":";
      if (what.compare(0, prefix.size(), prefix) == 0) throw InvalidArgument(flag + what.substr(std::strlen(name)));
    }
    throw;
  }
}

void apply_threads(int threads) {
  if (threads < 0 || threads > kMaxThreads) {
    throw_invalid("--threads", "an integer in [0, " + std::to_string(kMaxThreads) + "] (0 = all cores)",
                  std::to_string(threads));
  }
  // 0 = all cores: shared by the processes mpirun started on this node.
  const int local = local_processes();
  if (threads == 0 && local > 1) {
    set_num_threads(0);
    threads = std::max(1, num_threads() / local);
  }
  start_threads(threads);
}

namespace {

std::string check_nonempty(const std::string& value) { return value.empty() ? "expected a value, got ''" : ""; }

std::string check_number(const std::string& value) {
  double v = 0.0;
  const NumberParse r = parse_number(value, v);
  if (r == NumberParse::Ok) return "";
  return number_error(r, value);
}

std::string check_unsigned(const std::string& value) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(value.data(), value.data() + value.size(), v);
  if (value.empty() || r.ec != std::errc() || r.ptr != value.data() + value.size()) {
    return "expected an integer in [0, 2^64), got '" + echo_input(value) + "'";
  }
  return "";
}

}  // namespace

void check_option_values(CLI::App& app) {
  for (CLI::Option* option : app.get_options()) {
    if (option->get_type_size() == 0) continue;  // a flag
    const std::string type = option->get_type_name();
    option->check(CLI::Validator(check_nonempty, ""));
    if (type.starts_with("FLOAT")) option->check(CLI::Validator(check_number, ""));
    if (type.starts_with("UINT")) option->check(CLI::Validator(check_unsigned, ""));
  }
  for (CLI::App* sub : app.get_subcommands({})) check_option_values(*sub);
}

void reject_unused(const CLI::Option* option, bool applies, const std::string& when) {
  if (option != nullptr && option->count() > 0 && !applies) {
    throw InvalidArgument(option->get_name() + " applies only to " + when + " (it would be ignored here)");
  }
}

void require_finite(const MatrixCRef& values, const std::vector<std::string>& columns, const std::string& what,
                    const std::string& cause) {
  for (Index j = 0; j < values.cols(); ++j) {
    for (Index i = 0; i < values.rows(); ++i) {
      if (std::isfinite(values(i, j))) continue;
      const std::string name = j < static_cast<Index>(columns.size()) ? columns[static_cast<std::size_t>(j)]
                                                                      : "column " + std::to_string(j + 1);
      throw std::runtime_error(what + " are not finite (" + name + " in row " + std::to_string(i + 1) + " is " +
                               format_value(values(i, j)) + "): " + cause);
    }
  }
}

void require_finite_errors(const ErrorSummary& e, bool with_mse) {
  for (Index j = 0; j < e.rms.size(); ++j) {
    const char* bad = !std::isfinite(e.peak[j])          ? "the peak error"
                      : !std::isfinite(e.rms[j])         ? "the RMS"
                      : with_mse && !std::isfinite(e.mse[j]) ? "the MSE"
                      : std::isinf(e.nmse[j])            ? "the nMSE"
                                                         : nullptr;
    if (bad == nullptr) continue;
    throw std::runtime_error(std::string(bad) + " of tau" + std::to_string(j + 1) +
                             " overflows a double (errors of magnitude " + format_value(e.peak[j]) +
                             "): the predictions or the torques are too large in magnitude");
  }
}

std::string nmse_text(double nmse) {
  if (std::isnan(nmse)) return "n/a (constant target)";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6e", nmse);
  return buffer;
}

std::string short_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", value);
  return buffer;
}

}  // namespace dynkern::cli
