#include "dynkern/model/model_io.hpp"

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/io/atomic_file.hpp"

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

KernelParams kernel_from_json(const json& j, int dof) {
  KernelParams p;
  p.type = parse_kernel_type(j.at("type").get<std::string>());
  p.dof = dof;
  p.sigma = j.at("sigma").get<double>();
  p.sigma_rbfs = j.at("sigma_rbfs").get<double>();
  p.delta = j.at("delta").get<double>();
  p.trace_scale = j.at("trace_scale").get<double>();
  p.ignore_q = j.at("ignore_q").get<std::vector<int>>();
  return p;
}

// Reads array `index` of the table from the array section.
Matrix read_array(const json& table, const json& ref, const char* data, std::size_t size) {
  const auto index = ref.get<std::size_t>();
  if (index >= table.size()) throw DataError("array reference out of range");
  const json& a = table.at(index);
  const auto rows = a.at("rows").get<std::int64_t>();
  const auto cols = a.at("cols").get<std::int64_t>();
  const auto offset = a.at("offset").get<std::uint64_t>();
  if (rows < 0 || cols < 0 || (cols > 0 && static_cast<std::uint64_t>(rows) > UINT64_MAX / 8 / static_cast<std::uint64_t>(cols))) {
    throw DataError("bad array shape");
  }
  const std::uint64_t bytes = static_cast<std::uint64_t>(rows) * static_cast<std::uint64_t>(cols) * 8;
  if (offset > size || bytes > size - offset) throw DataError("array outside the payload");
  Matrix m(rows, cols);
  if (bytes > 0) std::memcpy(m.data(), data + offset, bytes);  // empty arrays have no storage
  return m;
}

Model model_from_payload_v1(const char* payload, std::size_t size) {
  if (size < 8) throw DataError("payload too short");
  const auto json_size = get<std::uint64_t>(payload);
  if (json_size > size - 8) throw DataError("description larger than the payload");
  const json doc = json::parse(payload + 8, payload + 8 + json_size);
  std::size_t arrays_at = 8 + static_cast<std::size_t>(json_size);
  arrays_at = (arrays_at + 7) / 8 * 8;
  if (arrays_at > size) throw DataError("array section missing");
  const char* arrays = payload + arrays_at;
  const std::size_t arrays_size = size - arrays_at;
  const json& table = doc.at("arrays");

  Model model;
  model.dof = doc.at("dof").get<int>();
  model.solver = doc.at("solver").get<std::string>();
  if (doc.contains("input_scaling") && !doc.at("input_scaling").is_null()) {
    model.input.divisor = read_array(table, doc.at("input_scaling").at("divisor"), arrays, arrays_size).col(0);
  }
  if (doc.contains("target_scaling") && !doc.at("target_scaling").is_null()) {
    model.target.offset = read_array(table, doc.at("target_scaling").at("offset"), arrays, arrays_size).col(0);
    model.target.scale = read_array(table, doc.at("target_scaling").at("scale"), arrays, arrays_size).col(0);
  }
  for (const json& p : doc.at("parts")) {
    ExpansionPart part{Kernel(kernel_from_json(p.at("kernel"), model.dof)),
                       p.at("joints").get<std::vector<int>>(),
                       p.at("lambda").get<std::vector<double>>(),
                       read_array(table, p.at("centres"), arrays, arrays_size),
                       read_array(table, p.at("alpha"), arrays, arrays_size),
                       {}};
    model.parts.push_back(std::move(part));
  }
  if (doc.contains("feature_parts")) {
    for (const json& p : doc.at("feature_parts")) {
      FeaturePart part;
      part.map.kernel = kernel_from_json(p.at("kernel"), model.dof);
      const json& m = p.at("map");
      part.map.gaussian_frequencies = read_array(table, m.at("gaussian_frequencies"), arrays, arrays_size);
      part.map.gaussian_scale = m.at("gaussian_scale").get<double>();
      part.map.pol_exact = m.at("pol_exact").get<bool>();
      part.map.pol_exact_scale = m.at("pol_exact_scale").get<double>();
      part.map.pol_product_frequencies = read_array(table, m.at("pol_product_frequencies"), arrays, arrays_size);
      part.map.pol_product_signs = read_array(table, m.at("pol_product_signs"), arrays, arrays_size);
      part.map.pol_product_scale = m.at("pol_product_scale").get<double>();
      part.map.pol_angle_frequencies = read_array(table, m.at("pol_angle_frequencies"), arrays, arrays_size);
      part.map.pol_angle_scale = m.at("pol_angle_scale").get<double>();
      part.joints = p.at("joints").get<std::vector<int>>();
      part.lambda = p.at("lambda").get<std::vector<double>>();
      part.weights = read_array(table, p.at("weights"), arrays, arrays_size);
      model.feature_parts.push_back(std::move(part));
    }
  }
  // Sparse + low-rank parts (optional key, written only by --solver sparse-lowrank;
  // docs/sparse-lowrank.md): arrays centres, centre_weights, train, alpha, residual_basis.
  if (doc.contains("sparse_parts")) {
    for (const json& p : doc.at("sparse_parts")) {
      const json& t = p.at("taper");
      SparseLowRankPart part{Kernel(kernel_from_json(p.at("kernel"), model.dof)),
                             p.at("joints").get<std::vector<int>>(),
                             p.at("lambda").get<std::vector<double>>(),
                             {t.at("radius").get<double>(), t.at("dimension").get<int>(), t.at("smoothness").get<int>()},
                             read_array(table, p.at("centres"), arrays, arrays_size),
                             read_array(table, p.at("centre_weights"), arrays, arrays_size),
                             read_array(table, p.at("train"), arrays, arrays_size),
                             read_array(table, p.at("alpha"), arrays, arrays_size),
                             read_array(table, p.at("residual_basis"), arrays, arrays_size),
                             {}, {}, {}};
      model.sparse_parts.push_back(std::move(part));
    }
  }
  model.info_json = doc.value("info", json::object()).dump();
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

Model load_model(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot read '" + path + "': " + std::strerror(errno));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError("cannot read '" + path + "'");
  const std::string where = path + ": ";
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
  try {
    return model_from_payload_v1(payload, payload_size);
  } catch (const json::exception& e) {
    throw DataError(where + "corrupted model file (" + e.what() + ")");
  } catch (const std::invalid_argument& e) {
    throw DataError(where + "invalid model file (" + e.what() + ")");
  }
}

}  // namespace dynkern
