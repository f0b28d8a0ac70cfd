#pragma once
// Helpers of the distributed tests: a directory every rank sees, this
// rank's rows of a whole data set, bitwise and relative comparisons.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "dynkern/distributed/communicator.hpp"
#include "support/temp_dir.hpp"

namespace dynkern::testing {

inline const distributed::Communicator& world() { return distributed::world(); }

/// A temporary directory created by rank 0, its path known to every rank,
/// removed by rank 0 at the end.
class SharedDir {
 public:
  SharedDir() {
    std::string path;
    if (world().rank() == 0) {
      dir_ = std::make_unique<TempDir>();
      path = dir_->path().string();
    }
    std::int64_t length = static_cast<std::int64_t>(path.size());
    world().broadcast(&length, sizeof length, 0);
    path.resize(static_cast<std::size_t>(length));
    world().broadcast(path.data(), path.size(), 0);
    path_ = path;
  }
  ~SharedDir() { world().barrier(); }  // every rank done with the files before rank 0 removes them
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::unique_ptr<TempDir> dir_;
  std::string path_;
};

/// Rows [p.first, p.first + p.count) of a matrix.
inline Matrix rows_of(const Matrix& m, const distributed::Partition& p) { return m.middleRows(p.first, p.count); }

/// Bitwise equality of two matrices (same shape, same bits).
inline bool same_bits(const Matrix& a, const Matrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  // (memcmp's pointers must not be null, even for 0 bytes: an empty matrix has none.)
  return a.size() == 0 || std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(double)) == 0;
}

/// ‖a − b‖_F / ‖b‖_F (0 when both are zero).
inline double relative(const Matrix& a, const Matrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return INFINITY;
  const double nb = b.norm();
  return nb == 0.0 ? a.norm() : (a - b).norm() / nb;
}

/// An uneven partition of n rows: rank 0 holds none (when P > 1), the rest
/// share the rows with rank r holding about r times as many as rank 1.
inline distributed::Partition uneven_partition(Index n) {
  const int p = world().size();
  if (p == 1) return distributed::Partition{&world(), 0, n, n};
  Index weights = 0;
  for (int r = 1; r < p; ++r) weights += r;
  std::vector<Index> first(static_cast<std::size_t>(p + 1), 0);
  for (int r = 1; r < p; ++r) first[static_cast<std::size_t>(r + 1)] = first[static_cast<std::size_t>(r)] + n * r / weights;
  first[static_cast<std::size_t>(p)] = n;
  const auto me = static_cast<std::size_t>(world().rank());
  return distributed::Partition{&world(), first[me], first[me + 1] - first[me], n};
}

}  // namespace dynkern::testing
