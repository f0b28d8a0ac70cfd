#include "identification/boundary.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "core/symmetric_eigen.hpp"
#include "identification/consistent_fit.hpp"
#include "identification/packing.hpp"

namespace dynkern::detail {

namespace {

// Rank thresholds, relative to the largest pivot: the face's equations (unit
// friction rows, unit-norm rows of a link's image) and the objective on the
// face, whose structurally unseen directions come out near 1e-16 while the
// weakest excited ones stay far above 1e-10.
constexpr double kFaceRankTolerance = 1e-10;
constexpr double kObjectiveRankTolerance = 1e-10;
// An eigenvalue of a face point's scaled pseudo-inertia at or below this
// times the link's size is rounding of 0 (or a violation): held.
constexpr double kRoundingLevel = 1e-14;
// Rounds of extend_face at most (each adds at least one equation).
constexpr int kMaxExtensions = 12;

// The packed sym(x·yᵀ): its dot product with pack(J) is xᵀJy.
Eigen::Matrix<double, kPacked, 1> packed_outer(const Eigen::Vector4d& x, const Eigen::Vector4d& y) {
  const Eigen::Matrix4d s = 0.5 * (x * y.transpose() + y * x.transpose());
  Eigen::Matrix<double, kPacked, 1> v;
  pack(s, v.data());
  return v;
}

// The face's equations C·π = 0: e_kᵀ for a held entry; for a held link with
// null space V, vₐᵀJ̃v_b = 0 (a ≤ b): VᵀJ̃V = 0, the tangent space at J̃ of the
// matrices of J̃'s rank (J̃·V = 0 would also pin V, which the optimum may
// turn: fit_on_face re-derives V from each solution instead).
Matrix face_equations(const ConsistencyGeometry& g, const ConeFace& face) {
  Matrix c = Matrix::Zero(face.equations(), g.map.parameters);
  Index row = 0;
  for (Index k : face.zero_entries) c(row++, g.map.nonnegative[static_cast<std::size_t>(k)]) = 1.0;
  for (std::size_t f = 0; f < face.links.size(); ++f) {
    const auto image = g.m.middleRows(kPacked * face.links[f], kPacked);
    const Eigen::Matrix4d& q = face.eigenvectors[f];
    const int k = face.nullity[f];
    for (int a = 0; a < k; ++a) {
      for (int b = a; b < k; ++b) c.row(row++) = packed_outer(q.col(a), q.col(b)).transpose() * image;
    }
  }
  return c;
}

// An orthonormal basis of {π : C·π = 0}.
Matrix face_basis(const Matrix& c, Index p) {
  if (c.rows() == 0) return Matrix::Identity(p, p);
  Eigen::ColPivHouseholderQR<Matrix> qr(c.transpose());
  qr.setThreshold(kFaceRankTolerance);
  const Index r = qr.rank();
  const Matrix q = qr.householderQ();
  return q.rightCols(p - r);
}

bool inside_cone(const ConsistencyGeometry& g, const Vector& s) {
  const Index links = static_cast<Index>(g.map.links.size());
  for (Index i = 0; i < links; ++i) {
    if (!(symmetric_eigen<Eigen::Matrix4d>(unpack(s.data() + kPacked * i), false).values(0) > 0.0)) return false;
  }
  for (Index k = 0; k < static_cast<Index>(g.map.nonnegative.size()); ++k) {
    if (!(s(kPacked * links + k) >= 0.0)) return false;
  }
  return true;
}

// The objective restricted to π = Z·w is ½‖R(E·Z·w − β̂)‖² (A = RᵀR); among
// its minimisers the one closest to `target` in the metric H₂ is found
// with w = L⁻ᵀ(u_ref + δ) (ZᵀH₂Z = LLᵀ, u_ref the target's coordinates) and
// δ the minimum-norm least-squares solution of a complete orthogonal
// decomposition, which sees the objective's conditioning, not its square.
bool solve_on_face(const ConsistencyGeometry& g, const BaseObjective& objective, const ConeFace& face,
                   const Vector& target, Vector& pi) {
  const Matrix z = face_basis(face_equations(g, face), g.map.parameters);
  if (z.cols() == 0) return false;
  const Eigen::LLT<Matrix> metric(z.transpose() * g.metric * z);
  const Eigen::LLT<Matrix> curvature(objective.curvature);
  if (metric.info() != Eigen::Success || curvature.info() != Eigen::Success) return false;
  const Matrix r = curvature.matrixU();
  const Vector u_ref = metric.matrixL().solve(z.transpose() * (g.metric * target));
  // E·Z·L⁻ᵀ, the base parameters of the face's metric coordinates.
  const Matrix ezl = metric.matrixU().solve<Eigen::OnTheRight>(objective.combination * z);
  Eigen::CompleteOrthogonalDecomposition<Matrix> cod(ezl.rows(), ezl.cols());
  cod.setThreshold(kObjectiveRankTolerance);
  cod.compute(r * ezl);
  const Vector delta = cod.solve(r * (objective.beta - ezl * u_ref));
  pi = z * metric.matrixU().solve(u_ref + delta);
  return pi.allFinite();
}

// Adds to the face what the face point violates: entries below 0 and, per
// link, eigenvalues at or below rounding (kRoundingLevel × the link's size)
// beyond the held ones; turns each held link's V to the point's own null
// space. Returns whether the face must be solved again: something was added,
// or a held eigenvalue is below −rounding (V has not settled).
bool extend_face(const ConsistencyGeometry& g, const Vector& pi, ConeFace& face) {
  const Vector s = g.m * pi;
  bool grew = false;
  const Index links = static_cast<Index>(g.map.links.size());
  for (Index i = 0; i < links; ++i) {
    const SymmetricEigen<Eigen::Matrix4d> eig = symmetric_eigen<Eigen::Matrix4d>(unpack(s.data() + kPacked * i));
    int k = 0;
    while (k < 4 && eig.values(k) <= kRoundingLevel * g.link_size[static_cast<std::size_t>(i)]) ++k;
    const double rounding = kRoundingLevel * g.link_size[static_cast<std::size_t>(i)];
    const auto at = std::find(face.links.begin(), face.links.end(), i);
    const std::size_t f = static_cast<std::size_t>(at - face.links.begin());
    if (at != face.links.end() && k <= face.nullity[f]) {
      face.eigenvectors[f] = eig.vectors;
      grew = grew || eig.values(0) < -rounding;
      continue;
    }
    if (k == 0) continue;
    grew = true;
    if (at == face.links.end()) {
      face.links.push_back(i);
      face.eigenvectors.push_back(eig.vectors);
      face.nullity.push_back(k);
    } else {
      face.eigenvectors[f] = eig.vectors;
      face.nullity[f] = k;
    }
  }
  for (Index k = 0; k < static_cast<Index>(g.map.nonnegative.size()); ++k) {
    if (s(kPacked * links + k) >= 0.0) continue;
    if (std::find(face.zero_entries.begin(), face.zero_entries.end(), k) != face.zero_entries.end()) continue;
    face.zero_entries.push_back(k);
    grew = true;
  }
  return grew;
}

}  // namespace

Index ConeFace::equations() const {
  Index n = static_cast<Index>(zero_entries.size());
  for (int k : nullity) n += k * (k + 1) / 2;
  return n;
}

ConeFace face_of(const ConsistentCone& cone, const VectorCRef& s, const std::vector<double>& level) {
  ConeFace face;
  for (Index i = 0; i < cone.links; ++i) {
    const SymmetricEigen<Eigen::Matrix4d> eig = symmetric_eigen<Eigen::Matrix4d>(unpack(s.data() + kPacked * i));
    int k = 0;
    while (k < 4 && eig.values(k) <= level[static_cast<std::size_t>(i)]) ++k;
    if (k == 0) continue;
    face.links.push_back(i);
    face.eigenvectors.push_back(eig.vectors);
    face.nullity.push_back(k);
  }
  for (Index k = 0; k < cone.nonnegative; ++k) {
    if (s(kPacked * cone.links + k) <= 0.0) face.zero_entries.push_back(k);
  }
  return face;
}

FacePoint fit_on_face(const ConsistencyGeometry& g, const BaseObjective& objective, ConeFace face, const Vector& target,
                      double shift) {
  FacePoint out;
  Vector pi;
  // A primal active-set step that only adds: what the face point violates
  // (typically coefficients least squares left at ±rounding) joins the face.
  for (int round = 0;; ++round) {
    if (!solve_on_face(g, objective, face, target, pi)) return out;
    if (round == kMaxExtensions || !extend_face(g, pi, face)) break;
  }
  // Held eigenvalues (0 to second order in V's last turn) set to
  // shift·(link size): inside, not decided by rounding; held entries exactly 0.
  Vector s = g.m * pi;
  for (std::size_t f = 0; f < face.links.size(); ++f) {
    const Index i = face.links[f];
    const SymmetricEigen<Eigen::Matrix4d> eig = symmetric_eigen<Eigen::Matrix4d>(unpack(s.data() + kPacked * i));
    Eigen::Vector4d lambda = eig.values;
    lambda.head(face.nullity[f]).setConstant(shift * g.link_size[static_cast<std::size_t>(i)]);
    pack(eig.vectors * lambda.asDiagonal() * eig.vectors.transpose(), s.data() + kPacked * i);
  }
  const Index r0 = kPacked * static_cast<Index>(g.map.links.size());
  for (Index k : face.zero_entries) s(r0 + k) = 0.0;
  g.map.assign_from_image(s, pi);

  out.consistent = inside_cone(g, g.m * pi);
  out.equations = face.equations();
  const Vector d = objective.combination * pi - objective.beta;
  const double scale = objective.beta.dot(objective.curvature * objective.beta);
  out.excess = scale > 0.0 ? std::sqrt(std::max(d.dot(objective.curvature * d), 0.0) / scale) : 0.0;
  out.parameters = std::move(pi);
  return out;
}

}  // namespace dynkern::detail
