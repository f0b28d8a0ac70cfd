#include "dynkern/identification/parameters.hpp"

#include <array>
#include <cmath>

#include "core/symmetric_eigen.hpp"
#include "dynkern/core/error.hpp"

namespace dynkern {

namespace {

constexpr std::array<const char*, kLinkParameters> kLinkNames = {"m",   "mcx", "mcy", "mcz", "Ixx",
                                                                     "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};
constexpr std::array<const char*, kJointFrictionParameters> kFrictionNames = {"viscous", "coulomb", "offset"};
constexpr const char* kTermsExpected = "a comma-separated subset of rigid,viscous,coulomb,offset";

void require_size(const char* parameter, Index got, Index expected) {
  if (got != expected) {
    throw_invalid(parameter, std::to_string(expected) + " entries", std::to_string(got));
  }
}

}  // namespace

std::string standard_parameter_name(int dof, Index k) {
  if (dof < 1) throw_invalid("dof", ">= 1", std::to_string(dof));
  const Index p = parameter_count(dof);
  if (k < 0 || k >= p) throw_invalid("parameter index", "0 <= k < " + std::to_string(p), std::to_string(k));
  const Index rigid = Index{kLinkParameters} * dof;
  if (k < rigid) {
    return "link" + std::to_string(k / kLinkParameters + 1) + "." + kLinkNames[static_cast<std::size_t>(k % kLinkParameters)];
  }
  const Index f = k - rigid;
  return "joint" + std::to_string(f / kJointFrictionParameters + 1) + "." +
         kFrictionNames[static_cast<std::size_t>(f % kJointFrictionParameters)];
}

MeanTerms MeanTerms::parse(const std::string& text, const std::string& option) {
  MeanTerms t{false, false, false, false};
  std::size_t pos = 0;
  bool any = false;
  while (true) {
    const std::size_t comma = text.find(',', pos);
    const std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    bool* flag = item == "rigid" ? &t.rigid
                 : item == "viscous" ? &t.viscous
                 : item == "coulomb" ? &t.coulomb
                 : item == "offset" ? &t.offset
                                    : nullptr;
    if (flag == nullptr || *flag) throw_invalid(option, kTermsExpected, "'" + text + "'");
    *flag = true;
    any = true;
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (!any) throw_invalid(option, kTermsExpected, "'" + text + "'");
  return t;
}

std::string MeanTerms::to_string() const {
  std::string s;
  const auto add = [&s](bool on, const char* name) {
    if (!on) return;
    if (!s.empty()) s += ',';
    s += name;
  };
  add(rigid, "rigid");
  add(viscous, "viscous");
  add(coulomb, "coulomb");
  add(offset, "offset");
  return s;
}

std::vector<Index> MeanTerms::columns(int dof) const {
  std::vector<Index> cols;
  if (rigid) {
    for (Index k = 0; k < Index{kLinkParameters} * dof; ++k) cols.push_back(k);
  }
  for (int j = 0; j < dof; ++j) {
    if (viscous) cols.push_back(friction_parameter_index(dof, j, FrictionTerm::Viscous));
    if (coulomb) cols.push_back(friction_parameter_index(dof, j, FrictionTerm::Coulomb));
    if (offset) cols.push_back(friction_parameter_index(dof, j, FrictionTerm::Offset));
  }
  return cols;
}

Matrix pseudo_inertia(const VectorCRef& link) {
  require_size("link parameters", link.size(), kLinkParameters);
  const double m = link(0), hx = link(1), hy = link(2), hz = link(3);
  const double ixx = link(4), ixy = link(5), ixz = link(6), iyy = link(7), iyz = link(8), izz = link(9);
  Matrix j(4, 4);
  // Σ = ½ tr(I)·1 − I, the second moment ∫ r rᵀ dm (Wensing et al. 2017, eq. (8)).
  j << 0.5 * (-ixx + iyy + izz), -ixy, -ixz, hx,  //
      -ixy, 0.5 * (ixx - iyy + izz), -iyz, hy,    //
      -ixz, -iyz, 0.5 * (ixx + iyy - izz), hz,    //
      hx, hy, hz, m;
  return j;
}

Vector link_parameters_from_pseudo_inertia(const MatrixCRef& pseudo) {
  if (pseudo.rows() != 4 || pseudo.cols() != 4) {
    throw_invalid("pseudo-inertia", "a 4 x 4 matrix",
                  std::to_string(pseudo.rows()) + " x " + std::to_string(pseudo.cols()));
  }
  // I = tr(Σ)·1 − Σ.
  const double sxx = pseudo(0, 0), syy = pseudo(1, 1), szz = pseudo(2, 2);
  Vector link(kLinkParameters);
  link << pseudo(3, 3), pseudo(3, 0), pseudo(3, 1), pseudo(3, 2), syy + szz, -pseudo(1, 0), -pseudo(2, 0), sxx + szz,
      -pseudo(2, 1), sxx + syy;
  return link;
}

Vector pseudo_inertia_eigenvalues(const VectorCRef& link) {
  const Matrix j = pseudo_inertia(link);
  return detail::symmetric_eigen<Matrix>(j, false).values;
}

bool is_physically_consistent(const VectorCRef& link, double tolerance) {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
    throw_invalid("tolerance", "a finite value >= 0", format_value(tolerance));
  }
  const Vector ev = pseudo_inertia_eigenvalues(link);
  if (!ev.allFinite()) return false;
  const double scale = ev.cwiseAbs().maxCoeff();
  return ev(0) >= -tolerance * scale;
}

}  // namespace dynkern
