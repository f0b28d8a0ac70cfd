// Model-file format stability: the fixtures of every released format
// version (tests/fixtures/model-v<k>/, written once by the build that
// released it, tests/fixtures/make-fixtures.sh) still load and predict what
// that build predicted; and no truncation, bit flip or foreign file is
// anything but a one-line DataError.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dynkern/io/csv.hpp"
#include "dynkern/model/model_io.hpp"
#include "support/temp_dir.hpp"

namespace dynkern {
namespace {

using testing::read_text;
using testing::TempDir;

const std::string kFixtures = DYNKERN_FIXTURE_DIR;

// The predictions CSV the writing build produced (header tau1..tauN).
Matrix read_predictions(const std::string& path, int dof) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<double> values;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) values.push_back(std::stod(cell));
  }
  const Index n = static_cast<Index>(values.size()) / dof;
  Matrix P(n, dof);
  for (Index i = 0; i < n; ++i) {
    for (Index j = 0; j < dof; ++j) P(i, j) = values[static_cast<std::size_t>(i * dof + j)];
  }
  return P;
}

struct Fixture {
  unsigned version;
  const char* name;
  const char* solver;
};

const Fixture kReleased[] = {
    {1, "exact-rbfs", "exact"},   {1, "exact-pol", "exact"}, {1, "nystrom-mkl", "nystrom"},
    {1, "rff-rbf", "rff"}, {1, "rff-pol", "rff"},
};

std::string dir_of(unsigned version) { return kFixtures + "/model-v" + std::to_string(version); }

TEST(ModelFormat, ReleasedFixturesPredictWhatTheirBuildPredicted) {
  for (const Fixture& f : kReleased) {
    SCOPED_TRACE(f.name);
    const std::string dir = dir_of(f.version);
    const Model m = load_model(dir + "/" + f.name + ".dkm");
    EXPECT_EQ(m.dof, 2);
    EXPECT_EQ(m.solver, f.solver);
    const Dataset inputs = read_dataset_csv(dir + "/inputs.csv");
    const Matrix expected = read_predictions(dir + "/predict-" + f.name + ".csv", 2);
    ASSERT_EQ(expected.rows(), inputs.size());
    const Matrix got = m.predict(inputs.X);
    // Printed with 17 digits; the arithmetic may differ in the last bits
    // between CPUs (vector width), not more.
    const double err = (got - expected).cwiseAbs().maxCoeff();
    EXPECT_LE(err, 1e-10 * (1.0 + expected.cwiseAbs().maxCoeff())) << "max |difference| " << err;
    // From format 2 on: the predictive standard deviations the build wrote
    // (predict --std: tau1..tauN, std1..stdN).
    const std::string std_file = dir + "/predict-std-" + f.name + ".csv";
    if (f.version >= 2) {
      ASSERT_TRUE(std::filesystem::exists(std_file)) << std_file;
      ASSERT_TRUE(m.has_variance());
      const Matrix both = read_predictions(std_file, 4);
      const Matrix sd = m.predict_with_std(inputs.X).std;
      const double e = (sd - both.rightCols(2)).cwiseAbs().maxCoeff();
      EXPECT_LE(e, 1e-10 * both.rightCols(2).cwiseAbs().maxCoeff()) << "std: max |difference| " << e;
    } else {
      EXPECT_FALSE(m.has_variance());  // format 1 has no variance record
    }
  }
}

TEST(ModelFormat, CurrentWriterReproducesTheFixturesOfItsVersionByteForByte) {
  TempDir dir;
  for (const Fixture& f : kReleased) {
    if (f.version != kModelFormatVersion) continue;
    SCOPED_TRACE(f.name);
    const std::string path = dir_of(f.version) + "/" + f.name + ".dkm";
    save_model(dir.file("again.dkm"), load_model(path));
    EXPECT_TRUE(read_text(dir.file("again.dkm")) == read_text(path));
  }
}

// Every way of damaging a fixture gives a one-line DataError naming the source.
void expect_clean_error(const std::string& bytes, const std::string& what) {
  try {
    parse_model(bytes, "damaged.dkm");
    ADD_FAILURE() << "no error for " << what;
  } catch (const DataError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("damaged.dkm: ", 0), 0u) << what << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << what << ": " << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": not a DataError: " << e.what();
  }
}

TEST(ModelFormat, EveryTruncationIsAnError) {
  for (const char* name : {"exact-rbfs", "rff-pol"}) {
    const std::string good = read_text(dir_of(1) + "/" + name + ".dkm");
    for (std::size_t len = 0; len < good.size(); ++len) {
      expect_clean_error(good.substr(0, len), std::string(name) + " cut to " + std::to_string(len));
    }
  }
}

TEST(ModelFormat, EveryFlippedByteIsAnError) {
  const std::string good = read_text(dir_of(1) + "/nystrom-mkl.dkm");
  for (std::size_t at = 0; at < good.size(); ++at) {
    for (unsigned char mask : {0x01, 0x80}) {
      std::string bad = good;
      bad[at] = static_cast<char>(bad[at] ^ mask);
      expect_clean_error(bad, "byte " + std::to_string(at) + " ^ " + std::to_string(mask));
    }
  }
}

TEST(ModelFormat, ForeignFilesAreNotModels) {
  const std::string csv = read_text(dir_of(1) + "/inputs.csv");
  for (const std::string& foreign :
       {std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16), std::string("\x7f" "ELF\x02\x01\x01", 7),
        std::string("\x1f\x8b\x08\0\0\0\0\0", 8), std::string("DYNKERN"), std::string("DYNKERNMX"), csv,
        std::string(64, '\0')}) {
    try {
      parse_model(foreign, "foreign");
      ADD_FAILURE() << "no error";
    } catch (const DataError& e) {
      const std::string msg = e.what();
      EXPECT_TRUE(msg.find("not a dynkern model file") != std::string::npos ||
                  msg.find("truncated") != std::string::npos)
          << msg;
    }
  }
}

// A whole file as a big-endian machine would write it: every header field
// and every array value byte-reversed. Refused by its byte-order mark.
TEST(ModelFormat, OtherByteOrderIsRefusedByName) {
  std::string bytes = read_text(dir_of(1) + "/exact-pol.dkm");
  auto reverse = [&](std::size_t at, std::size_t width) {
    for (std::size_t i = 0; i < width / 2; ++i) std::swap(bytes[at + i], bytes[at + width - 1 - i]);
  };
  std::uint64_t json_size;
  std::memcpy(&json_size, &bytes[32], 8);
  const std::size_t arrays_at = 32 + (8 + json_size + 7) / 8 * 8;
  for (std::size_t at = arrays_at; at + 8 <= bytes.size(); at += 8) reverse(at, 8);
  reverse(32, 8);
  reverse(8, 4);
  reverse(12, 4);
  reverse(16, 8);
  reverse(24, 8);
  try {
    parse_model(bytes, "be.dkm");
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("other byte order"), std::string::npos) << e.what();
  }
}

TEST(ModelFormat, PayloadParserRejectsJunkBehindAValidChecksum) {
  // The description parser on its own (what the loader fuzzer reaches).
  for (const std::string& payload :
       {std::string(), std::string(8, '\0'), std::string("\x02\0\0\0\0\0\0\0{}", 10),
        std::string("\x05\0\0\0\0\0\0\0[[[[[", 13), std::string("\x40\0\0\0\0\0\0\0", 8) + std::string(64, '['),
        std::string("\x20\0\0\0\0\0\0\0{\"format\":\"dynkern-model\",\"x\":1}", 40)}) {
    EXPECT_THROW(parse_model_payload(1, payload), DataError);
  }
  EXPECT_THROW(parse_model_payload(0, "x"), DataError);
  EXPECT_THROW(parse_model_payload(kModelFormatVersion + 1, "x"), DataError);
}

}  // namespace
}  // namespace dynkern
