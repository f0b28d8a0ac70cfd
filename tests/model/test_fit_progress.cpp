// FitOptions::progress (dynkern/core/progress.hpp): the hook is called at the
// step boundaries of every solver's fit, an exception it throws leaves
// fit_model unchanged, and the stepped computations give the same bits as
// the unstepped ones (the Gram matrix and the tiled Cholesky compared
// directly, the fitted models by their file bytes).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "core/progress.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/tiles/gram.hpp"
#include "solvers/cholesky_tiled.hpp"
#include "support/random_data.hpp"
#include "support/temp_dir.hpp"

namespace dynkern {
namespace {

// Thrown by the test hooks: must reach the caller as itself.
struct Stop {
  int at;
};

// Records every call; throws Stop on call `stop_at` (0: never).
struct Recorder {
  std::vector<std::pair<int, int>> calls;
  int stop_at = 0;
  ProgressCallback hook() {
    return [this](int done, int total) {
      calls.emplace_back(done, total);
      if (static_cast<int>(calls.size()) == stop_at) throw Stop{stop_at};
    };
  }
};

std::string bytes_of(const Model& m) {
  const testing::TempDir dir;
  const std::string path = dir.file("m.dkm");
  save_model(path, m);
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

FitOptions options_for(SolverKind solver) {
  FitOptions o;
  JointSpec spec;
  spec.kernel.type = KernelType::Rbfs;
  spec.kernel.sigma = 2.0;
  spec.lambda = 1e-2;
  o.solver = solver;
  o.nystrom.rank = 120;
  o.nystrom.block_rows = 300;
  o.features.features = 200;
  o.features.block_rows = 300;
  o.sparse.rank = 60;
  if (solver == SolverKind::SparseLowRank) spec.taper_radius = 1.0;
  JointSpec other = spec;
  other.kernel.sigma = 3.0;
  o.joints = {spec, other};  // two parts
  return o;
}

// Every solver's fit calls the hook several times with 0 <= done <= total,
// the last call being the parts' (2, 2); a hook throwing on its k-th call
// (k within the calls every fit makes) makes fit_model throw that exception, and afterwards a fit with the same
// options (hook included) gives the model of a fit without a hook, byte for byte.
void check_solver(SolverKind solver, Index n, std::size_t min_calls) {
  SCOPED_TRACE(to_string(solver));
  const Dataset d = testing::random_dataset(n, 2, 31, 1.0, 1.0);
  FitOptions plain = options_for(solver);
  const FitResult reference = fit_model(d, plain);
  ASSERT_EQ(reference.status, Status::Successful) << reference.message;
  const std::string want = bytes_of(reference.model);

  Recorder all;
  FitOptions hooked = plain;
  hooked.progress = all.hook();
  const FitResult r = fit_model(d, hooked);
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  EXPECT_EQ(bytes_of(r.model), want);
  ASSERT_GE(all.calls.size(), min_calls);
  for (const auto& [done, total] : all.calls) {
    EXPECT_GE(done, 0);
    EXPECT_LE(done, total);
  }
  EXPECT_EQ(all.calls.back(), std::make_pair(2, 2));

  // The tiled Cholesky's regions follow the measured speed, so the count of
  // calls may differ between fits: stop within the count every fit reaches.
  const int guaranteed = static_cast<int>(min_calls);
  for (const int k : {1, guaranteed / 2, guaranteed - 1}) {
    Recorder stopping;
    stopping.stop_at = k;
    FitOptions o = plain;
    o.progress = stopping.hook();
    try {
      (void)fit_model(d, o);
      ADD_FAILURE() << "no exception at call " << k;
    } catch (const Stop& s) {
      EXPECT_EQ(s.at, k);
    }
    EXPECT_EQ(static_cast<int>(stopping.calls.size()), k);  // nothing called after the throw
    stopping.calls.clear();
    stopping.stop_at = 0;
    const FitResult again = fit_model(d, o);
    ASSERT_EQ(again.status, Status::Successful) << again.message;
    EXPECT_EQ(bytes_of(again.model), want) << "after stopping at call " << k;
  }
}

// The guaranteed calls per part: exact, the Gram matrix (one panel at n = 1600),
// the factorization (>= 1: one after its last region), the two triangular
// solves and the part; Nyström
// and random features, 5 row blocks and the part (more from the centres'
// small Gram matrices); sparse + low-rank, its 5 stages and the part.
TEST(FitProgress, Exact) { check_solver(SolverKind::Exact, 1600, 10); }
TEST(FitProgress, Nystrom) { check_solver(SolverKind::Nystrom, 1500, 10); }
TEST(FitProgress, RandomFeatures) { check_solver(SolverKind::RandomFeatures, 1500, 10); }
TEST(FitProgress, SparseLowRank) { check_solver(SolverKind::SparseLowRank, 600, 12); }

TEST(FitProgress, WithoutAHookNothingIsActiveAfterAFit) {
  const Dataset d = testing::random_dataset(50, 1, 3, 1.0, 1.0);
  Recorder rec;
  rec.stop_at = 1;
  FitOptions o = options_for(SolverKind::Exact);
  o.joints.resize(1);
  o.progress = rec.hook();
  EXPECT_THROW((void)fit_model(d, o), Stop);
  EXPECT_FALSE(detail::progress_active());  // the scope was left by the exception
}

// The Gram matrix in panels (a hook active) equals the one-region computation bit for bit.
TEST(FitProgress, SteppedGramMatrixIsBitwiseTheSame) {
  const Index n = 4300;  // 9.2e6 lower entries: two panels of <= 8e6
  const RbfKernel k(1, 1.5);
  const PointSet p = k.prepare(testing::random_inputs(n, 1, 5));
  const Matrix plain = gram_symmetric(k, p);
  Recorder rec;
  const ProgressCallback hook = rec.hook();
  Matrix stepped;
  {
    const detail::ProgressScope scope(hook);
    stepped = gram_symmetric(k, p);
  }
  EXPECT_TRUE((stepped.array() == plain.array()).all());
  ASSERT_GE(rec.calls.size(), 2u);
  EXPECT_EQ(rec.calls.back().first, rec.calls.back().second);  // the last panel ends the block rows
}

// The tiled Cholesky in regions (a hook active) equals the one-region factorization bit for bit.
TEST(FitProgress, SteppedCholeskyIsBitwiseTheSame) {
  const Index n = 2000;  // 40 tile columns, 2.7e9 flops: >= 2 regions of >= 1e9 flops
  const RbfKernel k(2, 2.0);
  Matrix a = gram_symmetric(k, k.prepare(testing::random_inputs(n, 2, 6)));
  a.diagonal().array() += 1e-3;
  Matrix plain = a;
  ASSERT_EQ(cholesky_detail::factor_tiled(plain.data(), n, n, 50), -1);
  Recorder rec;
  const ProgressCallback hook = rec.hook();
  Matrix stepped = a;
  {
    const detail::ProgressScope scope(hook);
    ASSERT_EQ(cholesky_detail::factor_tiled(stepped.data(), n, n, 50), -1);
  }
  EXPECT_TRUE((stepped.triangularView<Eigen::Lower>().toDenseMatrix().array() ==
               plain.triangularView<Eigen::Lower>().toDenseMatrix().array())
                  .all());
  ASSERT_GE(rec.calls.size(), 2u);
  EXPECT_EQ(rec.calls.back(), std::make_pair(40 * 41 / 2, 40 * 41 / 2));  // all steps (k, j >= k) done
}

}  // namespace
}  // namespace dynkern
