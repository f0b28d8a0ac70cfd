#include "dynkern/kernels/point_set.hpp"

#include <algorithm>
#include <string>

#include "dynkern/core/error.hpp"

namespace dynkern {

JointSelection::JointSelection(int dof) : JointSelection(dof, {}) {}

JointSelection::JointSelection(int dof, std::vector<int> ignored) : dof_(dof), ignored_(std::move(ignored)) {
  if (dof < 0) throw_invalid("dof", ">= 0", std::to_string(dof));
  std::sort(ignored_.begin(), ignored_.end());
  for (std::size_t k = 0; k < ignored_.size(); ++k) {
    const int j = ignored_[k];
    if (j < 1 || j > dof) {
      throw_invalid("ignore_q", "joint indices in [1, " + std::to_string(dof) + "]", std::to_string(j));
    }
    if (k > 0 && ignored_[k - 1] == j) throw_invalid("ignore_q", "distinct joints", "joint " + std::to_string(j) + " twice");
  }
  for (int i = 0; i < dof; ++i) {
    if (!std::binary_search(ignored_.begin(), ignored_.end(), i + 1)) active_.push_back(i);
  }
}

}  // namespace dynkern
