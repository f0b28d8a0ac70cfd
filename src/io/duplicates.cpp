#include "dynkern/io/duplicates.hpp"

#include <cstdint>
#include <cstring>
#include <string>
#include <unordered_map>

#include "dynkern/core/error.hpp"

namespace dynkern {

namespace {

// Bit pattern of v with −0 mapped to +0, so that values equal under == hash equally.
std::uint64_t bits_of(double v) {
  if (v == 0.0) v = 0.0;
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  // splitmix64 finaliser of the running combination.
  h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ULL;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebULL;
  h ^= h >> 31;
  return h;
}

std::uint64_t row_hash(const Dataset& d, Index i, bool with_tau) {
  std::uint64_t h = 0;
  for (Index c = 0; c < d.X.cols(); ++c) h = mix(h, bits_of(d.X(i, c)));
  if (with_tau) {
    for (Index c = 0; c < d.tau.cols(); ++c) h = mix(h, bits_of(d.tau(i, c)));
  }
  return h;
}

bool rows_equal(const Dataset& a, Index i, const Dataset& b, Index k, bool with_tau) {
  for (Index c = 0; c < a.X.cols(); ++c) {
    if (!(a.X(i, c) == b.X(k, c))) return false;
  }
  if (with_tau) {
    for (Index c = 0; c < a.tau.cols(); ++c) {
      if (!(a.tau(i, c) == b.tau(k, c))) return false;
    }
  }
  return true;
}

}  // namespace

std::vector<bool> rows_found_in(const Dataset& data, const Dataset& reference) {
  if (data.dof != reference.dof || data.X.cols() != reference.X.cols()) {
    throw_invalid("reference data set", "N = " + std::to_string(data.dof) + " joints (as the data)",
                  "N = " + std::to_string(reference.dof));
  }
  if (data.has_tau() != reference.has_tau()) {
    throw_invalid("torque columns", "present in both data sets or in neither",
                  data.has_tau() ? "only in the data" : "only in the reference");
  }
  const bool with_tau = data.has_tau();
  std::unordered_multimap<std::uint64_t, Index> index;
  index.reserve(static_cast<std::size_t>(reference.size()));
  for (Index k = 0; k < reference.size(); ++k) index.emplace(row_hash(reference, k, with_tau), k);
  std::vector<bool> found(static_cast<std::size_t>(data.size()), false);
  for (Index i = 0; i < data.size(); ++i) {
    const auto range = index.equal_range(row_hash(data, i, with_tau));
    for (auto it = range.first; it != range.second; ++it) {
      if (rows_equal(data, i, reference, it->second, with_tau)) {
        found[static_cast<std::size_t>(i)] = true;
        break;
      }
    }
  }
  return found;
}

Dataset select_rows(const Dataset& data, const std::vector<Index>& indices) {
  Dataset out;
  out.dof = data.dof;
  out.X.resize(static_cast<Index>(indices.size()), data.X.cols());
  if (data.has_tau()) out.tau.resize(static_cast<Index>(indices.size()), data.tau.cols());
  for (std::size_t r = 0; r < indices.size(); ++r) {
    const Index i = indices[r];
    if (i < 0 || i >= data.size()) {
      throw_invalid("row index", "in [0, " + std::to_string(data.size()) + ")", std::to_string(i));
    }
    out.X.row(static_cast<Index>(r)) = data.X.row(i);
    if (data.has_tau()) out.tau.row(static_cast<Index>(r)) = data.tau.row(i);
  }
  return out;
}

}  // namespace dynkern
