// The data-set CSV reader and writer against hand-written files.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dynkern/core/error.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/io/csv.hpp"
#include "support/temp_dir.hpp"

namespace dynkern {
namespace {

using testing::TempDir;
using testing::write_text;

// Expects read_dataset_csv to throw DataError whose message contains every `part`.
void expect_data_error(const std::string& path, std::initializer_list<const char*> parts,
                       TauColumns tau = TauColumns::Optional) {
  try {
    read_dataset_csv(path, tau);
    FAIL() << "no error for " << path;
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << "multi-line message: " << what;
    for (const char* p : parts) EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
  }
}

TEST(Csv, ReadsCanonicalFile) {
  TempDir dir;
  const auto path = dir.file("a.csv");
  write_text(path,
             "q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2\n"
             "0.5,-1,2,3,4,5,6,7\n"
             "1e-3, 2.5 ,+3,-0,0.125,1E2,-7.5,8\r\n");
  const Dataset d = read_dataset_csv(path, TauColumns::Required);
  ASSERT_EQ(d.dof, 2);
  ASSERT_EQ(d.size(), 2);
  ASSERT_TRUE(d.has_tau());
  EXPECT_EQ(d.X(0, 0), 0.5);
  EXPECT_EQ(d.X(0, 1), -1.0);
  EXPECT_EQ(d.X(0, 5), 5.0);
  EXPECT_EQ(d.tau(0, 1), 7.0);
  EXPECT_EQ(d.X(1, 0), 1e-3);
  EXPECT_EQ(d.X(1, 1), 2.5);
  EXPECT_EQ(d.X(1, 2), 3.0);
  EXPECT_EQ(d.X(1, 5), 100.0);
  EXPECT_EQ(d.tau(1, 0), -7.5);
  EXPECT_EQ(d.tau(1, 1), 8.0);
}

TEST(Csv, ColumnsInAnyOrderAndNoTau) {
  TempDir dir;
  const auto path = dir.file("a.csv");
  write_text(path, "qdd1,q1,qd1\n3,1,2\n");
  const Dataset d = read_dataset_csv(path);
  ASSERT_EQ(d.dof, 1);
  EXPECT_FALSE(d.has_tau());
  EXPECT_EQ(d.X(0, 0), 1.0);
  EXPECT_EQ(d.X(0, 1), 2.0);
  EXPECT_EQ(d.X(0, 2), 3.0);
  expect_data_error(path, {"a.csv", "no torque columns"}, TauColumns::Required);
}

TEST(Csv, RoundTripsFullPrecision) {
  TempDir dir;
  Dataset d;
  d.dof = 3;
  d.X.resize(1000, 9);
  d.tau.resize(1000, 3);
  // Awkward values: subnormals, extremes, values needing all 17 digits.
  for (Index i = 0; i < d.X.size(); ++i) d.X.data()[i] = std::ldexp(1.0 + 1e-15 * static_cast<double>(i), static_cast<int>(i % 600) - 300) * (i % 2 ? -1 : 1);
  for (Index i = 0; i < d.tau.size(); ++i) d.tau.data()[i] = 0.1 * static_cast<double>(i) + 1.0 / 3.0;
  d.X(0, 0) = std::numeric_limits<double>::denorm_min();
  d.X(1, 0) = std::numeric_limits<double>::max();
  d.X(2, 0) = -0.0;
  const auto path = dir.file("d.csv");
  write_dataset_csv(path, d);
  const Dataset r = read_dataset_csv(path, TauColumns::Required);
  ASSERT_EQ(r.dof, 3);
  EXPECT_TRUE((r.X.array() == d.X.array()).all());
  EXPECT_TRUE((r.tau.array() == d.tau.array()).all());
  const std::string text = testing::read_text(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), "q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3,tau1,tau2,tau3");
}

TEST(Csv, ParallelParseIsThreadCountIndependent) {
  TempDir dir;
  Dataset d;
  d.dof = 2;
  d.X = Matrix::NullaryExpr(20000, 6, [](Index i, Index j) { return std::sin(0.37 * static_cast<double>(i) + static_cast<double>(j)); });
  const auto path = dir.file("big.csv");
  write_dataset_csv(path, d);
  set_num_threads(1);
  const Dataset one = read_dataset_csv(path);
  set_num_threads(2);
  const Dataset two = read_dataset_csv(path);
  set_num_threads(0);
  EXPECT_TRUE((one.X.array() == d.X.array()).all());
  EXPECT_TRUE((two.X.array() == d.X.array()).all());
}

TEST(Csv, HeaderErrors) {
  TempDir dir;
  struct Case {
    const char* header;
    const char* expect;
  };
  const Case cases[] = {
      {"q1,qd1,qdd1,foo", "unknown column 'foo'"},
      {"q1,qd1", "missing column 'qdd1'"},
      {"q1,q2,qd1,qd2,qdd1,qdd2,tau1", "missing column 'tau2'"},
      {"q1,qd1,qdd1,qd1", "duplicate column 'qd1'"},
      {"q1,qd1,qdd1,qd2", "has no matching 'q2'"},
      {"q0,qd1,qdd1", "unknown column 'q0'"},
      {"Q1,qd1,qdd1", "unknown column 'Q1'"},
      {"qd1,qdd1", "no joint-position columns"},
      {"q1,qd1,qdd1,", "unknown column ''"},
  };
  for (const auto& c : cases) {
    const auto path = dir.file("h.csv");
    write_text(path, std::string(c.header) + "\n1,2,3,4\n");
    expect_data_error(path, {"h.csv:1:", c.expect});
  }
}

TEST(Csv, ValueErrorsNameLineAndColumn) {
  TempDir dir;
  struct Case {
    const char* row;
    std::initializer_list<const char*> expect;
  };
  const Case cases[] = {
      {"1,2,abc,4", {"v.csv:3:", "column 'qdd1'", "not a number ('abc')"}},
      {"1,2,nan,4", {"v.csv:3:", "column 'qdd1'", "NaN"}},
      {"1,inf,3,4", {"v.csv:3:", "column 'qd1'", "infinite"}},
      {"1,-Infinity,3,4", {"v.csv:3:", "column 'qd1'", "infinite"}},
      {"1,2,3", {"v.csv:3:", "short row", "3 fields, expected 4"}},
      {"1,2,3,4,5", {"v.csv:3:", "too many fields"}},
      {"1,,3,4", {"v.csv:3:", "column 'qd1'", "empty field"}},
      {"", {"v.csv:3:", "column 'q1'", "empty field"}},
      {"1,2,3,4x", {"v.csv:3:", "column 'tau1'", "not a number"}},
      {"0x10,2,3,4", {"v.csv:3:", "column 'q1'"}},
      {"1e-400,2,3,4", {"v.csv:3:", "column 'q1'", "'1e-400' underflows"}},
      {"1,-1e999,3,4", {"v.csv:3:", "column 'qd1'", "'-1e999' overflows"}},
      {"1,2,3,4\x01", {"v.csv:3:", "column 'tau1'", "not a number ('4\\x01')"}},
  };
  for (const auto& c : cases) {
    const auto path = dir.file("v.csv");
    write_text(path, std::string("q1,qd1,qdd1,tau1\n1,2,3,4\n") + c.row + "\n5,6,7,8\n");
    expect_data_error(path, c.expect);
  }
}

TEST(Csv, LongFieldsAndNulBytesAreEchoedShortAndWhole) {
  TempDir dir;
  const auto path = dir.file("v.csv");
  write_text(path, "q1,qd1,qdd1\n1,2," + std::string(1'000'000, '7') + "x\n");
  expect_data_error(path, {"v.csv:2:", "column 'qdd1'", ("not a number ('" + std::string(80, '7') + "\xE2\x80\xA6')").c_str()});
  write_text(path, std::string("q1,qd1,qdd1\n1,2\0,3\n", 18));
  expect_data_error(path, {"v.csv:2:", "column 'qd1'", "not a number ('2\\0')"});
  write_text(path, std::string(500, 'z') + ",q1,qd1,qdd1\n1,2,3\n");
  expect_data_error(path, {"v.csv:1:", ("unknown column '" + std::string(80, 'z') + "\xE2\x80\xA6'").c_str()});
}

TEST(Csv, AtMost1000Joints) {
  TempDir dir;
  for (int N : {1000, 1001}) {
    std::string header, row;
    for (const char* k : {"q", "qd", "qdd"}) {
      for (int i = 1; i <= N; ++i) {
        header += (header.empty() ? "" : ",") + std::string(k) + std::to_string(i);
        row += row.empty() ? "0.5" : ",0.5";
      }
    }
    const auto path = dir.file("w.csv");
    write_text(path, header + "\n" + row + "\n");
    if (N == 1000) {
      EXPECT_EQ(read_dataset_csv(path).dof, 1000);
    } else {
      expect_data_error(path, {"w.csv:1:", "column 'q1001'", "at most N = 1000 joints"});
    }
  }
}

TEST(Csv, FirstErrorIsReportedWhateverTheThreads) {
  TempDir dir;
  std::string text = "q1,qd1,qdd1\n";
  for (int i = 0; i < 5000; ++i) text += (i == 1234 || i == 4000) ? "1,x,3\n" : "1,2,3\n";
  const auto path = dir.file("e.csv");
  write_text(path, text);
  for (int t : {1, 2}) {
    set_num_threads(t);
    expect_data_error(path, {"e.csv:1236:"});
  }
  set_num_threads(0);
}

TEST(Csv, EmptyAndHeaderOnlyAndMissingFiles) {
  TempDir dir;
  write_text(dir.file("empty.csv"), "");
  expect_data_error(dir.file("empty.csv"), {"empty.csv", "empty file"});
  write_text(dir.file("blank.csv"), "\n\n  \n");
  expect_data_error(dir.file("blank.csv"), {"blank.csv", "empty file"});
  write_text(dir.file("header.csv"), "q1,qd1,qdd1,tau1\n");
  expect_data_error(dir.file("header.csv"), {"header.csv", "no data rows"});
  write_text(dir.file("header2.csv"), "q1,qd1,qdd1,tau1\n\n\n");
  expect_data_error(dir.file("header2.csv"), {"header2.csv", "no data rows"});
  EXPECT_THROW(read_dataset_csv(dir.file("missing.csv")), IoError);
  EXPECT_THROW(read_dataset_csv(dir.path().string()), IoError);  // a directory
}

TEST(Csv, WriterRejectsMismatchedHeaderAndLeavesNothing) {
  TempDir dir;
  EXPECT_THROW(write_csv(dir.file("x.csv"), {"a"}, Matrix::Zero(2, 2)), InvalidArgument);
  EXPECT_EQ(dir.entries(), 0u);
  EXPECT_THROW(write_csv(dir.file("no/such/dir/x.csv"), {"a"}, Matrix::Zero(2, 1)), IoError);
}

}  // namespace
}  // namespace dynkern
