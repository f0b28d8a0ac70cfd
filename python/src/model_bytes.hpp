#pragma once
// The bytes of a model file held in memory (pickling, `Model.to_bytes`).

#include <string>

#include "dynkern/model/model.hpp"

namespace dynkern::python {

/// Exactly the bytes `save_model` writes for `model`. The library has no
/// in-memory writer yet, so this saves into a private temporary directory
/// and reads the file back (O(model size)). Throws `IoError` when the
/// temporary directory is not writable.
std::string model_bytes(const Model& model);

}  // namespace dynkern::python
