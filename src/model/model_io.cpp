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
#include "model/model_io_detail.hpp"
#include "model/part_traits.hpp"

namespace dynkern {

namespace {

using namespace detail;  // the description helpers and part traits (private)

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

// Calls `read(part, "key[i]")` for each element of the array doc[key];
// a missing key is an empty list.
template <class Read>
void for_each_listed(const json& doc, const char* key, Read&& read) {
  const auto it = doc.find(key);
  if (it == doc.end()) return;
  if (!it->is_array()) bad_field(key, "an array", *it);
  for (std::size_t i = 0; i < it->size(); ++i) read((*it)[i], std::string(key) + "[" + std::to_string(i) + "]");
}

Model model_from_payload(unsigned version, const char* payload, std::size_t size) {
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
            {"format", "dof", "inputs", "solver", "input_scaling", "target_scaling", PartTraits<ExpansionPart>::file_key,
             PartTraits<FeaturePart>::file_key, PartTraits<SparseLowRankPart>::file_key,
             PartTraits<RigidBodyPart>::file_key, "arrays", "info"});
  for_each_part_kind([&](auto kind) {
    using Kind = typename decltype(kind)::type;
    if (version < PartTraits<Kind>::since_format && doc.contains(PartTraits<Kind>::file_key)) {
      throw DataError(std::string("description.") + PartTraits<Kind>::file_key + ": not part of format " +
                      std::to_string(version) + " (since format " + std::to_string(PartTraits<Kind>::since_format) + ")");
    }
  });
  if (get_string(member(doc, "description", "format"), "format") != "dynkern-model") {
    throw DataError("format: expected \"dynkern-model\"");
  }
  const json& table = member(doc, "description", "arrays");
  if (!table.is_array()) bad_field("arrays", "an array", table);
  const ArrayReader arrays{table, payload + arrays_at, size - arrays_at};

  Model model;
  model.dof = static_cast<int>(get_int(member(doc, "description", "dof"), "dof", 1, kMaxModelDof));
  const int N = model.dof;
  // General data (SPEC §9): "inputs" = d; absent in robot models (3N inputs).
  if (doc.contains("inputs")) model.inputs = static_cast<int>(get_int(doc["inputs"], "inputs", 1, kMaxModelInputs));
  const PartShape shape{N, model.inputs};
  model.solver = get_string(member(doc, "description", "solver"), "solver");
  if (const json& in = member(doc, "description", "input_scaling"); !in.is_null()) {
    only_keys(in, "input_scaling", {"divisor"});
    model.input.divisor = arrays.read_vector(member(in, "input_scaling", "divisor"), "input_scaling.divisor", model.input_count());
  }
  if (const json& t = member(doc, "description", "target_scaling"); !t.is_null()) {
    only_keys(t, "target_scaling", {"offset", "scale"});
    model.target.offset = arrays.read_vector(member(t, "target_scaling", "offset"), "target_scaling.offset", N);
    model.target.scale = arrays.read_vector(member(t, "target_scaling", "scale"), "target_scaling.scale", N);
  }
  // Part lists, one key per kind (format 1: "parts" — expansions — is
  // required, the other keys are absent when the model has no such part).
  if (!doc.contains("parts")) throw DataError("description.parts: missing");
  for_each_part_kind([&](auto kind) {
    using Kind = typename decltype(kind)::type;
    for_each_listed(doc, PartTraits<Kind>::file_key, [&](const json& p, const std::string& f) {
      model.parts.emplace_back(PartTraits<Kind>::read(p, f, shape, arrays));
    });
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
  if (model.inputs > 0) doc["inputs"] = model.inputs;
  doc["solver"] = model.solver;
  doc["input_scaling"] = model.input.empty() ? json(nullptr) : json{{"divisor", arrays.add(model.input.divisor)}};
  doc["target_scaling"] = model.target.empty() ? json(nullptr)
                                               : json{{"offset", arrays.add(model.target.offset)},
                                                      {"scale", arrays.add(model.target.scale)}};
  // One list per kind, in the model's order within each; "parts" (the
  // expansions) is always present, the other lists only when not empty.
  doc[PartTraits<ExpansionPart>::file_key] = json::array();
  for (const ModelPart& part : model.parts) {
    visit_part(part, [&](const auto& p, auto traits) {
      doc[decltype(traits)::file_key].push_back(decltype(traits)::write(p, arrays));
    });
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
    return model_from_payload(version, payload.data(), payload.size());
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
