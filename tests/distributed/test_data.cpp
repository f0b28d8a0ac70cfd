// Each rank's share of a data set (CSV byte ranges, HDF5 hyperslabs) against
// the single-process reader of the whole file, the writers against
// write_dataset_csv's bytes, and the errors every rank must agree on.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "distributed/support.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/distributed/data.hpp"
#include "support/random_data.hpp"

namespace dynkern {
namespace {

using distributed::LocalDataset;
using testing::SharedDir;
using testing::world;

// Every rank's rows, checked against the matching rows of the whole set read
// by one process; the shares are consecutive and cover it.
void expect_share_of(const LocalDataset& local, const Dataset& whole) {
  EXPECT_NO_THROW(local.rows.validate());
  EXPECT_EQ(local.rows.total, whole.size());
  EXPECT_EQ(local.data.dof, whole.dof);
  EXPECT_EQ(local.data.has_tau(), whole.has_tau());
  EXPECT_TRUE(testing::same_bits(local.data.X, testing::rows_of(whole.X, local.rows)));
  if (whole.has_tau()) {
    EXPECT_TRUE(testing::same_bits(local.data.tau, testing::rows_of(whole.tau, local.rows)));
  }
}

void write_on_rank0(const std::string& path, const std::string& text) {
  if (world().rank() == 0) testing::write_text(path, text);
  world().barrier();
}

TEST(DistributedData, CsvSharesEqualTheWholeFileReader) {
  SharedDir dir;
  for (const Index n : {Index{1}, Index{2}, Index{5}, Index{101}}) {  // fewer rows than ranks, uneven splits
    const Dataset whole = testing::random_dataset(n, 3, 7 + static_cast<unsigned>(n));
    const std::string path = dir.file("d" + std::to_string(n) + ".csv");
    if (world().rank() == 0) write_dataset_csv(path, whole);
    world().barrier();
    const Dataset reference = read_dataset_csv(path);
    expect_share_of(distributed::read_dataset(world(), path), reference);
  }
}

TEST(DistributedData, CsvLayoutsTrailingBlankLinesCrlfAndNoFinalNewline) {
  SharedDir dir;
  const std::vector<std::string> texts = {
      "q1,qd1,qdd1,tau1\n1,2,3,4\n5,6,7,8\n9,10,11,12\n\n\n  \n",
      "\xEF\xBB\xBFqdd1,q1,qd1\r\n1,2,3\r\n4,5,6\r\n7,8,9\r\n10,11,12",
      "q1,qd1,qdd1\n1,2,3\n",
  };
  for (std::size_t t = 0; t < texts.size(); ++t) {
    const std::string path = dir.file("layout" + std::to_string(t) + ".csv");
    write_on_rank0(path, texts[t]);
    expect_share_of(distributed::read_dataset(world(), path), read_dataset_csv(path));
  }
}

// The message of the single-process reader on the whole file (the reference).
std::string single_process_error(const std::string& path) {
  try {
    read_dataset_csv(path);
  } catch (const DataError& e) {
    return e.what();
  }
  return "no error";
}

TEST(DistributedData, ABadRowOnAnyRankEndsEveryRankWithThatMessage) {
  SharedDir dir;
  const Dataset whole = testing::random_dataset(60, 2, 3);
  const std::string good = dir.file("good.csv");
  if (world().rank() == 0) write_dataset_csv(good, whole);
  world().barrier();
  std::string text = testing::read_text(good);
  // Damage the last data line (the last rank's share) and, in a second file,
  // lines in the first and last shares (the first must be reported).
  const std::size_t last_line = text.rfind('\n', text.size() - 2) + 1;
  std::string late = text;
  late.replace(last_line, late.find(',', last_line) - last_line, "abc");
  std::string both = late;
  const std::size_t second = both.find('\n') + 1;
  both.replace(both.find(',', second) + 1, 0, ",");  // line 2: one field too many
  for (const auto& [name, body] : {std::pair<std::string, std::string>{"late.csv", late}, {"both.csv", both},
                                   {"header.csv", "q1,qd1,qdd1,torque\n1,2,3,4\n"},
                                   {"empty.csv", "\n \n"},
                                   {"rows.csv", "q1,qd1,qdd1\n\n"}}) {
    const std::string path = dir.file(name);
    write_on_rank0(path, body);
    const std::string expected = single_process_error(path);
    ASSERT_NE(expected, "no error") << name;
    try {
      distributed::read_dataset(world(), path);
      ADD_FAILURE() << name << ": no error";
    } catch (const DataError& e) {
      EXPECT_EQ(std::string(e.what()), expected) << name;
    }
  }
  EXPECT_THROW(distributed::read_dataset(world(), dir.file("missing.csv")), IoError);
}

TEST(DistributedData, Hdf5RoundTripEqualsTheCsvData) {
  if (!distributed::available()) GTEST_SKIP() << "built without DYNKERN_MPI";
  SharedDir dir;
  for (const Index n : {Index{2}, Index{97}}) {
    const Dataset whole = testing::random_dataset(n, 4, 21);
    const std::string csv = dir.file("d.csv");
    if (world().rank() == 0) write_dataset_csv(csv, whole);
    world().barrier();
    const Dataset reference = read_dataset_csv(csv);
    // CSV → HDF5 (every rank its rows) → each rank's HDF5 share.
    const LocalDataset from_csv = distributed::read_dataset(world(), csv);
    distributed::write_dataset(world(), dir.file("d.h5"), from_csv.data);
    expect_share_of(distributed::read_dataset(world(), dir.file("d.h5"), TauColumns::Required), reference);
    // HDF5 → CSV: the bytes of the single-process writer.
    const LocalDataset from_h5 = distributed::read_dataset(world(), dir.file("d.h5"));
    distributed::write_dataset(world(), dir.file("back.csv"), from_h5.data);
    if (world().rank() == 0) {
      EXPECT_EQ(testing::read_text(dir.file("back.csv")), testing::read_text(csv));
    }
    world().barrier();
  }
  // Without tau: read as optional, refused when required.
  Dataset inputs = testing::random_dataset(9, 2, 5);
  inputs.tau.resize(0, 0);
  const distributed::Partition part = distributed::even_partition(world(), inputs.size());
  Dataset mine;
  mine.dof = 2;
  mine.X = testing::rows_of(inputs.X, part);
  distributed::write_dataset(world(), dir.file("x.h5"), mine);
  const LocalDataset back = distributed::read_dataset(world(), dir.file("x.h5"));
  EXPECT_FALSE(back.data.has_tau());
  EXPECT_TRUE(testing::same_bits(back.data.X, testing::rows_of(inputs.X, back.rows)));
  EXPECT_THROW(distributed::read_dataset(world(), dir.file("x.h5"), TauColumns::Required), DataError);
}

TEST(DistributedData, Hdf5ErrorsNameTheDatasetRowAndColumnOnEveryRank) {
  if (!distributed::available()) GTEST_SKIP() << "built without DYNKERN_MPI";
  SharedDir dir;
  const Dataset whole = testing::random_dataset(40, 3, 9);
  const distributed::Partition part = distributed::even_partition(world(), whole.size());
  Dataset mine;
  mine.dof = 3;
  mine.X = testing::rows_of(whole.X, part);
  mine.tau = testing::rows_of(whole.tau, part);
  if (part.owns(37)) mine.X(37 - part.first, 3 + 2) = std::numeric_limits<double>::quiet_NaN();  // qd, column 2
  const std::string path = dir.file("nan.h5");
  distributed::write_dataset(world(), path, mine);
  try {
    distributed::read_dataset(world(), path);
    ADD_FAILURE() << "no error";
  } catch (const DataError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": dataset 'qd', row 37, column 2: NaN is not allowed");
  }
  write_on_rank0(dir.file("not.h5"), "not an HDF5 file\n");
  EXPECT_THROW(distributed::read_dataset(world(), dir.file("not.h5")), IoError);
  EXPECT_THROW(distributed::read_dataset(world(), dir.file("missing.h5")), IoError);
}

TEST(DistributedData, CollectiveCsvWriterMatchesTheSingleProcessBytesWithEmptyRanks) {
  SharedDir dir;
  const Index n = 31;
  Matrix whole(n, 2);
  for (Index i = 0; i < n; ++i) whole.row(i) << 1.0 / (i + 1.0), std::exp(static_cast<double>(i));
  const distributed::Partition part = testing::uneven_partition(n);  // rank 0 has no rows
  distributed::write_csv(world(), dir.file("m.csv"), {"a", "b"}, testing::rows_of(whole, part));
  if (world().rank() == 0) {
    dynkern::write_csv(dir.file("ref.csv"), {"a", "b"}, whole);
    EXPECT_EQ(testing::read_text(dir.file("m.csv")), testing::read_text(dir.file("ref.csv")));
  }
  world().barrier();
}

}  // namespace
}  // namespace dynkern
