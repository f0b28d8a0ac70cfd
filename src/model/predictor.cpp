#include "dynkern/model/predictor.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "model/part_traits.hpp"
#include "model/parts/variance.hpp"

namespace dynkern {

Predictor::Predictor(const Model& model, bool with_variance) {
  Model checked = model;
  checked.finalize();  // validates the structure (throws InvalidArgument)
  dof_ = checked.dof;
  divisor_ = checked.input.divisor;
  offset_ = checked.target.offset;
  scale_ = checked.target.scale;
  inputs_ = checked.input_count();
  x_ = Vector::Zero(inputs_);
  f_ = Vector::Zero(dof_);
  const bool variance = with_variance && checked.has_variance();
  // Kernel parts first: their variance assigns a joint's entry, an additive
  // part's (the rigid-body mean) adds to it, as in Model::predict_with_std.
  for (const bool additive : {false, true}) {
    for (const ModelPart& part : checked.parts) {
      detail::visit_part(part, [&](const auto& p, auto traits) {
        if (decltype(traits)::additive == additive) parts_.push_back(decltype(traits)::predictor(p, variance));
      });
    }
  }
  variance_ = variance;
  for (const auto& p : parts_) variance_ = variance_ && p->has_variance();
  if (variance_) {
    latent_ = Vector::Zero(dof_);
    prior_ = Vector::Zero(dof_);
    noise_ = checked.noise_variance();
  }
  bytes_ = static_cast<std::size_t>(divisor_.size() + offset_.size() + scale_.size() + x_.size() + f_.size() +
                                    latent_.size() + prior_.size() + noise_.size()) *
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

Status Predictor::scale_input(const double* x) noexcept {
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
  return Status::Successful;
}

Status Predictor::predict(const double* x, double* tau) noexcept {
  if (x == nullptr || tau == nullptr || parts_.empty()) return Status::InvalidInput;
  if (const Status st = scale_input(x); st != Status::Successful) return st;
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

Status Predictor::predict(const double* x, double* tau, double* std, Uncertainty kind) noexcept {
  if (x == nullptr || tau == nullptr || std == nullptr || parts_.empty()) return Status::InvalidInput;
  if (!variance_) return Status::NotComputed;
  if (const Status st = scale_input(x); st != Status::Successful) return st;
  f_.setZero();
  latent_.setZero();
  prior_.setZero();
  for (const auto& part : parts_) {
    part->evaluate(x_.data(), f_.data());
    part->variance(x_.data(), latent_.data(), prior_.data());
  }
  for (int j = 0; j < dof_; ++j) {
    double v = latent_[j];
    if (!detail::clip_latent_variance(v, prior_[j])) return Status::NumericalIssue;
    const double scale2 = offset_.size() == dof_ ? scale_[j] * scale_[j] : 1.0;
    latent_[j] = std::sqrt(scale2 * v + (kind == Uncertainty::Predictive ? noise_[j] : 0.0));
    if (offset_.size() == dof_) f_[j] = f_[j] * scale_[j] + offset_[j];
    if (!std::isfinite(f_[j]) || !std::isfinite(latent_[j])) return Status::NumericalIssue;
  }
  for (int j = 0; j < dof_; ++j) {
    tau[j] = f_[j];
    std[j] = latent_[j];
  }
  return Status::Successful;
}

Status Predictor::predict(std::span<const double> x, std::span<double> tau, std::span<double> std,
                          Uncertainty kind) noexcept {
  if (static_cast<Index>(x.size()) != input_size() || static_cast<Index>(tau.size()) != dof_ ||
      static_cast<Index>(std.size()) != dof_) {
    return Status::InvalidInput;
  }
  return predict(x.data(), tau.data(), std.data(), kind);
}

Status Predictor::predict(std::span<const double> x, std::span<double> tau) noexcept {
  if (static_cast<Index>(x.size()) != input_size() || static_cast<Index>(tau.size()) != dof_) {
    return Status::InvalidInput;
  }
  return predict(x.data(), tau.data());
}

}  // namespace dynkern
