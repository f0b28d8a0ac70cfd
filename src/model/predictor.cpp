#include "dynkern/model/predictor.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "model/part_traits.hpp"

namespace dynkern {

Predictor::Predictor(const Model& model) {
  Model checked = model;
  checked.finalize();  // validates the structure (throws InvalidArgument)
  dof_ = checked.dof;
  divisor_ = checked.input.divisor;
  offset_ = checked.target.offset;
  scale_ = checked.target.scale;
  inputs_ = checked.input_count();
  x_ = Vector::Zero(inputs_);
  f_ = Vector::Zero(dof_);
  for (const ModelPart& part : checked.parts) {
    parts_.push_back(detail::visit_part(part, [](const auto& p, auto traits) { return decltype(traits)::predictor(p); }));
  }
  bytes_ = static_cast<std::size_t>(divisor_.size() + offset_.size() + scale_.size() + x_.size() + f_.size()) *
           sizeof(double);
  for (const auto& p : parts_) {
    centres_ += p->centres();
    features_ += p->features();
    samples_ += p->samples();
    bytes_ += p->memory_bytes();
  }
}

Predictor::~Predictor() = default;
Predictor::Predictor(Predictor&&) noexcept = default;
Predictor& Predictor::operator=(Predictor&&) noexcept = default;

Status Predictor::predict(const double* x, double* tau) noexcept {
  if (x == nullptr || tau == nullptr || parts_.empty()) return Status::InvalidInput;
  const Index n = inputs_;
  for (Index c = 0; c < n; ++c) {
    if (!std::isfinite(x[c])) return Status::InvalidInput;
  }
  // The model's input scaling (a division, as InputScaling::apply).
  if (divisor_.size() == n) {
    for (Index c = 0; c < n; ++c) x_[c] = x[c] / divisor_[c];
  } else {
    for (Index c = 0; c < n; ++c) x_[c] = x[c];
  }
  // Scaled inputs can overflow only through a divisor < 1; check again.
  for (Index c = 0; c < n; ++c) {
    if (!std::isfinite(x_[c])) return Status::NumericalIssue;
  }
  f_.setZero();
  for (const auto& part : parts_) part->evaluate(x_.data(), f_.data());
  if (offset_.size() == dof_) {
    for (int j = 0; j < dof_; ++j) f_[j] = f_[j] * scale_[j] + offset_[j];
  }
  for (int j = 0; j < dof_; ++j) {
    if (!std::isfinite(f_[j])) return Status::NumericalIssue;
  }
  for (int j = 0; j < dof_; ++j) tau[j] = f_[j];
  return Status::Successful;
}

Status Predictor::predict(std::span<const double> x, std::span<double> tau) noexcept {
  if (static_cast<Index>(x.size()) != input_size() || static_cast<Index>(tau.size()) != dof_) {
    return Status::InvalidInput;
  }
  return predict(x.data(), tau.data());
}

}  // namespace dynkern
