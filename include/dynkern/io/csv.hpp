#pragma once
/// \file
/// The data-set CSV format (see docs/guide.md, "Data files").
///
/// A header row names the columns `q1..qN`, `qd1..qdN`, `qdd1..qddN` and,
/// for training or evaluation data, `tau1..tauN`; N is read from the header.
/// Columns may come in any order; missing, extra, duplicated or misnamed
/// columns are errors. Every value must be a finite number.

#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "dynkern/core/types.hpp"

namespace dynkern {

/// Samples of an N-joint robot: inputs x = (q, q̇, q̈) and, optionally,
/// torques — or, on general data (SPEC §9; `dof` = 0), n rows of d inputs
/// x1..xd and k outputs y1..yk, for the rbf kernel.
struct Dataset {
  int dof = 0;  ///< N, the number of joints; 0 on general data
  Matrix X;     ///< n × 3N: columns q1..qN, qd1..qdN, qdd1..qddN (rad, rad/s, rad/s²); general: n × d
  Matrix tau;   ///< n × N joint torques, or 0 × 0 when the file has none; general: n × k outputs

  Index size() const { return X.rows(); }
  bool has_tau() const { return tau.cols() > 0; }
  /// Whether the rows are general data (x1..xd, y1..yk) rather than a robot's.
  bool general() const { return dof == 0; }
  /// The number of outputs: N, or k on general data.
  int outputs() const { return general() ? static_cast<int>(tau.cols()) : dof; }
};

/// Whether `read_dataset_csv` requires, accepts or rejects the tau columns.
enum class TauColumns { Required, Optional };

/// Reads a data-set CSV. Parsing runs in parallel over lines; an error names
/// the file, the line number (1-based, the header is line 1) and the column.
/// Throws `IoError` when the file cannot be read and `DataError` for any
/// malformed content (including an empty file or one with only a header).
Dataset read_dataset_csv(const std::string& path, TauColumns tau = TauColumns::Optional);

/// As `read_dataset_csv` on CSV text held in memory; `source` names it in
/// error messages (in place of the file name).
Dataset parse_dataset_csv(std::string_view text, std::string_view source, TauColumns tau = TauColumns::Optional);

/// The canonical header of a data set with `dof` joints.
std::vector<std::string> dataset_header(int dof, bool with_tau);

/// Writes a data set (with tau when present) in the canonical column order,
/// 17 significant digits, atomically (`AtomicOutputFile`).
void write_dataset_csv(const std::string& path, const Dataset& data);

/// As above, to a stream: e.g. an `AtomicOutputFile` that the caller commits
/// together with its other outputs (`commit_all`).
void write_dataset_csv(std::ostream& out, const Dataset& data);

/// Writes a matrix under the given header, 17 significant digits, atomically.
/// Throws `InvalidArgument` when the header size differs from the column count.
void write_csv(const std::string& path, const std::vector<std::string>& header,
               const MatrixCRef& values);

/// As above, to a stream (the caller checks the stream and commits).
void write_csv(std::ostream& out, const std::vector<std::string>& header, const MatrixCRef& values);

}  // namespace dynkern
