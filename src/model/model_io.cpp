#include "dynkern/model/model_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/core/limits.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/io/paths.hpp"
#include "io/json_depth.hpp"

namespace dynkern {

namespace {

using json = nlohmann::json;

constexpr char kMagic[8] = {'D', 'Y', 'N', 'K', 'E', 'R', 'N', 'M'};
constexpr std::uint32_t kByteOrderMark = 0x01020304u;
constexpr std::size_t kHeaderSize = 8 + 4 + 4 + 8 + 8;

std::uint64_t fnv1a64(const char* data, std::size_t size) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

template <class T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

template <class T>
T get(const char* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}

std::uint32_t byteswap32(std::uint32_t v) {
  return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
}

// Arrays are appended to `blob` (8-byte aligned) and referenced by index.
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

json kernel_to_json(const KernelParams& p) {
  return {{"type", to_string(p.type)}, {"sigma", p.sigma},         {"sigma_rbfs", p.sigma_rbfs},
          {"delta", p.delta},          {"trace_scale", p.trace_scale}, {"ignore_q", p.ignore_q}};
}

// ---- reading (format 1) ------------------------------------------------------
//
// Every field is read through these helpers, which check its JSON type and
// range before converting (nlohmann's get<int>() of 1e300 would be undefined
// behaviour) and name the field in the error: "parts[0].kernel.sigma:
// expected a number, got string".

constexpr int kMaxDof = kMaxJoints;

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

KernelParams kernel_from_json(const json& j, int dof, const std::string& field) {
  only_keys(j, field, {"type", "sigma", "sigma_rbfs", "delta", "trace_scale", "ignore_q"});
  KernelParams p;
  p.type = parse_kernel_type(get_string(member(j, field, "type"), field + ".type"));
  p.dof = dof;
  p.sigma = get_number(member(j, field, "sigma"), field + ".sigma");
  p.sigma_rbfs = get_number(member(j, field, "sigma_rbfs"), field + ".sigma_rbfs");
  p.delta = get_number(member(j, field, "delta"), field + ".delta");
  p.trace_scale = get_number(member(j, field, "trace_scale"), field + ".trace_scale");
  p.ignore_q = get_ints(member(j, field, "ignore_q"), field + ".ignore_q", 1, dof);
  return p;
}

// The array section and its table.
struct ArrayReader {
  const json& table;
  const char* data;
  std::size_t size;

  // Array referenced by `ref` (an index into the table), with its shape checked.
  Matrix read(const json& ref, const std::string& field) const {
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
  Vector read_vector(const json& ref, const std::string& field, Index n) const {
    const Matrix m = read(ref, field);
    if (m.rows() != n || m.cols() != 1) {
      throw DataError(field + ": expected a " + std::to_string(n) + " x 1 array, got " + std::to_string(m.rows()) +
                      " x " + std::to_string(m.cols()));
    }
    return m.col(0);
  }
};

// Calls `read(part, "key[i]")` for each element of the array doc[key];
// a missing key is an error when `required`, else an empty list.
template <class Read>
void for_each_part(const json& doc, const char* key, bool required, Read&& read) {
  const auto it = doc.find(key);
  if (it == doc.end()) {
    if (required) throw DataError(std::string("description.") + key + ": missing");
    return;
  }
  if (!it->is_array()) bad_field(key, "an array", *it);
  for (std::size_t i = 0; i < it->size(); ++i) read((*it)[i], std::string(key) + "[" + std::to_string(i) + "]");
}

// An exact or Nyström expansion part (key "parts").
ExpansionPart read_expansion_part(const json& p, const std::string& f, int N, const ArrayReader& arrays) {
  only_keys(p, f, {"kernel", "joints", "lambda", "centres", "alpha"});
  return ExpansionPart{Kernel(kernel_from_json(member(p, f, "kernel"), N, f + ".kernel")),
                       get_ints(member(p, f, "joints"), f + ".joints", 0, N - 1),
                       get_numbers(member(p, f, "lambda"), f + ".lambda"),
                       arrays.read(member(p, f, "centres"), f + ".centres"),
                       arrays.read(member(p, f, "alpha"), f + ".alpha"),
                       {}};
}

// A random-feature part (key "feature_parts").
FeaturePart read_feature_part(const json& p, const std::string& f, int N, const ArrayReader& arrays) {
  only_keys(p, f, {"kernel", "joints", "lambda", "map", "weights"});
  FeaturePart part;
  part.map.kernel = kernel_from_json(member(p, f, "kernel"), N, f + ".kernel");
  const json& m = member(p, f, "map");
  const std::string fm = f + ".map";
  only_keys(m, fm,
            {"gaussian_frequencies", "gaussian_scale", "pol_exact", "pol_exact_scale", "pol_product_frequencies",
             "pol_product_signs", "pol_product_scale", "pol_angle_frequencies", "pol_angle_scale"});
  part.map.gaussian_frequencies = arrays.read(member(m, fm, "gaussian_frequencies"), fm + ".gaussian_frequencies");
  part.map.gaussian_scale = get_number(member(m, fm, "gaussian_scale"), fm + ".gaussian_scale");
  part.map.pol_exact = get_bool(member(m, fm, "pol_exact"), fm + ".pol_exact");
  part.map.pol_exact_scale = get_number(member(m, fm, "pol_exact_scale"), fm + ".pol_exact_scale");
  part.map.pol_product_frequencies =
      arrays.read(member(m, fm, "pol_product_frequencies"), fm + ".pol_product_frequencies");
  part.map.pol_product_signs = arrays.read(member(m, fm, "pol_product_signs"), fm + ".pol_product_signs");
  part.map.pol_product_scale = get_number(member(m, fm, "pol_product_scale"), fm + ".pol_product_scale");
  part.map.pol_angle_frequencies = arrays.read(member(m, fm, "pol_angle_frequencies"), fm + ".pol_angle_frequencies");
  part.map.pol_angle_scale = get_number(member(m, fm, "pol_angle_scale"), fm + ".pol_angle_scale");
  part.joints = get_ints(member(p, f, "joints"), f + ".joints", 0, N - 1);
  part.lambda = get_numbers(member(p, f, "lambda"), f + ".lambda");
  part.weights = arrays.read(member(p, f, "weights"), f + ".weights");
  return part;
}

// A sparse + low-rank part (key "sparse_parts", written only by --solver
// sparse-lowrank; docs/sparse-lowrank.md).
SparseLowRankPart read_sparse_lowrank_part(const json& p, const std::string& f, int N, const ArrayReader& arrays) {
  only_keys(p, f, {"kernel", "joints", "lambda", "taper", "centres", "centre_weights", "train", "alpha", "residual_basis"});
  const json& t = member(p, f, "taper");
  const std::string ft = f + ".taper";
  only_keys(t, ft, {"function", "radius", "dimension", "smoothness"});
  const std::string function = get_string(member(t, ft, "function"), ft + ".function");
  if (function != "wendland") throw DataError(ft + ".function: expected \"wendland\", got \"" + function + "\"");
  WendlandTaper taper;
  taper.radius = get_number(member(t, ft, "radius"), ft + ".radius");
  taper.dimension = static_cast<int>(get_int(member(t, ft, "dimension"), ft + ".dimension", 1, 1 << 20));
  taper.smoothness = static_cast<int>(get_int(member(t, ft, "smoothness"), ft + ".smoothness", 0, 2));
  return SparseLowRankPart{Kernel(kernel_from_json(member(p, f, "kernel"), N, f + ".kernel")),
                           get_ints(member(p, f, "joints"), f + ".joints", 0, N - 1),
                           get_numbers(member(p, f, "lambda"), f + ".lambda"),
                           taper,
                           arrays.read(member(p, f, "centres"), f + ".centres"),
                           arrays.read(member(p, f, "centre_weights"), f + ".centre_weights"),
                           arrays.read(member(p, f, "train"), f + ".train"),
                           arrays.read(member(p, f, "alpha"), f + ".alpha"),
                           arrays.read(member(p, f, "residual_basis"), f + ".residual_basis"),
                           {},
                           {},
                           {}};
}

Model model_from_payload_v1(const char* payload, std::size_t size) {
  if (size < 8) throw DataError("payload too short (" + std::to_string(size) + " bytes)");
  const auto json_size = get<std::uint64_t>(payload);
  if (json_size > size - 8) throw DataError("description larger than the payload");
  if (detail::json_depth(std::string_view(payload + 8, json_size)) > kMaxJsonDepth) {
    throw DataError("description nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  }
  const json doc = json::parse(payload + 8, payload + 8 + json_size);
  std::size_t arrays_at = 8 + static_cast<std::size_t>(json_size);
  arrays_at = (arrays_at + 7) / 8 * 8;
  if (arrays_at > size) throw DataError("array section missing");
  only_keys(doc, "description",
            {"format", "dof", "solver", "input_scaling", "target_scaling", "parts", "feature_parts", "sparse_parts", "arrays",
             "info"});
  if (get_string(member(doc, "description", "format"), "format") != "dynkern-model") {
    throw DataError("format: expected \"dynkern-model\"");
  }
  const json& table = member(doc, "description", "arrays");
  if (!table.is_array()) bad_field("arrays", "an array", table);
  const ArrayReader arrays{table, payload + arrays_at, size - arrays_at};

  Model model;
  model.dof = static_cast<int>(get_int(member(doc, "description", "dof"), "dof", 1, kMaxDof));
  const int N = model.dof;
  model.solver = get_string(member(doc, "description", "solver"), "solver");
  if (const json& in = member(doc, "description", "input_scaling"); !in.is_null()) {
    only_keys(in, "input_scaling", {"divisor"});
    model.input.divisor = arrays.read_vector(member(in, "input_scaling", "divisor"), "input_scaling.divisor", 3 * N);
  }
  if (const json& t = member(doc, "description", "target_scaling"); !t.is_null()) {
    only_keys(t, "target_scaling", {"offset", "scale"});
    model.target.offset = arrays.read_vector(member(t, "target_scaling", "offset"), "target_scaling.offset", N);
    model.target.scale = arrays.read_vector(member(t, "target_scaling", "scale"), "target_scaling.scale", N);
  }
  // Part lists: "parts" is required, the others are optional keys (absent
  // when empty). A new part type is one more reader and one more line here.
  for_each_part(doc, "parts", true, [&](const json& p, const std::string& f) {
    model.parts.push_back(read_expansion_part(p, f, N, arrays));
  });
  for_each_part(doc, "feature_parts", false, [&](const json& p, const std::string& f) {
    model.feature_parts.push_back(read_feature_part(p, f, N, arrays));
  });
  for_each_part(doc, "sparse_parts", false, [&](const json& p, const std::string& f) {
    model.sparse_parts.push_back(read_sparse_lowrank_part(p, f, N, arrays));
  });
  model.info_json = doc.contains("info") ? doc["info"].dump() : "{}";
  model.finalize();
  return model;
}

}  // namespace

void save_model(const std::string& path, const Model& model) {
  ArrayWriter arrays;
  json doc;
  doc["format"] = "dynkern-model";
  doc["dof"] = model.dof;
  doc["solver"] = model.solver;
  doc["input_scaling"] = model.input.empty() ? json(nullptr) : json{{"divisor", arrays.add(model.input.divisor)}};
  doc["target_scaling"] = model.target.empty() ? json(nullptr)
                                               : json{{"offset", arrays.add(model.target.offset)},
                                                      {"scale", arrays.add(model.target.scale)}};
  json parts = json::array();
  for (const ExpansionPart& part : model.parts) {
    parts.push_back({{"kernel", kernel_to_json(part.kernel.params())},
                     {"joints", part.joints},
                     {"lambda", part.lambda},
                     {"centres", arrays.add(part.centres)},
                     {"alpha", arrays.add(part.alpha)}});
  }
  doc["parts"] = parts;
  // Random-feature parts (format 1, optional key: absent in exact/Nyström models).
  if (!model.feature_parts.empty()) {
    json fparts = json::array();
    for (const FeaturePart& part : model.feature_parts) {
      const FeatureMap& m = part.map;
      fparts.push_back({{"kernel", kernel_to_json(m.kernel)},
                        {"joints", part.joints},
                        {"lambda", part.lambda},
                        {"map",
                         {{"gaussian_frequencies", arrays.add(m.gaussian_frequencies)},
                          {"gaussian_scale", m.gaussian_scale},
                          {"pol_exact", m.pol_exact},
                          {"pol_exact_scale", m.pol_exact_scale},
                          {"pol_product_frequencies", arrays.add(m.pol_product_frequencies)},
                          {"pol_product_signs", arrays.add(m.pol_product_signs)},
                          {"pol_product_scale", m.pol_product_scale},
                          {"pol_angle_frequencies", arrays.add(m.pol_angle_frequencies)},
                          {"pol_angle_scale", m.pol_angle_scale}}},
                        {"weights", arrays.add(part.weights)}});
    }
    doc["feature_parts"] = fparts;
  }
  // Sparse + low-rank parts (format 1, optional key: absent in the other models).
  if (!model.sparse_parts.empty()) {
    json sparts = json::array();
    for (const SparseLowRankPart& part : model.sparse_parts) {
      sparts.push_back({{"kernel", kernel_to_json(part.kernel.params())},
                        {"joints", part.joints},
                        {"lambda", part.lambda},
                        {"taper",
                         {{"function", "wendland"},
                          {"radius", part.taper.radius},
                          {"dimension", part.taper.dimension},
                          {"smoothness", part.taper.smoothness}}},
                        {"centres", arrays.add(part.centres)},
                        {"centre_weights", arrays.add(part.centre_weights)},
                        {"train", arrays.add(part.train)},
                        {"alpha", arrays.add(part.alpha)},
                        {"residual_basis", arrays.add(part.residual_basis)}});
    }
    doc["sparse_parts"] = sparts;
  }
  doc["arrays"] = arrays.table;
  doc["info"] = json::parse(model.info_json.empty() ? "{}" : model.info_json);
  const std::string text = doc.dump();

  std::string payload;
  put<std::uint64_t>(payload, text.size());
  payload += text;
  payload.resize((payload.size() + 7) / 8 * 8, '\0');
  payload += arrays.blob;

  std::string header(kMagic, sizeof kMagic);
  put<std::uint32_t>(header, kModelFormatVersion);
  put<std::uint32_t>(header, kByteOrderMark);
  put<std::uint64_t>(header, payload.size());
  put<std::uint64_t>(header, fnv1a64(payload.data(), payload.size()));

  AtomicOutputFile file(path, true);
  file.stream().write(header.data(), static_cast<std::streamsize>(header.size()));
  file.stream().write(payload.data(), static_cast<std::streamsize>(payload.size()));
  file.commit();
}

Model parse_model(std::string_view bytes, std::string_view source) {
  const std::string where = std::string(source) + ": ";
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw DataError(where + "not a dynkern model file");
  }
  if (bytes.size() < kHeaderSize) throw DataError(where + "truncated model file (incomplete header)");
  const auto version = get<std::uint32_t>(bytes.data() + 8);
  const auto bom = get<std::uint32_t>(bytes.data() + 12);
  if (bom != kByteOrderMark) {
    if (bom == byteswap32(kByteOrderMark)) {
      throw DataError(where + "model file written on a machine of the other byte order");
    }
    throw DataError(where + "corrupted model file (bad byte-order mark)");
  }
  if (version == 0 || version > kModelFormatVersion) {
    throw DataError(where + "model format version " + std::to_string(version) + " is not readable by this build (reads 1.." +
                    std::to_string(kModelFormatVersion) + ")");
  }
  const auto payload_size = get<std::uint64_t>(bytes.data() + 16);
  const auto checksum = get<std::uint64_t>(bytes.data() + 24);
  const std::size_t available = bytes.size() - kHeaderSize;
  if (payload_size > available) {
    throw DataError(where + "truncated model file (" + std::to_string(available) + " of " +
                    std::to_string(payload_size) + " payload bytes)");
  }
  if (payload_size < available) throw DataError(where + "corrupted model file (trailing bytes)");
  const char* payload = bytes.data() + kHeaderSize;
  if (fnv1a64(payload, payload_size) != checksum) throw DataError(where + "corrupted model file (checksum mismatch)");
  return parse_model_payload(version, std::string_view(payload, payload_size), source);
}

Model parse_model_payload(unsigned version, std::string_view payload, std::string_view source) {
  const std::string where = std::string(source) + ": ";
  if (version == 0 || version > kModelFormatVersion) {
    throw DataError(where + "model format version " + std::to_string(version) + " is not readable by this build");
  }
  try {
    return model_from_payload_v1(payload.data(), payload.size());
  } catch (const DataError& e) {
    throw DataError(where + "invalid model file (" + e.what() + ")");
  } catch (const json::exception& e) {
    throw DataError(where + "corrupted model file (" + e.what() + ")");
  } catch (const std::invalid_argument& e) {
    throw DataError(where + "invalid model file (" + e.what() + ")");
  } catch (const std::length_error& e) {
    throw DataError(where + "invalid model file (" + e.what() + ")");
  } catch (const std::out_of_range& e) {
    throw DataError(where + "invalid model file (" + e.what() + ")");
  }
}

Model load_model(const std::string& path) {
  require_regular_file(path);  // not a directory, not /dev/zero
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot read '" + path + "': " + std::strerror(errno));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError("cannot read '" + path + "'");
  return parse_model(bytes, path);
}

}  // namespace dynkern
