#pragma once
/// \file
/// The model file (`.dkm`), format documented byte by byte in
/// docs/model-format.md.
///
/// A fixed 32-byte header (magic "DYNKERNM", format version, byte-order
/// mark, payload size, FNV-1a 64 checksum of the payload) followed by the
/// payload: a JSON description and the binary arrays it refers to. Format 1
/// is released: later formats keep reading format-1 files (the files of
/// tests/fixtures/ are checked on every build). Format 2 adds, per part, the
/// optional `variance` record (s² per joint and the factors of the predictive
/// variance), and the physics mean (`rigid_body_parts`, docs/model-format.md);
/// a format-1 model loads without them (`Model::has_variance` false).

#include <string>
#include <string_view>

#include "dynkern/model/model.hpp"

namespace dynkern {

/// The format version this build writes; it reads every version from 1 up to it.
inline constexpr unsigned kModelFormatVersion = 2;

/// Writes `model` atomically (temporary file + rename). Throws `IoError`
/// when the file cannot be written. O(model size).
void save_model(const std::string& path, const Model& model);

/// Reads and validates a model file. Throws `IoError` when the file cannot
/// be read, and `DataError` (one line naming the file and the problem) when
/// it is not a dynkern model, comes from a machine of the other byte order
/// or from a newer format, is truncated, fails its checksum, or fails any
/// structural check (types and ranges of every field, array shapes, joint
/// coverage, finite values). Never crashes on malformed input (fuzzed:
/// tests/fuzz/). Memory is bounded by a small multiple of the file size.
Model load_model(const std::string& path);

/// As `load_model` on the bytes of a model file held in memory; `source`
/// names it in error messages.
Model parse_model(std::string_view bytes, std::string_view source = "model");

/// As `parse_model` on the payload alone (the bytes after the 32-byte
/// header) of format `version`, without the header and checksum checks: for
/// tools that have verified them already, and for fuzzing the description
/// parser behind the checksum.
Model parse_model_payload(unsigned version, std::string_view payload, std::string_view source = "model");

}  // namespace dynkern
