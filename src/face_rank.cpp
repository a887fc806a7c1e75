#include "face_rank.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <numeric>

namespace grasplmi::detail {

namespace {

constexpr double kRankTolerance = 1e-8;  // (relative, as the dense tests' pivoted QR)
/// Below this many variables, or with a group above it, one dense QR costs
/// less than the groups' SVDs.
constexpr int kDenseBelow = 32;
constexpr int kLargestGroup = 32;

/// The variables split into the shared ones and groups: each vector's
/// unshared variables all lie in one group (union-find over the vectors).
struct Partition {
  std::vector<int> shared;     // the shared variables
  std::vector<int> shared_at;  // variable -> its place among them, or -1
  std::vector<int> place;      // unshared variable -> its place in its group
  std::vector<std::vector<int>> variables;  // each group's
  std::vector<std::vector<int>> vectors;    // each group's
  std::vector<int> shared_only;  // vectors with no unshared variable
  std::vector<int> untouched;    // unshared variables that no vector has
};

int root(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

/// False where the split does not pay: a group of more than kLargestGroup
/// variables (blocks that share most variables: a dense basis).
bool split(const std::vector<SparseVector>& vs, int n, const std::vector<int>& shared, Partition& P) {
  std::vector<int> count(n, 0);
  for (const SparseVector& v : vs)
    for (int i : v.index) ++count[i];
  if (static_cast<int>(shared.size()) > kLargestGroup) return false;
  P.shared_at.assign(n, -1);
  for (int i : shared) {
    P.shared_at[i] = static_cast<int>(P.shared.size());
    P.shared.push_back(i);
  }
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (const SparseVector& v : vs) {
    int first = -1;
    for (int i : v.index) {
      if (P.shared_at[i] >= 0) continue;
      if (first < 0) {
        first = root(parent, i);
      } else {
        parent[root(parent, i)] = first;
        first = root(parent, first);
      }
    }
  }
  std::vector<int> group_of_root(n, -1);
  P.place.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    if (P.shared_at[i] >= 0) continue;
    if (count[i] == 0) {
      P.untouched.push_back(i);
      continue;
    }
    int& g = group_of_root[root(parent, i)];
    if (g < 0) {
      g = static_cast<int>(P.variables.size());
      P.variables.emplace_back();
      P.vectors.emplace_back();
    }
    P.place[i] = static_cast<int>(P.variables[g].size());
    P.variables[g].push_back(i);
  }
  for (const std::vector<int>& group : P.variables)
    if (static_cast<int>(group.size()) > kLargestGroup) return false;
  for (size_t c = 0; c < vs.size(); ++c) {
    int g = -1;
    for (int i : vs[c].index)
      if (P.shared_at[i] < 0) g = group_of_root[root(parent, i)];
    if (g < 0) {
      P.shared_only.push_back(static_cast<int>(c));
    } else {
      P.vectors[g].push_back(static_cast<int>(c));
    }
  }
  return true;
}

/// The largest entry of the data: rank decisions in the pieces are made
/// against kRankTolerance times it.
double scale(const MatX& A, const std::vector<SparseVector>& vs) {
  double s = A.size() ? A.cwiseAbs().maxCoeff() : 0.0;
  for (const SparseVector& v : vs)
    for (double x : v.value) s = std::max(s, std::abs(x));
  return s;
}

/// A group's vectors' entries as dense blocks: over its own variables
/// (`local`, as rows or columns per `as_rows`) and over the shared ones.
void gather(const Partition& P, const std::vector<SparseVector>& vs, int g, bool as_rows, MatX& local, MatX& shared) {
  const int nl = static_cast<int>(P.variables[g].size()), nv = static_cast<int>(P.vectors[g].size());
  const int ns = static_cast<int>(P.shared.size());
  local = as_rows ? MatX::Zero(nv, nl) : MatX::Zero(nl, nv);
  shared = as_rows ? MatX::Zero(nv, ns) : MatX::Zero(ns, nv);
  for (int a = 0; a < nv; ++a) {
    const SparseVector& v = vs[P.vectors[g][a]];
    for (size_t e = 0; e < v.index.size(); ++e) {
      const int i = v.index[e];
      const bool is_shared = P.shared_at[i] >= 0;
      const int at = is_shared ? P.shared_at[i] : P.place[i];
      MatX& M = is_shared ? shared : local;
      (as_rows ? M(a, at) : M(at, a)) += v.value[e];
    }
  }
}

int rank_above(const VecX& singular_values, double tol) {
  int r = 0;
  for (Eigen::Index i = 0; i < singular_values.size(); ++i) r += singular_values[i] > tol;
  return r;
}

bool has_full_column_rank(const MatX& M) {
  if (M.cols() == 0) return true;
  if (M.rows() < M.cols()) return false;
  Eigen::ColPivHouseholderQR<MatX> qr(M);
  qr.setThreshold(kRankTolerance);
  return qr.rank() == M.cols();
}

void append_rows(MatX& M, const MatX& rows) {
  const Eigen::Index at = M.rows();
  M.conservativeResize(at + rows.rows(), rows.cols());
  M.bottomRows(rows.rows()) = rows;
}

MatX dense(const std::vector<SparseVector>& vs, int n) {
  MatX M = MatX::Zero(static_cast<Eigen::Index>(vs.size()), n);
  for (size_t r = 0; r < vs.size(); ++r)
    for (size_t e = 0; e < vs[r].index.size(); ++e) M(static_cast<Eigen::Index>(r), vs[r].index[e]) += vs[r].value[e];
  return M;
}

}  // namespace

bool full_column_rank_dense(const MatX& A, const std::vector<SparseVector>& rows, int n) {
  MatX M(A.rows() + static_cast<Eigen::Index>(rows.size()), n);
  M << A, dense(rows, n);
  return has_full_column_rank(M);
}

bool independent_columns_dense(const MatX& A, const std::vector<SparseVector>& columns, int n) {
  MatX M(n, A.rows() + static_cast<Eigen::Index>(columns.size()));
  M << A.transpose(), dense(columns, n).transpose();
  return has_full_column_rank(M);
}

bool full_column_rank(const MatX& A, const std::vector<SparseVector>& rows, int n, const std::vector<int>& shared) {
  Partition P;
  if (n < kDenseBelow || !split(rows, n, shared, P)) return full_column_rank_dense(A, rows, n);
  const int me = static_cast<int>(A.rows()), ns = static_cast<int>(P.shared.size());
  const double tol = kRankTolerance * scale(A, rows);
  // The directions d that every row leaves unchanged: per group, with L and
  // S its rows over its own and the shared variables, L d_own + S d_shared
  // = 0, so d_own = -L^+ S d_shared + Z z (Z spanning Null(L)), and d_shared
  // must keep the part of S d_shared outside L's range at 0: C d_shared = 0.
  const size_t groups = P.variables.size();
  std::vector<MatX> null_space(groups), particular(groups);
  MatX C(0, ns);
  for (size_t g = 0; g < groups; ++g) {
    MatX L, S;
    gather(P, rows, static_cast<int>(g), true, L, S);
    Eigen::JacobiSVD<MatX> svd(L, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const int r = rank_above(svd.singularValues(), tol);
    null_space[g] = svd.matrixV().rightCols(L.cols() - r);
    append_rows(C, svd.matrixU().rightCols(L.rows() - r).transpose() * S);
    particular[g] = -(svd.matrixV().leftCols(r) *
                      (svd.singularValues().head(r).cwiseInverse().asDiagonal() *
                       (svd.matrixU().leftCols(r).transpose() * S)));
  }
  for (int c : P.shared_only) {  // (rows over shared variables alone)
    MatX row = MatX::Zero(1, ns);
    for (size_t e = 0; e < rows[c].index.size(); ++e) row(0, P.shared_at[rows[c].index[e]]) += rows[c].value[e];
    append_rows(C, row);
  }
  MatX shared_null;
  if (ns == 0) {
    shared_null.resize(0, 0);
  } else if (C.rows() == 0) {
    shared_null = MatX::Identity(ns, ns);
  } else {
    Eigen::JacobiSVD<MatX> svd(C, Eigen::ComputeFullV);
    shared_null = svd.matrixV().rightCols(ns - rank_above(svd.singularValues(), tol));
  }
  // Those directions as columns W; the equality rows must leave none of them.
  Eigen::Index dims = static_cast<Eigen::Index>(P.untouched.size()) + shared_null.cols();
  for (const MatX& Z : null_space) dims += Z.cols();
  if (dims > me) return false;
  if (dims == 0) return true;
  MatX W = MatX::Zero(n, dims);
  Eigen::Index col = 0;
  for (size_t g = 0; g < groups; ++g) {
    for (Eigen::Index z = 0; z < null_space[g].cols(); ++z, ++col)
      for (size_t a = 0; a < P.variables[g].size(); ++a) W(P.variables[g][a], col) = null_space[g](a, z);
  }
  for (int v : P.untouched) W(v, col++) = 1;
  for (Eigen::Index z = 0; z < shared_null.cols(); ++z, ++col) {
    for (int s = 0; s < ns; ++s) W(P.shared[s], col) = shared_null(s, z);
    for (size_t g = 0; g < groups; ++g) {
      const VecX own = particular[g] * shared_null.col(z);
      for (size_t a = 0; a < P.variables[g].size(); ++a) W(P.variables[g][a], col) = own[a];
    }
  }
  return has_full_column_rank(A * W);
}

bool independent_columns(const MatX& A, const std::vector<SparseVector>& columns, int n,
                         const std::vector<int>& shared) {
  Partition P;
  if (n < kDenseBelow || !split(columns, n, shared, P)) return independent_columns_dense(A, columns, n);
  const int me = static_cast<int>(A.rows()), ns = static_cast<int>(P.shared.size());
  const double tol = kRankTolerance * scale(A, columns);
  // A' g + sum_c b_c c = 0, row by row. A group's rows, with F and S its
  // columns' entries over its own and the shared variables: A_own' g + F b
  // = 0, so b = -F^+ A_own' g + N v (N spanning Null(F)), and g must keep
  // the part of A_own' g outside F's range at 0 (rows E). The shared rows
  // then read H g + U v = 0 with H = A_shared' - sum S F^+ A_own' and U the
  // columns S N, and those of the shared variables alone.
  MatX E(0, me);
  MatX H = MatX::Zero(ns, me);
  for (int s = 0; s < ns; ++s) H.row(s) = A.col(P.shared[s]).transpose();
  MatX U(ns, 0);
  for (size_t g = 0; g < P.variables.size(); ++g) {
    MatX F, S;
    gather(P, columns, static_cast<int>(g), false, F, S);
    MatX At(F.rows(), me);
    for (Eigen::Index a = 0; a < F.rows(); ++a) At.row(a) = A.col(P.variables[g][a]).transpose();
    Eigen::JacobiSVD<MatX> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const int r = rank_above(svd.singularValues(), tol);
    append_rows(E, svd.matrixU().rightCols(F.rows() - r).transpose() * At);
    H -= S * (svd.matrixV().leftCols(r) *
              (svd.singularValues().head(r).cwiseInverse().asDiagonal() * (svd.matrixU().leftCols(r).transpose() * At)));
    const MatX SN = S * svd.matrixV().rightCols(F.cols() - r);
    U.conservativeResize(ns, U.cols() + SN.cols());
    U.rightCols(SN.cols()) = SN;
  }
  for (int v : P.untouched) append_rows(E, A.col(v).transpose());
  for (int c : P.shared_only) {
    U.conservativeResize(ns, U.cols() + 1);
    U.col(U.cols() - 1).setZero();
    for (size_t e = 0; e < columns[c].index.size(); ++e) U(P.shared_at[columns[c].index[e]], U.cols() - 1) += columns[c].value[e];
  }
  if (U.cols() > ns) return false;  // (more columns than the shared rows they live in)
  MatX K = MatX::Zero(E.rows() + ns, me + U.cols());
  K.topLeftCorner(E.rows(), me) = E;
  K.bottomLeftCorner(ns, me) = H;
  K.bottomRightCorner(ns, U.cols()) = U;
  return has_full_column_rank(K);
}

}  // namespace grasplmi::detail
