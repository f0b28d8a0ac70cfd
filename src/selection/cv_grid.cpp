// The cross-validation grids: defaults (the median heuristic), validation and
// the enumeration of kernel configurations.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/selection/cv.hpp"
#include "core/numbers.hpp"

namespace dynkern {

namespace {


// The rows of the fixed, seeded subsample the median heuristic looks at:
// the first min(n, 256) entries of a permutation of the n rows.
std::vector<Index> median_sample(Index n) {
  Rng rng(0x6d656469616eULL);  // fixed: the grid must not depend on any user seed
  std::vector<Index> idx = random_permutation(n, rng);
  idx.resize(static_cast<std::size_t>(std::min<Index>(n, 256)));
  return idx;
}

// Median of ‖φ(x_a) − φ(x_b)‖²/2 over the pairs a < b of the sample's rows
// (the "median heuristic" bandwidth of a Gaussian kernel).
double median_half_sq_distance(const PointSet& sample) {
  const Index m = sample.size();
  std::vector<double> d;
  d.reserve(static_cast<std::size_t>(m * (m - 1) / 2));
  for (Index a = 0; a < m; ++a) {
    for (Index b = a + 1; b < m; ++b) d.push_back(0.5 * (sample.features.row(a) - sample.features.row(b)).squaredNorm());
  }
  if (d.empty()) return 1.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  const double med = d[d.size() / 2];
  return med > 0.0 && std::isfinite(med) ? med : 1.0;
}

// The median heuristic s of a kernel family on the sample's input rows
// (in sample order): rbf on the raw map (of every column on general data),
// rbfs (and mkl's rbfs part) on (cos q, sin q, q̇, q̈).
double median_heuristic_of_sample(KernelType type, const MatrixCRef& sample, const JointSelection& joints) {
  if (joints.dof() == 0) {
    return median_half_sq_distance(RbfKernel::general(static_cast<int>(sample.cols()), 1.0).prepare(sample));
  }
  if (type == KernelType::Rbf) return median_half_sq_distance(RbfKernel(joints.dof(), 1.0, joints).prepare(sample));
  return median_half_sq_distance(RbfsKernel(joints.dof(), 1.0, joints).prepare(sample));
}

double median_heuristic(KernelType type, const MatrixCRef& X, const JointSelection& joints) {
  return median_heuristic_of_sample(type, X(median_sample(X.rows()), Eigen::all), joints);
}

std::vector<double> scaled(const std::vector<double>& multipliers, double s) {
  std::vector<double> v;
  for (double m : multipliers) v.push_back(m * s);
  return v;
}

// Values of a given grid (an empty grid takes the defaults and is not checked here).
void check_values(const std::vector<double>& g, const char* name, double lo, bool lo_open, double hi) {
  for (double v : g) {
    const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
    if (!ok) {
      throw_invalid(name, std::string("values ") + (lo_open ? "> " : ">= ") + format_value(lo) +
                              (std::isfinite(hi) ? " and <= " + format_value(hi) : ""), format_value(v));
    }
  }
}

}  // namespace

namespace {

// The default grids, the median heuristic from `heuristic()` (called at most
// once per grid it makes).
CvGrid defaults_with(KernelType type, const std::function<double()>& heuristic) {
  CvGrid g;
  g.lambda = kDefaultLambdaGrid;
  switch (type) {
    case KernelType::Pol: g.sigma = kDefaultPolSigmaGrid; break;
    case KernelType::Rbf:
    case KernelType::Rbfs: g.sigma = scaled(kDefaultMedianMultiples, heuristic()); break;
    case KernelType::Mkl:
      g.sigma = kDefaultMklPolSigmaGrid;
      g.sigma_rbfs = scaled(kDefaultMklMedianMultiples, heuristic());
      g.delta = kDefaultMklDeltaGrid;
      break;
  }
  return g;
}

// `with_defaults` with the median heuristic from `heuristic()`.
CvGrid fill_defaults(const CvGrid& given, KernelType type, const std::function<double()>& heuristic) {
  CvGrid g = given;
  const bool mkl = type == KernelType::Mkl;
  if (!g.median_multiples.empty() && type != KernelType::Pol) {
    std::vector<double>& target = mkl ? g.sigma_rbfs : g.sigma;
    if (target.empty()) target = scaled(g.median_multiples, heuristic());
  }
  // mkl's explicit (σ_pol, σ_rbfs) pairs replace both σ grids.
  const bool pairs = mkl && !g.sigma_pairs.empty();
  const bool need = (!pairs && g.sigma.empty()) || g.lambda.empty() ||
                    (mkl && ((!pairs && g.sigma_rbfs.empty()) || g.delta.empty()));
  if (!need) return g;
  const CvGrid d = defaults_with(type, heuristic);
  if (!pairs && g.sigma.empty()) g.sigma = d.sigma;
  if (g.lambda.empty()) g.lambda = d.lambda;
  if (mkl) {
    if (!pairs && g.sigma_rbfs.empty()) g.sigma_rbfs = d.sigma_rbfs;
    if (g.delta.empty()) g.delta = d.delta;
  }
  return g;
}

}  // namespace

CvGrid CvGrid::defaults(KernelType type, const MatrixCRef& X, const JointSelection& joints) {
  return defaults_with(type, [&] { return median_heuristic(type, X, joints); });
}

CvGrid CvGrid::with_defaults(KernelType type, const MatrixCRef& X, const JointSelection& joints) const {
  return fill_defaults(*this, type, [&] { return median_heuristic(type, X, joints); });
}

CvGrid CvGrid::with_defaults(KernelType type, const distributed::Partition& rows, const MatrixCRef& X,
                             const JointSelection& joints) const {
  // The sample's rows gathered from their ranks (every rank asks alike: the
  // grids to fill are the same everywhere).
  return fill_defaults(*this, type, [&] {
    const Matrix sample = distributed::gather_rows(rows, X, median_sample(rows.total));
    return median_heuristic_of_sample(type, sample, joints);
  });
}

void CvGrid::validate(KernelType type) const {
  const bool mkl = type == KernelType::Mkl;
  if (!median_multiples.empty()) {
    if (type == KernelType::Pol) throw_invalid("median multiples", "rbf, rbfs or mkl (pol's sigma has no median heuristic)", "pol");
    check_values(median_multiples, "median multiples", 0.0, true, kInf);
    if (mkl ? !sigma_rbfs.empty() : !sigma.empty()) {
      throw InvalidArgument(std::string("median multiples and the ") + (mkl ? "sigma_rbfs" : "sigma") +
                            " grid both given: use one of them");
    }
  }
  check_values(sigma, "sigma grid", 0.0, true, kInf);
  check_values(lambda, "lambda grid", 0.0, false, kInf);
  check_values(taper_radius, "taper radius grid", 0.0, true, kInf);
  if (mkl) {
    check_values(sigma_rbfs, "sigma_rbfs grid", 0.0, true, kInf);
    check_values(delta, "delta grid", 0.0, false, 1.0);
    for (const auto& [sp, sr] : sigma_pairs) {
      check_values({sp}, "sigma pair (pol)", 0.0, true, kInf);
      check_values({sr}, "sigma pair (rbfs)", 0.0, true, kInf);
    }
  }
}

std::vector<std::pair<double, double>> CvGrid::mkl_pairs() const {
  std::vector<std::pair<double, double>> pairs = sigma_pairs;
  if (pairs.empty()) {
    for (double sp : sigma) {
      for (double sr : sigma_rbfs) pairs.emplace_back(sp, sr);
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return pairs;
}

std::vector<KernelParams> CvGrid::kernel_configs(KernelType type, int dof, const JointSelection& joints,
                                                 int inputs) const {
  KernelParams base;
  base.type = type;
  base.dof = inputs > 0 ? 0 : dof;
  base.inputs = inputs;
  base.ignore_q = joints.ignored();
  std::vector<KernelParams> configs;
  if (type == KernelType::Mkl) {
    for (const auto& [sp, sr] : mkl_pairs()) {
      for (double d : delta) {
        KernelParams p = base;
        p.sigma = sp;
        p.sigma_rbfs = sr;
        p.delta = d;
        configs.push_back(p);
      }
    }
  } else {
    for (double s : sigma) {
      KernelParams p = base;
      p.sigma = s;
      configs.push_back(p);
    }
  }
  return configs;
}

}  // namespace dynkern
