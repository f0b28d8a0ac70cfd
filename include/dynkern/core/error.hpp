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

/// A resource the computation needs (memory, address space, threads) is not
/// available. The message says what was asked for, how much it needs and what
/// is available ("the kernel matrix of n = 30000 samples needs 6.7 GiB;
/// available: 3.1 GiB (MemAvailable)"). Thrown before the allocation, so the
/// process has not run out of memory yet.
class ResourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws `InvalidArgument` with the message
/// "<parameter>: expected <expected>, got <got>".
[[noreturn]] void throw_invalid(std::string_view parameter, std::string_view expected,
                                std::string_view got);

/// Formats a double for an error message (shortest round-trip form).
std::string format_value(double value);

/// A piece of input as an error message may echo it: NUL and the other
/// control characters escaped (`\0`, `\x1b`, `\n`), so that the message stays
/// one line and is not cut at a NUL byte, and at most `kMaxEchoedChars` (80)
/// characters of it, followed by "…" when it was longer. O(min(size, 80)).
std::string echo_input(std::string_view text);

/// Outcome of `parse_number`.
enum class NumberParse {
  Ok,          ///< a number (possibly NaN or ±inf when the text spells one)
  NotANumber,  ///< not a decimal number
  Underflow,   ///< a nonzero number smaller in magnitude than the smallest double (1e-400)
  Overflow,    ///< a number larger in magnitude than the largest double (1e400)
};

/// Parses the whole of `text` as a decimal number (an optional leading '+';
/// no spaces) with `std::from_chars`. `value` is written only on `Ok`.
/// Underflow is an error, not a silent 0: dynkern refuses it everywhere
/// (CSV fields and options alike).
NumberParse parse_number(std::string_view text, double& value);

/// The reason for a failed `parse_number`, for an error message:
/// "not a number ('abc')", "'1e-400' underflows (smaller in magnitude than
/// 4.9e-324; write 0)", "'1e400' overflows (larger in magnitude than
/// 1.8e308)"; the text is echoed through `echo_input`.
std::string number_error(NumberParse outcome, std::string_view text);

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
