#pragma once
// The two layouts of data files in the commands (docs/guide.md, "Data files"):
// a robot's q, qd, qdd [, tau] columns, or general data x1..xd [, y1..yk]
// for the rbf kernel (SPEC §9): the names of output columns and the checks
// that a data file suits a kernel or a model.

#include <string>
#include <vector>

#include "dynkern/io/csv.hpp"
#include "dynkern/model/model.hpp"

namespace dynkern::cli {

/// The name of output column `j` (0-based): "tau<j+1>", or "y<j+1>" on general data.
std::string output_column(bool general, int j);

/// The header of a file of predictions by `model`: tau1..tauN, or y1..yk.
std::vector<std::string> output_header(const Model& model);

/// Throws `InvalidArgument` (one line, naming the file) when `--kernel` cannot
/// fit the layout of `train`: pol, rbfs and mkl, and `--ignore-q`, need the
/// robot layout.
void check_kernel_fits_layout(const Dataset& train, const std::string& kernel, bool ignore_q, const std::string& path);

/// Throws `DataError` (one line, naming both files) unless the inputs (and
/// outputs, when present) of `data` have the shape `model` was fitted on.
void check_data_fits_model(const Model& model, const Dataset& data, const std::string& data_path,
                           const std::string& model_path);

}  // namespace dynkern::cli
