#pragma once
// Helpers shared by the sub-commands: option parsing and checks, timing.

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "dynkern/core/metrics.hpp"
#include "dynkern/core/types.hpp"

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

/// Applies --threads (0 = all cores): checks 0 <= threads <= kMaxThreads and
/// starts the threads now (`start_threads`), so that a count the system
/// cannot provide fails here with a message, not in libgomp mid-run.
void apply_threads(int threads);

/// Checks the values of every option of `app` and its sub-commands as they
/// are parsed, the same way for every command: a value given must not be
/// empty (`--sigma-grid ""` is an error, not the default); a number (FLOAT
/// option) must not underflow or overflow (`1e-400`, `1e400`: see
/// `parse_number`); an unsigned integer (UINT: the seeds) must be digits only
/// and fit in 64 bits (CLI11 alone reads `-1` as 2^64 - 1). Call it once,
/// after every command has added its options.
void check_option_values(CLI::App& app);

/// Throws InvalidArgument "<option> applies only to <when>" when `option`
/// was given but does not apply (e.g. --delta with a kernel other than mkl):
/// dynkern rejects an option that would be ignored rather than ignore it.
void reject_unused(const CLI::Option* option, bool applies, const std::string& when);

/// Throws std::runtime_error naming the first non-finite entry of `values`
/// ("<what> are not finite (tau2 in row 17 is inf): <cause>") unless all
/// are finite; `columns` names the columns.
void require_finite(const MatrixCRef& values, const std::vector<std::string>& columns, const std::string& what,
                    const std::string& cause);

/// Throws std::runtime_error unless every error measure that `prediction
/// errors` reports is finite (the mse too when `with_mse`, for a metrics
/// file); names the joint and the measure. An undefined nMSE (constant
/// target) is not an error: it is printed "n/a (constant target)".
void require_finite_errors(const ErrorSummary& e, bool with_mse);

/// An nMSE for printing: "%.6e", or "n/a (constant target)" when undefined.
std::string nmse_text(double nmse);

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
