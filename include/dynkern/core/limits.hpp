#pragma once
/// \file
/// The limits every entry point of dynkern enforces (docs/guide.md, "Limits").
/// One constant per limit, so that a file one part of dynkern writes is one
/// every other part can read.

#include <cstddef>

namespace dynkern {

/// The largest number of joints N of a data set, robot or model. Enforced
/// where data enter: the data-set CSV reader (header), the robot JSON
/// reader (`links`), `dynkern simulate --dof` and the model reader.
inline constexpr int kMaxJoints = 1000;

/// The deepest nesting of arrays and objects the JSON readers (robot files,
/// the model description) accept; deeper text is refused before it is parsed.
inline constexpr int kMaxJsonDepth = 64;

/// The longest piece of input (a CSV field, an option value) an error message
/// echoes; longer ones are cut and end in "…" (see `echo_input`).
inline constexpr std::size_t kMaxEchoedChars = 80;

/// The largest thread count `start_threads` (the command line's `--threads`)
/// accepts.
inline constexpr int kMaxThreads = 1024;

}  // namespace dynkern
