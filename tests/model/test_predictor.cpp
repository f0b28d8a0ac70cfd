// The real-time Predictor: its predictions against naive kernel expansions
// written from SPEC §2 and against Model::predict, for every part kind, and
// the real-time properties — no heap allocation (counting replacements of
// operator new and malloc), no mutex, no OpenMP region — checked by
// interposing those functions in this test binary.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <pthread.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <new>
#include <vector>

#include "dynkern/core/threads.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/model/predictor.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/solvers/random_features.hpp"
#include "kernels/reference.hpp"
#include "solvers/feature_row.hpp"
#include "support/random_data.hpp"
#include "support/temp_dir.hpp"

// ---- counting hooks (this binary only) ----
// The replaced operator new takes its memory from malloc and delete gives it
// back with free, as the standard allows; GCC warns about the pairing.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::atomic<bool> g_counting{false};
// Set on the thread that runs `counted` (see the lock hook).
thread_local bool t_counting_thread = false;
std::atomic<long> g_allocations{0};
std::atomic<long> g_locks{0};
std::atomic<long> g_parallel_regions{0};
void note_allocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

void* operator new(std::size_t n) {
  note_allocation();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  note_allocation();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  note_allocation();
  if (void* p = std::aligned_alloc(static_cast<std::size_t>(a), (n + static_cast<std::size_t>(a) - 1) /
                                                                    static_cast<std::size_t>(a) *
                                                                    static_cast<std::size_t>(a))) {
    return p;
  }
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

// malloc itself (Eigen allocates with malloc, not operator new; throwing an
// exception allocates it with malloc too). Not under AddressSanitizer, which
// owns malloc.
#if defined(__SANITIZE_ADDRESS__)
#define DYNKERN_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DYNKERN_COUNT_MALLOC 0
#endif
#endif
#ifndef DYNKERN_COUNT_MALLOC
#define DYNKERN_COUNT_MALLOC 1
#endif

#if DYNKERN_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* malloc(std::size_t n) {
  note_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note_allocation();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note_allocation();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) {
  note_allocation();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  note_allocation();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  note_allocation();
  void* p = __libc_memalign(a, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

extern "C" int pthread_mutex_lock(pthread_mutex_t* m) {
  using Fn = int (*)(pthread_mutex_t*);
  static const Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "pthread_mutex_lock"));
#if defined(__clang__)
  // Clang build (libomp): idle OpenMP workers of earlier regions lock
  // pthread mutexes on their own schedule, so only the calling thread's locks
  // count here. The GCC builds (libgomp sleeps on futexes) count every thread.
  if (!t_counting_thread) return real(m);
#endif
  if (g_counting.load(std::memory_order_relaxed)) g_locks.fetch_add(1, std::memory_order_relaxed);
  return real(m);
}

// Every OpenMP region of the library (parallel and parallel-for) starts here.
extern "C" void GOMP_parallel(void (*fn)(void*), void* data, unsigned threads, unsigned flags) {
  using Fn = void (*)(void (*)(void*), void*, unsigned, unsigned);
  static const Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "GOMP_parallel"));
  if (g_counting.load(std::memory_order_relaxed)) g_parallel_regions.fetch_add(1, std::memory_order_relaxed);
  real(fn, data, threads, flags);
}

namespace dynkern {
namespace {

using test::naive_kernel;
using test::random_states;

struct Counts {
  long allocations, locks, regions;
};

// Runs f with the counters on.
template <class F>
Counts counted(F&& f) {
  g_allocations = 0;
  g_locks = 0;
  g_parallel_regions = 0;
  t_counting_thread = true;
  g_counting = true;
  f();
  g_counting = false;
  t_counting_thread = false;
  return {g_allocations.load(), g_locks.load(), g_parallel_regions.load()};
}

// A model of one expansion part per kernel of `params`, joints dealt round
// robin, random centres and coefficients, optional scalings.
Model expansion_model(const std::vector<KernelParams>& params, int N, Index m, bool scaled, std::uint64_t seed) {
  Model model;
  model.dof = N;
  test::TestRng rng(seed);
  const std::size_t parts = std::min<std::size_t>(params.size(), static_cast<std::size_t>(N));
  for (std::size_t p = 0; p < parts; ++p) {
    ExpansionPart part{Kernel(params[p]), {}, {}, random_states(m + static_cast<Index>(p), N, seed + p), Matrix(), {}, {}};
    for (int j = static_cast<int>(p); j < N; j += static_cast<int>(parts)) part.joints.push_back(j);
    part.lambda.assign(part.joints.size(), 1e-3);
    part.alpha = Matrix::NullaryExpr(part.centres.rows(), static_cast<Index>(part.joints.size()),
                                     [&](Index, Index) { return rng.uniform(-1.0, 1.0); });
    model.parts.push_back(std::move(part));
  }
  if (scaled) {
    model.input.divisor = Vector::NullaryExpr(3 * N, [&](Index) { return rng.uniform(0.5, 2.0); });
    model.target.offset = Vector::NullaryExpr(N, [&](Index) { return rng.uniform(-3.0, 3.0); });
    model.target.scale = Vector::NullaryExpr(N, [&](Index) { return rng.uniform(0.5, 4.0); });
  }
  model.finalize();
  return model;
}

// Naive prediction of an expansion model: Σ_j α_j·k(x, c_j) with SPEC §2's
// kernels, and Σ_j |α_j·k(x, c_j)| per joint (the scale of rounding errors).
void naive_expansion(const Model& model, const Vector& x, Vector& tau, Vector& magnitude) {
  Vector xs = x;
  if (!model.input.empty()) xs = x.cwiseQuotient(model.input.divisor);
  tau = Vector::Zero(model.dof);
  magnitude = Vector::Zero(model.dof);
  for (const ExpansionPart* expansion : model.parts_of<ExpansionPart>()) {
    const ExpansionPart& part = *expansion;
    KernelParams p = part.kernel.params();
    for (Index j = 0; j < part.centres.rows(); ++j) {
      const double k = naive_kernel(p, xs, part.centres.row(j).transpose());
      for (std::size_t c = 0; c < part.joints.size(); ++c) {
        tau[part.joints[c]] += part.alpha(j, static_cast<Index>(c)) * k;
        magnitude[part.joints[c]] += std::abs(part.alpha(j, static_cast<Index>(c)) * k);
      }
    }
  }
  if (!model.target.empty()) {
    tau = tau.cwiseProduct(model.target.scale) + model.target.offset;
    magnitude = magnitude.cwiseProduct(model.target.scale) + model.target.offset.cwiseAbs();
  }
}

Vector predict_one(Predictor& p, const Vector& x) {
  Vector tau = Vector::Constant(p.dof(), std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(p.predict(x.data(), tau.data()), Status::Successful);
  return tau;
}

TEST(Predictor, ExpansionsMatchNaiveKernelSums) {
  // m = 77 (not a multiple of the SIMD padding), every kernel, ignore_q,
  // with and without scalings.
  for (bool ignore : {false, true}) {
    for (const KernelParams& p : test::all_kernel_params(3, ignore)) {
      for (bool scaled : {false, true}) {
        const Model model = expansion_model({p}, 3, 77, scaled, 11);
        Predictor predictor(model);
        EXPECT_EQ(predictor.dof(), 3);
        EXPECT_EQ(predictor.input_size(), 9);
        const Matrix X = random_states(20, 3, 5);
        for (Index i = 0; i < X.rows(); ++i) {
          const Vector x = X.row(i).transpose();
          Vector want, mag;
          naive_expansion(model, x, want, mag);
          const Vector got = predict_one(predictor, x);
          for (int j = 0; j < 3; ++j) {
            EXPECT_NEAR(got[j], want[j], 1e-13 * mag[j] + 1e-300) << to_string(p.type) << " joint " << j;
          }
        }
      }
    }
  }
}

TEST(Predictor, AgreesWithModelPredictAcrossBlockBoundaries) {
  // Sizes around the padding (32) and the tile block (256), n = 1 included;
  // several parts with their own kernels (the per-joint choice of CV).
  const std::vector<KernelParams> params = test::all_kernel_params(4, false);
  for (Index m : {1, 31, 32, 33, 255, 256, 257, 700}) {
    const Model model = expansion_model(params, 4, m, true, 100 + static_cast<std::uint64_t>(m));
    Predictor predictor(model);
    const Matrix X = random_states(9, 4, 7);
    const Matrix batch = model.predict(X);
    for (Index i = 0; i < X.rows(); ++i) {
      const Vector got = predict_one(predictor, X.row(i).transpose());
      Vector want, mag;
      naive_expansion(model, X.row(i).transpose(), want, mag);
      for (int j = 0; j < 4; ++j) {
        EXPECT_NEAR(got[j], batch(i, j), 1e-12 * mag[j]) << "m = " << m << " joint " << j;
      }
    }
  }
}

TEST(Predictor, FittedExactAndNystromModels) {
  const Matrix X = random_states(150, 2, 21);
  Dataset d;
  d.dof = 2;
  d.X = X;
  d.tau = X.leftCols(2).array().sin() * 2.0 + X.middleCols(2, 2).array() * 0.3;
  const Matrix test = random_states(30, 2, 22);
  for (SolverKind solver : {SolverKind::Exact, SolverKind::Nystrom}) {
    for (KernelType type : {KernelType::Pol, KernelType::Rbf, KernelType::Rbfs, KernelType::Mkl}) {
      FitOptions o;
      KernelParams p;
      p.type = type;
      p.sigma = type == KernelType::Pol || type == KernelType::Mkl ? 1.0 : 2.0;
      p.ignore_q = {1};
      KernelParams p2 = p;
      p2.sigma *= 1.5;  // joint 2 has its own kernel: two parts
      o.joints = {{p, 1e-4}, {p2, 1e-3}};
      o.scale_inputs = o.standardize_targets = true;
      o.solver = solver;
      o.nystrom.rank = 40;
      const FitResult r = fit_model(d, o);
      ASSERT_EQ(r.status, Status::Successful) << r.message;
      Predictor predictor(r.model);
      const Matrix batch = r.model.predict(test);
      for (Index i = 0; i < test.rows(); ++i) {
        Vector want, mag;
        naive_expansion(r.model, test.row(i).transpose(), want, mag);
        const Vector got = predict_one(predictor, test.row(i).transpose());
        for (int j = 0; j < 2; ++j) {
          EXPECT_NEAR(got[j], want[j], 1e-12 * mag[j]) << to_string(solver) << " " << to_string(type);
          EXPECT_NEAR(got[j], batch(i, j), 1e-12 * mag[j]) << to_string(solver) << " " << to_string(type);
        }
      }
    }
  }
}

// Feature maps of every kind: rbf, rbfs, pol exact and random, mkl with
// exact and random pol parts, ignoring joint 1 or not.
struct MapCase {
  KernelParams params;
  PolFeatures pol;
};

std::vector<MapCase> map_cases() {
  std::vector<MapCase> out;
  for (bool ignore : {false, true}) {
    for (KernelParams p : test::all_kernel_params(3, ignore)) {
      if (p.type == KernelType::Pol || p.type == KernelType::Mkl) {
        out.push_back({p, PolFeatures::Exact});
        out.push_back({p, PolFeatures::Random});
      } else {
        out.push_back({p, PolFeatures::Auto});
      }
    }
  }
  return out;
}

TEST(Predictor, FeatureRowMatchesEvaluateFeatures) {
  const Matrix train = random_states(50, 3, 31);
  const Matrix X = random_states(25, 3, 32);
  for (const MapCase& mc : map_cases()) {
    RandomFeatureOptions o;
    o.features = 202;
    o.seed = 9;
    o.pol = mc.pol;
    const FeatureMap map = make_feature_map(Kernel(mc.params), train, o);
    const Matrix Z = evaluate_features(map, X);
    detail::FeatureRow row(map);
    ASSERT_EQ(row.dimension(), map.dimension());
    Vector z(map.dimension());
    for (Index i = 0; i < X.rows(); ++i) {
      const Vector x = X.row(i).transpose();
      row.evaluate(x.data(), z.data());
      for (Index f = 0; f < z.size(); ++f) {
        EXPECT_NEAR(z[f], Z(i, f), 1e-13 * (1.0 + std::abs(Z(i, f))))
            << to_string(mc.params.type) << " " << to_string(mc.pol) << " feature " << f;
      }
    }
  }
}

TEST(Predictor, FeatureModelsAgreeWithModelPredict) {
  const int N = 3;
  const Matrix train = random_states(50, N, 41);
  const Matrix X = random_states(15, N, 42);
  test::TestRng rng(43);
  for (const MapCase& mc : map_cases()) {
    RandomFeatureOptions o;
    o.features = 130;
    o.pol = mc.pol;
    Model model;
    model.dof = N;
    FeaturePart part;
    part.map = make_feature_map(Kernel(mc.params), train, o);
    part.joints = {0, 2};
    part.lambda = {1e-3, 1e-3};
    part.weights = Matrix::NullaryExpr(part.map.dimension(), 2, [&](Index, Index) { return rng.uniform(-1, 1); });
    model.parts.push_back(part);
    // Joint 2 by an expansion part: a model mixing both kinds.
    ExpansionPart ex{Kernel(test::all_kernel_params(N)[2]), {1}, {1e-3}, random_states(40, N, 44), Matrix(), {}, {}};
    ex.alpha = Matrix::NullaryExpr(40, 1, [&](Index, Index) { return rng.uniform(-1, 1); });
    model.parts.push_back(ex);
    model.target.offset = Vector::Constant(N, 0.5);
    model.target.scale = Vector::Constant(N, 2.0);
    model.finalize();
    Predictor predictor(model);
    EXPECT_EQ(predictor.feature_count(), part.map.dimension());
    const Matrix batch = model.predict(X);
    const Matrix Z = evaluate_features(part.map, X);
    for (Index i = 0; i < X.rows(); ++i) {
      const Vector got = predict_one(predictor, X.row(i).transpose());
      for (int c = 0; c < 2; ++c) {
        // Rounding scale: Σ_f |z_f·w_f| (times the target scale).
        const double mag = 2.0 * (Z.row(i).transpose().cwiseProduct(part.weights.col(c))).cwiseAbs().sum() + 0.5;
        EXPECT_NEAR(got[part.joints[c]], batch(i, part.joints[c]), 1e-12 * mag)
            << to_string(mc.params.type) << " " << to_string(mc.pol);
      }
      Vector want, mag;  // joint 2: the expansion part, against the naive sum
      naive_expansion(model, X.row(i).transpose(), want, mag);
      EXPECT_NEAR(got[1], want[1], 1e-12 * mag[1]);
      EXPECT_NEAR(got[1], batch(i, 1), 1e-12 * mag[1]);
    }
  }
}

// A model with a sparse + low-rank part of each radius (joints 1, 2: the
// residual part exercised) and, when `mixed`, joint 3 by an expansion part
// and joint 4 by a feature part: every kind in one model.
Model sparse_model(bool mixed) {
  const int N = 4;
  const Dataset train = testing::random_dataset(300, N, 61, 1.0, 1.0);
  FitOptions o;
  KernelParams p;
  p.type = KernelType::Rbfs;
  p.sigma = 3.0;
  o.solver = SolverKind::SparseLowRank;
  o.sparse.rank = 25;
  o.scale_inputs = o.standardize_targets = true;
  o.joints = {{p, 1e-2, 1.2}, {p, 1e-2, 2.0}, {p, 1e-2, 1.2}, {p, 1e-2, 1.2}};
  FitResult r = fit_model(train, o);
  EXPECT_EQ(r.status, Status::Successful) << r.message;
  if (!mixed) return r.model;
  // Joints 3 and 4 move to an expansion and a feature part of their own.
  Model m = r.model;
  m.parts.clear();
  SparseLowRankPart sparse = std::get<SparseLowRankPart>(r.model.parts[0]);  // joints 1, 3, 4 (radius 1.2)
  sparse.joints = {0};
  sparse.lambda = {1e-2};
  sparse.alpha = sparse.alpha.leftCols(1).eval();
  sparse.centre_weights = sparse.centre_weights.leftCols(1).eval();
  sparse.variance.signal.resize(1);  // the variance record follows its joints
  m.parts.push_back(sparse);
  m.parts.push_back(r.model.parts[1]);  // joint 2 (radius 2)
  test::TestRng rng(62);
  ExpansionPart ex{Kernel(test::all_kernel_params(N)[0]), {2}, {1e-3}, random_states(45, N, 63), Matrix(), {}, {}};
  ex.alpha = Matrix::NullaryExpr(45, 1, [&](Index, Index) { return rng.uniform(-1, 1); });
  m.parts.push_back(ex);
  RandomFeatureOptions fo;
  fo.features = 64;
  FeaturePart fp;
  fp.map = make_feature_map(Kernel(test::all_kernel_params(N)[2]), train.X, fo);
  fp.joints = {3};
  fp.lambda = {1e-3};
  fp.weights = Matrix::NullaryExpr(fp.map.dimension(), 1, [&](Index, Index) { return rng.uniform(-1, 1); });
  m.parts.push_back(fp);
  m.finalize();
  return m;
}

// An upper bound on the magnitude of the terms each joint's prediction sums
// (the scale of its rounding errors), from naive products: for a sparse part
// Σ_c |k(x,c) w_c| + Σ_j |α_j|·(k(x, x_j) + Σ_c |k(x,c) g_jc|) over all j;
// for the others the sums of |α k| and |z w|.
Matrix term_magnitudes(const Model& m, const Matrix& Xt) {
  const Matrix X = m.input.apply(Xt);
  Matrix S = Matrix::Zero(Xt.rows(), m.dof);
  for (const ModelPart& any : m.parts) {
    Matrix T;
    if (const auto* p = std::get_if<SparseLowRankPart>(&any)) {
      const PointSet x = p->kernel.prepare(X);
      const Matrix kc = gram_cross(p->kernel, x, p->prepared_centres).cwiseAbs();
      const Matrix kt = gram_cross(p->kernel, x, p->prepared_train).cwiseAbs();
      const Matrix kg = kc * p->residual_basis.cwiseAbs();
      T = kc * p->centre_weights.cwiseAbs() + (kt + kg) * p->alpha.cwiseAbs();
    } else if (const auto* e = std::get_if<ExpansionPart>(&any)) {
      T = gram_cross(e->kernel, e->kernel.prepare(X), e->prepared).cwiseAbs() * e->alpha.cwiseAbs();
    } else {
      const auto& f = std::get<FeaturePart>(any);
      T = evaluate_features(f.map, X).cwiseAbs() * f.weights.cwiseAbs();
    }
    for (std::size_t c = 0; c < part_joints(any).size(); ++c) S.col(part_joints(any)[c]) = T.col(static_cast<Index>(c));
  }
  if (!m.target.empty()) S = S.array().rowwise() * m.target.scale.transpose().array();
  return S;
}

TEST(Predictor, SparseLowRankAndMixedModelsAgreeWithModelPredict) {
  testing::TempDir dir;
  for (bool mixed : {false, true}) {
    const Model model = sparse_model(mixed);
    ASSERT_FALSE(model.parts_of<SparseLowRankPart>().empty());
    // The same through the model file.
    const std::string path = dir.file(mixed ? "mixed.dkm" : "sparse.dkm");
    save_model(path, model);
    const Model loaded = load_model(path);
    const Matrix X = random_states(40, 4, 64).array() * 0.5;  // near the training states: neighbours found
    const Matrix batch = model.predict(X);
    const Matrix scale = term_magnitudes(model, X);
    Predictor direct(model);
    Predictor from_file(loaded);
    EXPECT_EQ(direct.sample_count(), model.sparse_sample_count());
    for (Index i = 0; i < X.rows(); ++i) {
      const Vector a = predict_one(direct, X.row(i).transpose());
      const Vector b = predict_one(from_file, X.row(i).transpose());
      for (int j = 0; j < 4; ++j) {
        EXPECT_NEAR(a[j], batch(i, j), 1e-12 * scale(i, j)) << (mixed ? "mixed" : "sparse") << " row " << i << " joint " << j;
        EXPECT_EQ(a[j], b[j]);  // the file keeps every bit
      }
    }
  }
}

TEST(Predictor, PredictAllocatesNothingLocksNothingAndStaysOffOpenMp) {
  set_num_threads(2);  // the predictor must not use the team even when it may
  const int N = 7;
  const Model expansion = expansion_model(test::all_kernel_params(N), N, 300, true, 51);
  const Matrix train = random_states(40, N, 52);
  Model features;
  features.dof = N;
  RandomFeatureOptions o;
  o.features = 200;
  o.pol = PolFeatures::Random;
  test::TestRng rng(53);
  for (int k = 0; k < 4; ++k) {
    FeaturePart part;
    part.map = make_feature_map(Kernel(test::all_kernel_params(N)[static_cast<std::size_t>(k)]), train, o);
    for (int j = k; j < N; j += 4) part.joints.push_back(j);
    part.lambda.assign(part.joints.size(), 1e-3);
    part.weights = Matrix::NullaryExpr(part.map.dimension(), static_cast<Index>(part.joints.size()),
                                       [&](Index, Index) { return rng.uniform(-1, 1); });
    features.parts.push_back(part);
  }
  features.finalize();
  const Matrix X = random_states(50, N, 54);
  // The sparse + low-rank and mixed models have N = 4: their own inputs.
  const Model sparse = sparse_model(false), mixed = sparse_model(true);
  const Matrix X4 = random_states(50, 4, 55).array() * 0.5;
  // An expansion with the physics mean added (a RigidBodyPart: its RNEA and
  // friction on every joint, through the model's scalings).
  Model mean = expansion;
  RigidBodyPart rigid;
  rigid.robot = random_robot(N, 56);
  rigid.parameters = rigid.robot.parameters();
  for (int j = 0; j < N; ++j) rigid.joints.push_back(j);
  rigid.lambda.assign(static_cast<std::size_t>(N), 0.0);
  mean.parts.push_back(rigid);
  mean.finalize();
  for (const Model* model : {&expansion, static_cast<const Model*>(&features), &sparse, &mixed, static_cast<const Model*>(&mean)}) {
    SCOPED_TRACE(model == &mean ? "expansion + rigid-body mean" : model == &expansion ? "expansion" : "other");
    const int Nm = model->dof;
    const Matrix& Xm = Nm == N ? X : X4;
    Predictor predictor(*model);
    std::vector<double> x(static_cast<std::size_t>(3 * Nm));
    std::vector<double> tau(static_cast<std::size_t>(Nm));
    std::vector<double> bad(static_cast<std::size_t>(3 * Nm), std::numeric_limits<double>::quiet_NaN());
    int ok = 0;
    const Counts c = counted([&] {
      for (int rep = 0; rep < 4; ++rep) {
        for (Index i = 0; i < Xm.rows(); ++i) {
          for (int k = 0; k < 3 * Nm; ++k) x[static_cast<std::size_t>(k)] = Xm(i, k);
          ok += predictor.predict(x.data(), tau.data()) == Status::Successful;
          ok += predictor.predict(std::span<const double>(x), std::span<double>(tau)) == Status::Successful;
        }
        // Failures allocate nothing either (no exception is thrown).
        ok -= predictor.predict(bad.data(), tau.data()) == Status::Successful;
        ok -= predictor.predict(std::span<const double>(x).first(3), std::span<double>(tau)) == Status::Successful;
      }
    });
    EXPECT_EQ(ok, 4 * 2 * Xm.rows());
    EXPECT_EQ(c.allocations, 0);
    EXPECT_EQ(c.locks, 0);
    EXPECT_EQ(c.regions, 0);
  }
  set_num_threads(0);
}

TEST(Predictor, TheHooksCount) {
  // The counters above can fail: an Eigen allocation (malloc), a std::mutex,
  // an OpenMP region of the library (the tile engine above its threshold).
  set_num_threads(2);
  std::mutex mutex;
  const PointSet points = Kernel(test::all_kernel_params(2)[2]).prepare(random_states(800, 2, 56));
  const Counts c = counted([&] {
    Vector v(1000);
    v.setZero();
    mutex.lock();
    mutex.unlock();
    (void)gram_symmetric(Kernel(test::all_kernel_params(2)[2]), points);
  });
  EXPECT_GT(c.allocations, 0);
  EXPECT_GT(c.locks, 0);
#if defined(__clang__)
  // Clang's OpenMP runtime (libomp) enters regions through __kmpc_fork_call,
  // not GOMP_parallel: the region hook counts nothing in a Clang build (the
  // sanitizer/fuzz build), so "no OpenMP" is checked by the GCC builds only.
  GTEST_SKIP() << "GOMP_parallel hook not used by libomp";
#else
  EXPECT_GT(c.regions, 0);
#endif
  set_num_threads(0);
}

TEST(Predictor, NonFiniteInputIsAStatusAndLeavesTauAlone) {
  const Model model = expansion_model(test::all_kernel_params(2), 2, 40, true, 61);
  Predictor predictor(model);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int c = 0; c < 6; ++c) {
    for (double bad : {nan, inf, -inf}) {
      std::vector<double> x(6, 0.1);
      x[static_cast<std::size_t>(c)] = bad;
      double tau[2] = {123.0, 456.0};
      EXPECT_EQ(predictor.predict(x.data(), tau), Status::InvalidInput);
      EXPECT_EQ(tau[0], 123.0);
      EXPECT_EQ(tau[1], 456.0);
    }
  }
  double tau[2] = {1.0, 2.0};
  const double x[6] = {0, 0, 0, 0, 0, 0};
  EXPECT_EQ(predictor.predict(nullptr, tau), Status::InvalidInput);
  EXPECT_EQ(predictor.predict(x, nullptr), Status::InvalidInput);
  EXPECT_EQ(predictor.predict(std::span<const double>(x, 5), std::span<double>(tau, 2)), Status::InvalidInput);
  EXPECT_EQ(predictor.predict(std::span<const double>(x, 6), std::span<double>(tau, 1)), Status::InvalidInput);
  EXPECT_EQ(predictor.predict(std::span<const double>(x, 6), std::span<double>(tau, 2)), Status::Successful);
  EXPECT_TRUE(std::isfinite(tau[0]) && std::isfinite(tau[1]));
}

TEST(Predictor, OverflowIsANumericalIssueNotNaN) {
  // pol: (⟨q̇, q̇'⟩/N)² overflows for |q̇| ~ 1e160; the Gaussian kernels
  // just underflow to 0 (finite). Neither may come out as NaN.
  KernelParams pol;
  pol.type = KernelType::Pol;
  pol.dof = 2;
  pol.sigma = 1.0;
  KernelParams rbfs = pol;
  rbfs.type = KernelType::Rbfs;
  for (const KernelParams& p : {pol, rbfs}) {
    const Model model = expansion_model({p}, 2, 30, false, 71);
    Predictor predictor(model);
    for (double big : {1e160, 1e300}) {
      const double x[6] = {0.1, 0.2, big, -big, 0.3, 0.4};
      double tau[2] = {7.0, 8.0};
      const Status s = predictor.predict(x, tau);
      if (p.type == KernelType::Pol) {
        EXPECT_EQ(s, Status::NumericalIssue);
        EXPECT_EQ(tau[0], 7.0);
      } else {
        EXPECT_EQ(s, Status::Successful);
        EXPECT_EQ(tau[0], 0.0);  // exp(−huge) = 0: nothing is near the centres
      }
    }
    // Tiny magnitudes are ordinary inputs.
    const double x[6] = {1e-150, -1e-150, 1e-150, 1e-300, 0.0, -1e-200};
    double tau[2];
    EXPECT_EQ(predictor.predict(x, tau), Status::Successful);
    EXPECT_TRUE(std::isfinite(tau[0]) && std::isfinite(tau[1]));
  }
}

TEST(Predictor, DeterministicMovableAndIndependentOfTheModel) {
  const Matrix X = random_states(5, 3, 81);
  std::vector<Vector> first;
  Predictor moved = [&] {
    const Model model = expansion_model(test::all_kernel_params(3), 3, 100, true, 82);
    Predictor p(model);
    for (Index i = 0; i < X.rows(); ++i) first.push_back(predict_one(p, X.row(i).transpose()));
    return p;  // the model dies here
  }();
  for (Index i = 0; i < X.rows(); ++i) {
    const Vector again = predict_one(moved, X.row(i).transpose());
    EXPECT_TRUE((again.array() == first[static_cast<std::size_t>(i)].array()).all());
  }
  EXPECT_GT(moved.memory_bytes(), 0u);
  EXPECT_EQ(moved.centre_count() % 32, 0);
}

// Fitted models of every solver with their variance (N = 3, per-joint λ so
// that parts hold several factors; the sparse + low-rank one near its data).
std::vector<Model> variance_models() {
  const int N = 3;
  const Dataset train = testing::random_dataset(150, N, 71, 1.0, 1.0);
  std::vector<Model> out;
  for (SolverKind solver : {SolverKind::Exact, SolverKind::Nystrom, SolverKind::RandomFeatures, SolverKind::SparseLowRank}) {
    FitOptions o;
    o.solver = solver;
    o.store_variance = true;
    o.scale_inputs = o.standardize_targets = true;
    o.nystrom.rank = 40;
    o.features.features = 60;
    o.sparse.rank = 20;
    const double r = solver == SolverKind::SparseLowRank ? 2.0 : 0.0;
    const std::vector<KernelParams> k = test::all_kernel_params(N);
    o.joints = {{k[2], 1e-3, r}, {k[2], 4e-3, r}, {solver == SolverKind::SparseLowRank ? k[2] : k[3], 1e-2, r}};
    FitResult fit = fit_model(train, o);
    EXPECT_EQ(fit.status, Status::Successful) << fit.message;
    EXPECT_TRUE(fit.model.has_variance());
    out.push_back(std::move(fit.model));
  }
  // The physics mean with its parameter covariance, alone and under an exact
  // part with scaled inputs and standardised targets (its regressor pass).
  for (const bool kernel : {false, true}) {
    FitOptions o;
    o.mean = MeanOptions{random_robot(N, 75), {}};
    o.mean->identify.consistency = MeanConsistency::None;  // the torques are random, not a robot's
    o.store_variance = true;
    if (kernel) {
      o.scale_inputs = o.standardize_targets = true;
      o.joints = {{test::all_kernel_params(N)[2], 1e-3, 0.0}};
    }
    FitResult fit = fit_model(train, o);
    EXPECT_EQ(fit.status, Status::Successful) << fit.message;
    EXPECT_TRUE(fit.model.has_variance());
    fit.model.solver += kernel ? " + rigid-body mean" : " (rigid-body mean)";
    out.push_back(std::move(fit.model));
  }
  return out;
}

TEST(Predictor, VarianceEqualsTheBatchPath) {
  const Matrix X = random_states(25, 3, 72).array() * 0.5;
  for (const Model& model : variance_models()) {
    SCOPED_TRACE(model.solver);
    Predictor predictor(model);
    ASSERT_TRUE(predictor.has_variance());
    const Vector noise = model.noise_variance();
    for (Uncertainty kind : {Uncertainty::Latent, Uncertainty::Predictive}) {
      const PredictionWithStd batch = model.predict_with_std(X, kind);
      ASSERT_EQ(batch.status, Status::Successful) << batch.message;
      const PredictionWithStd prior = model.predict_with_std(X * 1e3, Uncertainty::Latent);  // far: the prior scale
      for (Index i = 0; i < X.rows(); ++i) {
        Vector tau(3), sd(3);
        ASSERT_EQ(predictor.predict(X.row(i).transpose().eval().data(), tau.data(), sd.data(), kind), Status::Successful);
        for (int j = 0; j < 3; ++j) {
          const double scale = prior.std.col(j).maxCoeff() * prior.std.col(j).maxCoeff() + noise[j];
          EXPECT_NEAR(sd[j] * sd[j], batch.std(i, j) * batch.std(i, j), 1e-10 * scale) << "row " << i << " joint " << j;
          EXPECT_NEAR(tau[j], batch.mean(i, j), 1e-9 * (1.0 + std::abs(batch.mean(i, j))));
        }
      }
    }
  }
}

TEST(Predictor, VarianceAllocatesNothingLocksNothingAndStaysOffOpenMp) {
  set_num_threads(2);
  const Matrix X = random_states(20, 3, 73).array() * 0.5;
  for (const Model& model : variance_models()) {
    Predictor predictor(model);
    std::vector<double> x(9), tau(3), sd(3);
    std::vector<double> bad(9, std::numeric_limits<double>::quiet_NaN());
    int ok = 0;
    const Counts c = counted([&] {
      for (Index i = 0; i < X.rows(); ++i) {
        for (int k = 0; k < 9; ++k) x[static_cast<std::size_t>(k)] = X(i, k);
        ok += predictor.predict(x.data(), tau.data(), sd.data(), Uncertainty::Predictive) == Status::Successful;
        ok += predictor.predict(std::span<const double>(x), std::span<double>(tau), std::span<double>(sd),
                                Uncertainty::Latent) == Status::Successful;
      }
      ok -= predictor.predict(bad.data(), tau.data(), sd.data()) == Status::Successful;
      ok -= predictor.predict(std::span<const double>(x), std::span<double>(tau), std::span<double>(sd).first(2)) ==
            Status::Successful;
    });
    EXPECT_EQ(ok, 2 * X.rows()) << model.solver;
    EXPECT_EQ(c.allocations, 0) << model.solver;
    EXPECT_EQ(c.locks, 0) << model.solver;
    EXPECT_EQ(c.regions, 0) << model.solver;
  }
  set_num_threads(0);
}

TEST(Predictor, WithoutVarianceTheCallIsNotComputed) {
  const Model model = variance_models().front();
  Predictor without(model, false);
  EXPECT_FALSE(without.has_variance());
  const Model plain = expansion_model(test::all_kernel_params(3), 3, 30, true, 74);
  Predictor none(plain);
  EXPECT_FALSE(none.has_variance());
  std::vector<double> x(9, 0.1), tau, sd;
  for (Predictor* p : {&without, &none}) {
    tau.assign(3, -7.0);
    sd.assign(3, -7.0);
    EXPECT_EQ(p->predict(x.data(), tau.data(), sd.data()), Status::NotComputed);
    EXPECT_EQ(tau[0], -7.0);  // nothing written
    EXPECT_EQ(sd[0], -7.0);
    EXPECT_EQ(p->predict(x.data(), tau.data()), Status::Successful);  // the mean still works
  }
  EXPECT_LT(without.memory_bytes(), Predictor(model).memory_bytes());
}

TEST(Predictor, RejectsInvalidModels) {
  Model empty;
  EXPECT_THROW(Predictor{empty}, InvalidArgument);
  Model model = expansion_model(test::all_kernel_params(2), 2, 10, false, 91);
  std::get<ExpansionPart>(model.parts[0]).joints = {0};  // joint 2 predicted by no part... and joint 1 twice
  std::get<ExpansionPart>(model.parts[1]).joints = {0};
  EXPECT_THROW(Predictor{model}, InvalidArgument);
}

}  // namespace
}  // namespace dynkern
