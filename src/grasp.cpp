#include "grasplmi/grasp.hpp"
#include "grasp_columns.hpp"
#include "householder.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

namespace grasplmi {

std::vector<int> wrench_offsets(const std::vector<Contact>& contacts) {
  std::vector<int> off(contacts.size() + 1, 0);
  for (size_t i = 0; i < contacts.size(); ++i) off[i + 1] = off[i] + contacts[i].size();
  return off;
}

int total_wrench_size(const std::vector<Contact>& contacts) { return wrench_offsets(contacts).back(); }

MatX grasp_map(const std::vector<Contact>& contacts) {
  MatX G;
  detail::write_grasp_map(contacts, wrench_offsets(contacts), G);
  return G;
}

namespace {
int numerical_rank(const VecX& sv) {
  if (sv.size() == 0 || !(sv[0] > 0)) return 0;
  int r = 0;
  for (Eigen::Index i = 0; i < sv.size(); ++i)
    if (sv[i] > kRankTolerance * sv[0]) ++r;
  return r;
}

/// Trailing columns of a complete orthogonal factor of A' (rows x k): an
/// orthonormal basis of Null(A). Full row rank takes plain Householder QR
/// (LAPACK's geqrf's reflectors), its trailing columns alone; otherwise
/// column pivoting keeps the leading columns on Range(A').
MatX null_space_of(const MatX& A, int rank) {
  const Eigen::Index n = A.cols();
  if (rank == A.rows()) {
    MatX qr = A.transpose();
    VecX tau(rank);
    const int rows = static_cast<int>(n);
    detail::householder_qr(qr.data(), rows, rank, tau.data());
    MatX N(n, n - rank);
    detail::householder_q(qr.data(), rows, rank, tau.data(), rank, rows - rank, N.data());
    return N;
  }
  Eigen::ColPivHouseholderQR<MatX> qr(A.transpose());
  MatX Q = qr.householderQ() * MatX::Identity(n, n);
  return Q.rightCols(n - rank);
}
}  // namespace

namespace {
/// G' = Q R (R rows x rows, rows <= 6): G = R' Q', so G's singular values
/// and left vectors are R''s, and its right ones are Q times R''s. `Tall`
/// holds G' (m x rows): a type with the grasp map's 6 columns fixed lets
/// Eigen unroll the reflections, which at a few contacts cost more than
/// the arithmetic, and `Small` (R', rows x rows) fixed at 6 x 6 its Jacobi
/// rotations. Jacobi needs no QR of its own on R'.
template <typename Tall, typename Small>
void singular_pairs_by_qr(const MatX& G, bool with_row_space, GraspMapAnalysis& a, MatX& U, MatX& W) {
  const Eigen::Index rows = G.rows(), m = G.cols();
  const Eigen::HouseholderQR<Tall> qr(Tall(G.transpose()));
  const Small Rt = qr.matrixQR().topRows(rows).template triangularView<Eigen::Upper>().transpose();
  const unsigned vectors = Eigen::ComputeFullU | (with_row_space ? Eigen::ComputeFullV : 0);
  const Eigen::JacobiSVD<Small, Eigen::NoQRPreconditioner> svd(Rt, vectors);
  a.singular_values = svd.singularValues();
  a.rank = numerical_rank(a.singular_values);
  U = svd.matrixU();
  if (!with_row_space) return;
  Tall V = Tall::Zero(m, rows);
  V.topRows(rows) = svd.matrixV();
  V.applyOnTheLeft(qr.householderQ());
  W = V.leftCols(a.rank);
}
}  // namespace

GraspMapAnalysis analyze_grasp_map(const MatX& G, bool with_null_space, bool with_row_space) {
  GraspMapAnalysis a;
  const Eigen::Index rows = G.rows(), m = G.cols();
  MatX U, W;  // G = U diag(sv) W', W's columns in R^m
  if (m > rows && rows == 6) {
    singular_pairs_by_qr<Eigen::Matrix<double, Eigen::Dynamic, 6>, Eigen::Matrix<double, 6, 6>>(G, with_row_space, a,
                                                                                               U, W);
  } else if (m > rows && rows < 6) {
    singular_pairs_by_qr<MatX, MatX>(G, with_row_space, a, U, W);
  } else {
    const Eigen::JacobiSVD<MatX> svd(G, Eigen::ComputeFullU | Eigen::ComputeThinV);
    a.singular_values = svd.singularValues();
    a.rank = numerical_rank(a.singular_values);
    U = svd.matrixU();
    W = svd.matrixV().leftCols(a.rank);
  }
  a.range = U.leftCols(a.rank);
  a.range_complement = U.rightCols(rows - a.rank);
  a.row_space = std::move(W);
  if (with_null_space) a.null_space = null_space_of(G, a.rank);
  return a;
}

VecX GraspMapAnalysis::least_norm_force(const Eigen::Ref<const VecX>& F) const {
  if (row_space.cols() != rank)
    throw std::logic_error("GraspMapAnalysis::least_norm_force: the analysis was made without the row space");
  const VecX coordinates = (range.transpose() * F).cwiseQuotient(singular_values.head(rank));
  return row_space * coordinates;
}

MatX pseudo_inverse(const MatX& A) {
  if (A.size() == 0) return MatX::Zero(A.cols(), A.rows());
  Eigen::JacobiSVD<MatX> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const VecX& s = svd.singularValues();
  const int r = numerical_rank(s);
  return svd.matrixV().leftCols(r) * s.head(r).cwiseInverse().asDiagonal() * svd.matrixU().leftCols(r).transpose();
}

LinearSlacks effort_slacks(int m, const Hand* hand, const ForceBounds* bounds) {
  LinearSlacks s;
  effort_slacks(m, hand, bounds, s);
  return s;
}

void effort_slacks(int m, const Hand* hand, const ForceBounds* bounds, LinearSlacks& s) {
  s.clear();
  const int joints = hand ? hand->joints() : 0;
  s.b.reserve(2 * (joints + m));
  s.start.reserve(2 * (joints + m) + 1);
  s.idx.reserve(2 * m + (hand ? 2 * hand->jacobian.size() : 0));
  s.val.reserve(s.idx.capacity());
  auto joint_row = [&](int j, double sign, double b) {
    for (int l = 0; l < m; ++l)
      if (hand->jacobian(l, j) != 0) s.add_entry(l, sign * hand->jacobian(l, j));
    s.end_row(b);
  };
  for (int j = 0; j < joints; ++j)
    if (std::isfinite(hand->tau_min[j])) joint_row(j, 1.0, hand->tau_ext[j] - hand->tau_min[j]);
  for (int j = 0; j < joints; ++j)
    if (std::isfinite(hand->tau_max[j])) joint_row(j, -1.0, hand->tau_max[j] - hand->tau_ext[j]);
  if (bounds) {
    for (int l = 0; l < m; ++l)
      if (std::isfinite(bounds->lower[l])) {
        s.add_entry(l, 1.0);
        s.end_row(-bounds->lower[l]);
      }
    for (int l = 0; l < m; ++l)
      if (std::isfinite(bounds->upper[l])) {
        s.add_entry(l, -1.0);
        s.end_row(bounds->upper[l]);
      }
  }
}

MatX cone_lmi(const std::vector<Contact>& contacts, const Eigen::Ref<const VecX>& x) {
  const auto off = wrench_offsets(contacts);
  int size = 0;
  for (const auto& c : contacts) size += lmi_block_size(c.model);
  MatX P = MatX::Zero(size, size);
  int at = 0;
  for (size_t i = 0; i < contacts.size(); ++i) {
    const FrictionCone cone(contacts[i]);
    const int q = cone.block_size();
    P.block(at, at, q, q) = cone.lmi_block(x.segment(off[i], contacts[i].size()));
    at += q;
  }
  return P;
}

MatX effort_lmi(const LinearSlacks& slacks, const Eigen::Ref<const VecX>& x) {
  return slacks.evaluate(x).asDiagonal();
}

MatX grasp_lmi(const std::vector<Contact>& contacts, const LinearSlacks& slacks, const Eigen::Ref<const VecX>& x) {
  const MatX P = cone_lmi(contacts, x);
  const int np = static_cast<int>(P.rows()), nt = slacks.size();
  MatX D = MatX::Zero(np + nt, np + nt);
  D.topLeftCorner(np, np) = P;
  D.bottomRightCorner(nt, nt) = effort_lmi(slacks, x);
  return D;
}

ForceParametrization admissible_parametrization(const MatX& G, const Vec6& F, const std::optional<MatX>& admissible) {
  const Eigen::Index m = G.cols();
  const MatX J = admissible ? *admissible : MatX::Identity(m, m);
  const MatX GJ = G * J;
  ForceParametrization p;
  p.x0 = J * (pseudo_inverse(GJ) * F);
  // An orthonormal basis of the admissible internal forces J N(GJ): J's
  // columns need not be orthonormal, so orthonormalize the image.
  MatX K;
  if (J.cols() == 0) {
    K = MatX::Zero(m, 0);
  } else {
    Eigen::JacobiSVD<MatX> svd(GJ, Eigen::ComputeFullV);
    const int r = numerical_rank(svd.singularValues());
    K = J * svd.matrixV().rightCols(J.cols() - r);
  }
  if (K.cols() > 0) {
    Eigen::JacobiSVD<MatX> s2(K, Eigen::ComputeThinU);
    const int r = numerical_rank(s2.singularValues());
    p.V = s2.matrixU().leftCols(r);
  } else {
    p.V = MatX::Zero(m, 0);
  }
  p.residual = (G * p.x0 - F).cwiseAbs().maxCoeff();
  return p;
}

ForceParametrization internal_basis_parametrization(const MatX& G, const Vec6& F, const MatX& internal_basis) {
  ForceParametrization p;
  p.x0 = pseudo_inverse(G) * F;
  p.V = internal_basis;
  p.residual = (G * p.x0 - F).cwiseAbs().maxCoeff();
  return p;
}

}  // namespace grasplmi
