#pragma once
// The boundary step of the consistent fit (docs/identification.md, "On the
// boundary"). ADMM and the barrier method work strictly inside the cone 𝒦 of
// consistent parameters; when the least-squares base parameters are
// completed only by a point on its boundary (a friction coefficient the data
// fix at 0, a pseudo-inertia the data fix singular) no strictly consistent
// completion exists. This step takes the face of 𝒦 an iterate lies on (its
// active constraints), solves the least squares restricted to that face
// exactly — an equality-constrained problem, no barrier — and checks the
// result against every constraint. Private to src/identification/.

#include <limits>
#include <vector>

#include "dynkern/core/types.hpp"
#include "identification/admm.hpp"

namespace dynkern::detail {

struct ConsistencyGeometry;

// A face of 𝒦: non-negative entries held at 0 and links whose scaled
// pseudo-inertia J̃_i is held singular along V_i (VᵢᵀJ̃ᵢVᵢ = 0 to first order).
struct ConeFace {
  std::vector<Index> zero_entries;  // positions in ConstraintMap::nonnegative
  std::vector<Index> links;
  std::vector<Eigen::Matrix4d> eigenvectors;  // per held link, ascending eigenvalues
  std::vector<int> nullity;                   // per held link: the first `nullity` columns are V_i

  // The number of scalar equations the face imposes.
  Index equations() const;
};

// The face an image vector s of 𝒦 lies on: the entries at or below 0 and,
// per link, the eigenvectors whose eigenvalue is at most `level[i]`.
ConeFace face_of(const ConsistentCone& cone, const VectorCRef& s, const std::vector<double>& level);

// The least-squares objective as a function of the base parameters
// β = E·π: ½(β − β̂)ᵀA(β − β̂) + const, A = W_BᵀW_B + μ·s·I.
struct BaseObjective {
  Matrix combination;  // E (b × p)
  Matrix curvature;    // A (b × b), positive definite
  Vector beta;         // β̂, its minimiser
  double ridge = 0;    // μ·s
};

struct FacePoint {
  bool consistent = false;  // every J̃_i ≻ 0 and every non-negative entry ≥ 0
  Vector parameters;
  // √((Eπ − β̂)ᵀA(Eπ − β̂) / β̂ᵀAβ̂): how far the predictions moved from the
  // least-squares ones, relative.
  double excess = std::numeric_limits<double>::infinity();
  Index equations = 0;  // of the face finally held
};

// On the face: the minimiser of the objective closest to `target` (in the
// metric of the geometry: the reference for a completion, the barrier's
// point for a polish); what that point violates (entries below 0,
// eigenvalues at rounding level or below) joins the face and it is solved
// again (held null spaces turned to the new point's), up to 12 times; then
// each held pseudo-inertia's held eigenvalues are set to shift·(link size)
// so that they are not decided by rounding, and the held entries to 0.
FacePoint fit_on_face(const ConsistencyGeometry& geometry, const BaseObjective& objective, ConeFace face,
                      const Vector& target, double shift);

}  // namespace dynkern::detail
