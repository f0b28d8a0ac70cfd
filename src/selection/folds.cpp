#include "dynkern/selection/folds.hpp"

#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"

namespace dynkern {

std::vector<int> kfold_assignment(Index n, int folds, std::uint64_t seed) {
  if (folds < 2 || static_cast<Index>(folds) > n) {
    throw_invalid("folds", "an integer in [2, n = " + std::to_string(n) + "]", std::to_string(folds));
  }
  Rng rng(seed);
  const std::vector<Index> perm = random_permutation(n, rng);
  std::vector<int> fold(static_cast<std::size_t>(n));
  for (Index r = 0; r < n; ++r) fold[static_cast<std::size_t>(perm[static_cast<std::size_t>(r)])] = static_cast<int>(r % folds);
  return fold;
}

std::vector<int> contiguous_folds(Index n, int folds) {
  if (folds < 2 || static_cast<Index>(folds) > n) {
    throw_invalid("folds", "an integer in [2, n = " + std::to_string(n) + "]", std::to_string(folds));
  }
  std::vector<int> fold(static_cast<std::size_t>(n));
  for (int f = 0; f < folds; ++f) {
    const Index begin = n * f / folds;
    const Index end = n * (f + 1) / folds;
    for (Index i = begin; i < end; ++i) fold[static_cast<std::size_t>(i)] = f;
  }
  return fold;
}

std::vector<Index> fold_indices(const std::vector<int>& assignment, int fold, bool in_fold) {
  std::vector<Index> idx;
  for (std::size_t i = 0; i < assignment.size(); ++i) {
    if ((assignment[i] == fold) == in_fold) idx.push_back(static_cast<Index>(i));
  }
  return idx;
}

}  // namespace dynkern
