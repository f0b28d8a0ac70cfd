#pragma once
// Private helpers of the model file (src/model/model_io.cpp and the part
// files src/model/parts/*.cpp): the array section and type-checked field
// readers. Every field is read through these, which check its JSON type and
// range before converting (nlohmann's get<int>() of 1e300 would be undefined
// behaviour) and name the field in the error: "parts[0].kernel.sigma:
// expected a number, got string".

#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dynkern/core/limits.hpp"
#include "dynkern/core/types.hpp"
#include "dynkern/kernels/kernel.hpp"

namespace dynkern::detail {

using json = nlohmann::json;

/// Largest N a model file may declare: the limit of the data readers (core/limits.hpp).
inline constexpr int kMaxModelDof = kMaxJoints;
/// Largest input width d a model of general data may declare.
inline constexpr int kMaxModelInputs = 100000;

/// Arrays are appended to `blob` (8-byte aligned) and referenced by index.
struct ArrayWriter {
  json table = json::array();
  std::string blob;
  int add(const Matrix& m) {
    const std::size_t offset = blob.size();
    if (m.size() > 0) blob.append(reinterpret_cast<const char*>(m.data()), static_cast<std::size_t>(m.size()) * sizeof(double));
    table.push_back({{"rows", m.rows()}, {"cols", m.cols()}, {"offset", offset}});
    return static_cast<int>(table.size()) - 1;
  }
  int add(const Vector& v) { return add(Matrix(v)); }
};


// The array section of a payload and its table.
struct ArrayReader {
  const json& table;
  const char* data;
  std::size_t size;

  /// The array referenced by `ref` (an index into the table), its shape
  /// checked against the payload before anything is allocated.
  Matrix read(const json& ref, const std::string& field) const;
  /// A vector of exactly `n` values (an n × 1 array).
  Vector read_vector(const json& ref, const std::string& field, Index n) const;
};

/// Throws `DataError` "<field>: expected <expected>, got <type [value]>".
[[noreturn]] void bad_field(const std::string& field, const std::string& expected, const json& got);
/// obj[key], which must exist (obj an object).
const json& member(const json& obj, const std::string& field, const char* key);
/// An integer in [lo, hi].
std::int64_t get_int(const json& v, const std::string& field, std::int64_t lo, std::int64_t hi);
double get_number(const json& v, const std::string& field);
std::string get_string(const json& v, const std::string& field);
bool get_bool(const json& v, const std::string& field);
/// An array of integers in [lo, hi].
std::vector<int> get_ints(const json& v, const std::string& field, int lo, int hi);
std::vector<double> get_numbers(const json& v, const std::string& field);
/// Refuses keys of `obj` outside `keys` (an unknown field is more likely damage than a feature).
void only_keys(const json& obj, const std::string& field, std::initializer_list<const char*> keys);
/// A kernel's parameters as the description stores them (dof is the model's).
json kernel_to_json(const KernelParams& p);
/// `inputs` > 0: rbf on general inputs of that width (the kernel's dof is then 0).
KernelParams kernel_from_json(const json& j, int dof, int inputs, const std::string& field);

}  // namespace dynkern::detail
