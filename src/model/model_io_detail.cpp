#include "model/model_io_detail.hpp"

#include <cstring>

#include "dynkern/core/error.hpp"

namespace dynkern::detail {

json kernel_to_json(const KernelParams& p) {
  return {{"type", to_string(p.type)}, {"sigma", p.sigma},         {"sigma_rbfs", p.sigma_rbfs},
          {"delta", p.delta},          {"trace_scale", p.trace_scale}, {"ignore_q", p.ignore_q}};
}

[[noreturn]] void bad_field(const std::string& field, const std::string& expected, const json& got) {
  std::string g = got.type_name();
  if (got.is_number() || got.is_boolean()) g += " " + got.dump();
  throw DataError(field + ": expected " + expected + ", got " + g);
}

const json& member(const json& obj, const std::string& field, const char* key) {
  if (!obj.is_object()) bad_field(field, "an object", obj);
  const auto it = obj.find(key);
  if (it == obj.end()) throw DataError(field + "." + key + ": missing");
  return *it;
}

std::int64_t get_int(const json& v, const std::string& field, std::int64_t lo, std::int64_t hi) {
  if (!v.is_number_integer()) bad_field(field, "an integer", v);
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(hi)) bad_field(field, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v);
    return static_cast<std::int64_t>(u);
  }
  const auto i = v.get<std::int64_t>();
  if (i < lo || i > hi) bad_field(field, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v);
  return i;
}

double get_number(const json& v, const std::string& field) {
  if (!v.is_number()) bad_field(field, "a number", v);
  return v.get<double>();
}

std::string get_string(const json& v, const std::string& field) {
  if (!v.is_string()) bad_field(field, "a string", v);
  return v.get<std::string>();
}

bool get_bool(const json& v, const std::string& field) {
  if (!v.is_boolean()) bad_field(field, "true or false", v);
  return v.get<bool>();
}

std::vector<int> get_ints(const json& v, const std::string& field, int lo, int hi) {
  if (!v.is_array()) bad_field(field, "an array", v);
  std::vector<int> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    out.push_back(static_cast<int>(get_int(v[i], field + "[" + std::to_string(i) + "]", lo, hi)));
  }
  return out;
}

std::vector<double> get_numbers(const json& v, const std::string& field) {
  if (!v.is_array()) bad_field(field, "an array", v);
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i) out.push_back(get_number(v[i], field + "[" + std::to_string(i) + "]"));
  return out;
}

void only_keys(const json& obj, const std::string& field, std::initializer_list<const char*> keys) {
  if (!obj.is_object()) bad_field(field, "an object", obj);
  for (const auto& [key, value] : obj.items()) {
    bool known = false;
    for (const char* k : keys) known = known || key == k;
    if (!known) throw DataError(field + ": unknown field '" + key + "' (not part of format 1)");
  }
}

KernelParams kernel_from_json(const json& j, int dof, int inputs, const std::string& field) {
  only_keys(j, field, {"type", "sigma", "sigma_rbfs", "delta", "trace_scale", "ignore_q"});
  KernelParams p;
  p.type = parse_kernel_type(get_string(member(j, field, "type"), field + ".type"));
  p.dof = inputs > 0 ? 0 : dof;
  p.inputs = inputs;
  p.sigma = get_number(member(j, field, "sigma"), field + ".sigma");
  p.sigma_rbfs = get_number(member(j, field, "sigma_rbfs"), field + ".sigma_rbfs");
  p.delta = get_number(member(j, field, "delta"), field + ".delta");
  p.trace_scale = get_number(member(j, field, "trace_scale"), field + ".trace_scale");
  p.ignore_q = get_ints(member(j, field, "ignore_q"), field + ".ignore_q", 1, p.dof);
  return p;
}

// Array referenced by `ref` (an index into the table), with its shape checked.
Matrix ArrayReader::read(const json& ref, const std::string& field) const {
  const auto index = static_cast<std::size_t>(get_int(ref, field, 0, static_cast<std::int64_t>(table.size()) - 1));
  const json& a = table[index];
  const std::string where = "arrays[" + std::to_string(index) + "]";
  only_keys(a, where, {"rows", "cols", "offset"});
  // Shapes are bounded by the payload: no allocation beyond its size.
  const std::int64_t limit = std::int64_t{1} << 40;
  const std::int64_t rows = get_int(member(a, where, "rows"), where + ".rows", 0, limit);
  const std::int64_t cols = get_int(member(a, where, "cols"), where + ".cols", 0, limit);
  const auto offset = static_cast<std::uint64_t>(get_int(member(a, where, "offset"), where + ".offset", 0, limit));
  if (rows > 0 && static_cast<std::uint64_t>(cols) > size / 8 / static_cast<std::uint64_t>(rows)) {
    throw DataError(where + ": " + std::to_string(rows) + " x " + std::to_string(cols) + " does not fit in the payload");
  }
  const std::uint64_t bytes = static_cast<std::uint64_t>(rows) * static_cast<std::uint64_t>(cols) * 8;
  if (offset > size || bytes > size - offset) throw DataError(where + ": outside the array section");
  Matrix m(rows, cols);
  if (bytes > 0) std::memcpy(m.data(), data + offset, bytes);  // empty arrays have no storage
  return m;
}

// A vector of exactly `n` values (an n × 1 array).
Vector ArrayReader::read_vector(const json& ref, const std::string& field, Index n) const {
  const Matrix m = read(ref, field);
  if (m.rows() != n || m.cols() != 1) {
    throw DataError(field + ": expected a " + std::to_string(n) + " x 1 array, got " + std::to_string(m.rows()) +
                    " x " + std::to_string(m.cols()));
  }
  return m.col(0);
}

}  // namespace dynkern::detail
