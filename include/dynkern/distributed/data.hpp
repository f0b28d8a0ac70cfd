#pragma once
/// \file
/// Data sets spread over the processes of a communicator (docs/distributed.md,
/// "Data"): every rank reads and writes only its own rows.
///
/// Two file formats, chosen by the file name:
/// - CSV (dynkern/io/csv.hpp): every rank reads the header and its own byte
///   range of the rest of the file, from the first line that starts in the
///   range to the last one; errors name the file, the file's line number and
///   the column, whichever rank found them.
/// - HDF5 (`.h5`, `.hdf5`; builds with DYNKERN_MPI): datasets `q`, `qd`,
///   `qdd` and, optionally, `tau`, each n × N (row i = sample i), any
///   numeric type (read as double). Under MPI the file is read and written
///   with collective parallel I/O (MPI-IO); rank r holds the even split's
///   rows [⌊r·n/P⌋, ⌊(r+1)·n/P⌋).

#include <string>
#include <vector>

#include "dynkern/distributed/communicator.hpp"
#include "dynkern/io/csv.hpp"

namespace dynkern::distributed {

/// One rank's rows of a data set, and where they sit in the whole set.
struct LocalDataset {
  Dataset data;    ///< this rank's rows (possibly none; N and the tau columns as in the file)
  Partition rows;  ///< global rows [rows.first, rows.first + rows.count) of rows.total
};

/// True when `path` names an HDF5 file (ends in ".h5" or ".hdf5").
bool is_hdf5_path(const std::string& path);

/// Collective: reads this rank's rows of the data set in `path` (CSV or
/// HDF5, by name), requiring, accepting or rejecting tau as
/// `read_dataset_csv` does. With one process the result holds the same
/// values as `read_dataset_csv` (CSV) or the whole HDF5 file. Throws (agreed
/// on every rank): `IoError` when the file cannot be read, `DataError` for
/// malformed content, e.g. "train.csv:17: column 'qd3': not a number ('abc')"
/// or "train.h5: dataset 'qd', row 16, column 3: NaN is not allowed" (rows
/// and columns of HDF5 datasets 0-based), and an empty set.
LocalDataset read_dataset(const Communicator& comm, const std::string& path, TauColumns tau = TauColumns::Optional);

/// Collective: writes the rows of every rank, in rank order, as one data set
/// (CSV or HDF5 by the name of `path`; the canonical column order, tau when
/// the data have it). Every rank must pass the same N and tau presence.
/// Atomic: a temporary file beside `path`, renamed by rank 0 once every rank
/// has written; nothing is left behind on failure (agreed on every rank).
void write_dataset(const Communicator& comm, const std::string& path, const Dataset& local);

/// Collective: writes every rank's rows of `local` (in rank order) under
/// `header` as one CSV file, 17 significant digits, atomically — the same
/// bytes as `write_csv` of the concatenated rows. Under MPI the ranks write
/// their own byte ranges of the file (MPI-IO).
void write_csv(const Communicator& comm, const std::string& path, const std::vector<std::string>& header,
               const MatrixCRef& local);

}  // namespace dynkern::distributed
