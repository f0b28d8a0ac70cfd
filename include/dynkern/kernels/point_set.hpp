#pragma once
/// \file
/// Per-sample features shared by all kernels, and the joint selection that
/// decides which joint angles a kernel looks at.

#include <vector>

#include "dynkern/core/types.hpp"

namespace dynkern {

/// The per-sample quantities a kernel needs, computed once per sample by the
/// kernel's `prepare` (cos q, sin q, velocities, accelerations, ...), never per
/// kernel entry. Stored n × d column-major so that one feature of a block of
/// samples is contiguous: kernel tiles vectorise over samples.
struct PointSet {
  Matrix features;  ///< n × d; the layout is the preparing kernel's own (docs/kernels.md)
  /// Number of samples n.
  Index size() const { return features.rows(); }
};

/// Which joint angles q_i a kernel uses (SPEC §2, "base-joint symmetry"):
/// all by default; ignored joints are dropped from the angle part of the
/// kernel (pol/mkl: their factors of k_σ; rbf: their q columns; rbfs: their
/// cos/sin features). Velocities and accelerations are always used.
class JointSelection {
 public:
  /// All `dof` joint angles used.
  explicit JointSelection(int dof = 0);
  /// `ignored` holds 1-based joint indices, each in [1, dof], no repeats;
  /// throws `InvalidArgument` otherwise.
  JointSelection(int dof, std::vector<int> ignored);

  /// Robot degrees of freedom N.
  int dof() const { return dof_; }
  /// 1-based ignored joint indices, ascending.
  const std::vector<int>& ignored() const { return ignored_; }
  /// 0-based indices of the joints whose angle is used, ascending.
  const std::vector<int>& active() const { return active_; }
  /// N_a, the number of joints whose angle is used.
  int active_count() const { return static_cast<int>(active_.size()); }

  /// Same dof and same ignored joints.
  bool operator==(const JointSelection& other) const = default;

 private:
  int dof_ = 0;
  std::vector<int> ignored_;
  std::vector<int> active_;
};

}  // namespace dynkern
