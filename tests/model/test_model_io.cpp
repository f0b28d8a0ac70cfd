// The model file: round trip, and every way a file can be bad.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"
#include "support/temp_dir.hpp"

namespace dynkern {
namespace {

using testing::read_text;
using testing::TempDir;
using testing::write_text;

Model small_model(KernelType type, bool scaled) {
  Dataset d;
  d.dof = 2;
  d.X = Matrix::NullaryExpr(60, 6, [](Index i, Index j) { return std::sin(1.3 * static_cast<double>(i) + 0.7 * static_cast<double>(j)); });
  d.tau = d.X.leftCols(2).array().cos() * 3.0;
  FitOptions o;
  KernelParams p;
  p.type = type;
  p.sigma = 0.9;
  p.sigma_rbfs = 1.7;
  p.delta = 0.6;
  p.ignore_q = {1};
  o.joints = {{p, 1e-3}, {p, 1e-2}};
  o.scale_inputs = scaled;
  o.standardize_targets = scaled;
  FitResult r = fit_model(d, o);
  EXPECT_EQ(r.status, Status::Successful);
  r.model.info_json = R"({"note":"test"})";
  return r.model;
}

// FNV-1a 64, as docs/model-format.md specifies.
std::uint64_t fnv1a64(const std::string& s, std::size_t from) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = from; i < s.size(); ++i) {
    h ^= static_cast<unsigned char>(s[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

void expect_load_error(const std::string& path, const char* part) {
  try {
    load_model(path);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

TEST(ModelFile, RoundTripGivesIdenticalPredictions) {
  TempDir dir;
  const Matrix Xt = Matrix::NullaryExpr(20, 6, [](Index i, Index j) { return std::cos(0.9 * static_cast<double>(i * 6 + j)); });
  for (KernelType t : {KernelType::Pol, KernelType::Rbf, KernelType::Rbfs, KernelType::Mkl}) {
    for (bool scaled : {false, true}) {
      const Model m = small_model(t, scaled);
      save_model(dir.file("m.dkm"), m);
      const Model r = load_model(dir.file("m.dkm"));
      EXPECT_EQ(r.dof, 2);
      EXPECT_EQ(r.parts.size(), m.parts.size());
      EXPECT_EQ(part_kernel(r.parts[0]).ignore_q, std::vector<int>{1});
      EXPECT_EQ(part_kernel(r.parts[0]).trace_scale, part_kernel(m.parts[0]).trace_scale);
      EXPECT_EQ(r.info_json, R"({"note":"test"})");
      EXPECT_TRUE((r.predict(Xt).array() == m.predict(Xt).array()).all()) << to_string(t);
    }
  }
  EXPECT_EQ(dir.entries(), 1u);  // no temporary file left
}

TEST(ModelFile, RejectsBadFiles) {
  TempDir dir;
  save_model(dir.file("good.dkm"), small_model(KernelType::Rbfs, false));
  const std::string good = read_text(dir.file("good.dkm"));
  const std::string bad = dir.file("bad.dkm");

  write_text(bad, "q1,qd1,qdd1\n1,2,3\n");
  expect_load_error(bad, "not a dynkern model file");
  write_text(bad, "");
  expect_load_error(bad, "not a dynkern model file");
  write_text(bad, good.substr(0, 20));
  expect_load_error(bad, "truncated");
  write_text(bad, good.substr(0, good.size() - 100));
  expect_load_error(bad, "truncated");
  write_text(bad, good + "xx");
  expect_load_error(bad, "trailing bytes");

  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x20;
  write_text(bad, flipped);
  expect_load_error(bad, "checksum");

  std::string swapped = good;  // byte-order mark as a big-endian machine writes it
  const std::uint32_t be = 0x04030201u;
  std::memcpy(&swapped[12], &be, 4);
  write_text(bad, swapped);
  expect_load_error(bad, "other byte order");

  std::string newer = good;
  const std::uint32_t v = kModelFormatVersion + 1;
  std::memcpy(&newer[8], &v, 4);
  write_text(bad, newer);
  expect_load_error(bad, "format version");

  EXPECT_THROW(load_model(dir.file("missing.dkm")), IoError);
}

TEST(ModelFile, StructuralChecksBehindAValidChecksum) {
  TempDir dir;
  save_model(dir.file("good.dkm"), small_model(KernelType::Rbfs, false));
  const std::string good = read_text(dir.file("good.dkm"));
  // Edit the JSON description, then fix the checksum as a forger would.
  auto forge = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    // Keep the payload size consistent: pad/truncate inside JSON is not possible,
    // so only same-length edits are made.
    EXPECT_EQ(from.size(), to.size());
    const std::uint64_t h = fnv1a64(s, 32);
    std::memcpy(&s[24], &h, 8);
    write_text(dir.file("forged.dkm"), s);
    return dir.file("forged.dkm");
  };
  expect_load_error(forge("\"sigma\":0.9", "\"sigma\":0e0"), "sigma");
  expect_load_error(forge("\"type\":\"rbfs\"", "\"type\":\"rbfx\""), "kernel");
  expect_load_error(forge("\"dof\":2", "\"dof\":3"), "invalid model file");
  expect_load_error(forge("\"joints\":[0,1]", "\"joints\":[0,0]"), "exactly one part");
}

}  // namespace
}  // namespace dynkern
