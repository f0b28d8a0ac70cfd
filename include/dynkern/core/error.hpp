#pragma once
/// \file
/// Error reporting conventions of dynkern.
///
/// - Invalid input (a parameter out of range, a malformed file, mismatched
///   sizes) throws an exception deriving from `std::invalid_argument` whose
///   message names the parameter, what was expected and what was received.
/// - A file that cannot be opened, read or written throws `IoError`.
/// - A numerical outcome (a matrix that is not positive definite, an iteration
///   that did not converge) is a `Status` the caller reads; the library never
///   aborts or exits.

#include <stdexcept>
#include <string>
#include <string_view>

namespace dynkern {

/// Invalid input: a parameter outside its domain or inconsistent sizes.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Invalid content of an input file (CSV, model, robot file); the message
/// names the file and, where it applies, the line and the column.
class DataError : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

/// A file that cannot be opened, read, written or renamed.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws `InvalidArgument` with the message
/// "<parameter>: expected <expected>, got <got>".
[[noreturn]] void throw_invalid(std::string_view parameter, std::string_view expected,
                                std::string_view got);

/// Formats a double for an error message (shortest round-trip form).
std::string format_value(double value);

/// The `validate()` of an options type with `bool is_valid(std::string* why)`:
/// throws `InvalidArgument` with the reason unless the options are valid.
template <class Options>
void throw_unless_valid(const Options& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InvalidArgument(why);
}

/// Outcome of a numerical computation (the Eigen/Spectra convention).
enum class Status {
  Successful,           ///< the computation finished and its result is usable
  NotComputed,          ///< nothing has been computed yet
  NotPositiveDefinite,  ///< a Cholesky factorization met a non-positive pivot
  NotConverging,        ///< an iterative method did not reach its tolerance
  NumericalIssue,       ///< NaN/Inf or another breakdown
  InvalidInput,         ///< a `noexcept` call's input was unusable (wrong size, NaN or Inf): nothing computed
};

/// A short English name of a status ("not positive definite").
const char* to_string(Status status);

}  // namespace dynkern
