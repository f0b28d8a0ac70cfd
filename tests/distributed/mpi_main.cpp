// main() of the distributed test programs, run by ctest under mpiexec -n P:
// every rank runs every test (the tests are collective); rank 0 prints
// GoogleTest's report, the other ranks only their failures, and the exit
// code is non-zero when any rank failed.
#include <gtest/gtest.h>

#include <cstdio>

#include "dynkern/distributed/communicator.hpp"

namespace {

// Prints a failed assertion of a rank other than 0 (rank 0's printer is
// GoogleTest's own).
class RankFailurePrinter : public ::testing::EmptyTestEventListener {
 public:
  explicit RankFailurePrinter(int rank) : rank_(rank) {}
  void OnTestPartResult(const ::testing::TestPartResult& r) override {
    if (!r.failed()) return;
    std::fprintf(stderr, "[rank %d] %s:%d: %s\n", rank_, r.file_name() ? r.file_name() : "?", r.line_number(),
                 r.summary());
  }

 private:
  int rank_;
};

}  // namespace

int main(int argc, char** argv) {
  dynkern::distributed::Session session(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  const dynkern::distributed::Communicator& world = dynkern::distributed::world();
  if (world.rank() != 0) {
    ::testing::TestEventListeners& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
    listeners.Append(new RankFailurePrinter(world.rank()));
  }
  std::int64_t failed = RUN_ALL_TESTS() != 0 ? 1 : 0;
  world.sum(&failed, 1);
  return failed != 0 ? 1 : 0;
}
