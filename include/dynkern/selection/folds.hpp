#pragma once
/// \file
/// Deterministic k-fold partitions.

#include <cstdint>
#include <vector>

#include "dynkern/core/types.hpp"

namespace dynkern {

/// The fold (0 … folds−1) of each of n samples: a random permutation from
/// `Rng(seed)` dealt round-robin, so fold sizes differ by at most one and the
/// partition depends only on (n, folds, seed). Throws `InvalidArgument`
/// unless 2 ≤ folds ≤ n.
std::vector<int> kfold_assignment(Index n, int folds, std::uint64_t seed);

/// The fold of each of n samples in file order: K blocks of consecutive
/// samples, fold f = [⌊f·n/K⌋, ⌊(f+1)·n/K⌋) (sizes differ by at most one).
/// Throws `InvalidArgument` unless 2 ≤ folds ≤ n.
std::vector<int> contiguous_folds(Index n, int folds);

/// Indices of the samples in fold `fold` (`in_fold` true) or outside it, ascending.
std::vector<Index> fold_indices(const std::vector<int>& assignment, int fold, bool in_fold);

}  // namespace dynkern
