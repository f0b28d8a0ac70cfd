#pragma once
/// \file
/// Rows of one data set that also occur in another — e.g. test rows that
/// duplicate training rows (half of the IAS SARCOS test set does, see
/// docs/real-data.md), so that errors can be reported on the rest.

#include <vector>

#include "dynkern/io/csv.hpp"

namespace dynkern {

/// For every row i of `data`: whether some row of `reference` has the same
/// inputs and — when both data sets have torques — the same torques, value
/// for value (`==` on doubles: −0 equals +0, a row holding a NaN is never
/// found). Both must have the same
/// N. Expected O(n + m) time (hash of each row), O(m) extra memory.
/// Throws `InvalidArgument` when N differs, or when exactly one of the two
/// data sets has torques (the comparison would be ambiguous).
std::vector<bool> rows_found_in(const Dataset& data, const Dataset& reference);

/// The rows `indices` (0-based, in that order) of `data`, torques included.
/// Throws `InvalidArgument` for an index outside [0, n).
Dataset select_rows(const Dataset& data, const std::vector<Index>& indices);

}  // namespace dynkern
