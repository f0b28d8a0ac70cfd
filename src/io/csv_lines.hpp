#pragma once
// Parsing part of a data-set CSV (private): the header line and a run of the
// file's data lines, for readers that hold only some of the lines (each
// process of a distributed run reads its own byte range of the file:
// src/distributed/data.cpp). The whole-file reader is dynkern/io/csv.hpp.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/io/csv.hpp"

namespace dynkern::detail {

/// Opens `path` read-only and returns its descriptor (the caller closes it)
/// and its size; throws `IoError` ("cannot read 'x': ...") when it cannot be
/// opened or is not a regular file.
int open_regular_file(const std::string& path, std::size_t& size);

/// The error of a data-set file with no header row ("x.csv: empty file
/// (expected a header row ...)"), one wording for every reader.
DataError empty_dataset_file(const std::string& path);

/// The lines of a run of CSV text (a final line without newline counts).
struct CsvLineCount {
  std::size_t lines = 0;     ///< all lines, blank ones included
  std::size_t nonblank = 0;  ///< lines up to and including the last non-blank one
};

/// Counts the lines of `body`. O(size).
CsvLineCount count_csv_lines(std::string_view body);

/// Parses the header line `header` (without its newline; a byte-order mark
/// is skipped) and the first `rows` lines of `body` as data rows, numbering
/// the first of them as file line `first_line` in error messages
/// ("train.csv:17: column 'qd3': not a number ('abc')"). `rows` may be 0:
/// the result then has no rows but the header's N and tau columns. Throws
/// `DataError` as `parse_dataset_csv` does (header errors name line 1); the
/// caller checks for an empty file and for a file without data rows.
Dataset parse_dataset_csv_lines(std::string_view header, std::string_view body, std::size_t rows,
                                std::size_t first_line, std::string_view source, TauColumns tau);

/// The header line of `write_csv`: the names joined by commas, and a newline.
std::string csv_header_line(const std::vector<std::string>& header);

/// Appends rows [r0, r1) of `values` as `write_csv` formats them (17
/// significant digits, comma-separated, one line each) to `out`.
void append_csv_rows(const MatrixCRef& values, Index r0, Index r1, std::string& out);

}  // namespace dynkern::detail
