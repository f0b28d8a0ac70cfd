#pragma once
// The error agreement's wire format (private): an exception is sent between
// ranks as its kind and its one-line message, and rebuilt on every rank as
// the same kind marked `AgreedError` (dynkern/distributed/communicator.hpp).

#include <exception>
#include <string>

namespace dynkern::distributed::detail {

/// The kinds of error the agreement preserves (dynkern's, then std's).
enum class ErrorKind : int { Data = 0, Invalid = 1, Io = 2, StdInvalid = 3, Runtime = 4 };

/// The kind and message of `error` (not null): what `throw_agreed` rebuilds.
void describe(const std::exception_ptr& error, ErrorKind& kind, std::string& message);

/// Throws the error of kind `kind` with `message`, marked as agreed and as
/// coming from rank `origin`.
[[noreturn]] void throw_agreed(ErrorKind kind, const std::string& message, int origin);

}  // namespace dynkern::distributed::detail
