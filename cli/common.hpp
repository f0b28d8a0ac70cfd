#pragma once
// Helpers shared by the sub-commands: option parsing and checks, timing.

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace dynkern::cli {

/// Parses "a,b,c" into numbers; throws InvalidArgument naming `option`.
std::vector<double> parse_number_list(const std::string& option, const std::string& text);
/// Parses "1,3" into integers; throws InvalidArgument naming `option`.
std::vector<int> parse_int_list(const std::string& option, const std::string& text);

/// Throws InvalidArgument "<option>: expected a finite value > 0, got v" unless v > 0.
void require_positive(const std::string& option, double value);
/// Throws unless v is finite and >= 0.
void require_non_negative(const std::string& option, double value);
/// Throws unless lo <= v <= hi.
void require_in_range(const std::string& option, double value, double lo, double hi);

/// Runs the library's validation `check` (before any data are read) and
/// rethrows its `InvalidArgument` with the library's parameter name replaced
/// by the command's flag ("sigma: expected ..." → "--sigma: expected ...")
/// for the parameters that are flags of every command with the same name.
void validate_flags(const std::function<void()>& check);

/// Applies --threads (0 = all cores).
void apply_threads(int threads);

/// Wall-clock stopwatch.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

/// Formats a double compactly for terminal output (%.4g).
std::string short_number(double value);

}  // namespace dynkern::cli
