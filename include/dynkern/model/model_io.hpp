#pragma once
/// \file
/// The model file (`.dkm`), format documented in docs/model-format.md.
///
/// A fixed header (magic, format version, byte-order mark, payload size,
/// FNV-1a 64 checksum of the payload) followed by the payload: a JSON
/// description and the binary arrays it refers to.

#include <string>

#include "dynkern/model/model.hpp"

namespace dynkern {

/// The format version this build writes; it reads every version up to it.
inline constexpr unsigned kModelFormatVersion = 1;

/// Writes `model` atomically (temporary file + rename). Throws `IoError`.
void save_model(const std::string& path, const Model& model);

/// Reads and validates a model file. Throws `IoError` when the file cannot
/// be read and `DataError` when it is not a dynkern model, comes from a
/// machine of another byte order or a newer format, is truncated, or fails
/// its checksum or structural checks.
Model load_model(const std::string& path);

}  // namespace dynkern
