#include "grouped_elimination.hpp"


#include "../small_dense.hpp"
#include "grouping.hpp"
#include "regularize.hpp"

namespace grasplmi::solver::detail {

namespace {
// A variable in more blocks than this is global (a margin, a shared bound),
// at most kMaxGlobals of them (they are eliminated densely, with the
// equality rows, by kernels compiled for up to 7 couplings).
constexpr int kGlobalBlocks = 8;
constexpr int kMaxGlobals = 16;

/// Loops over a group's n variables and its nc couplings (globals and
/// equality rows), each fixed at compile time for the sizes grasps give
/// (N, NC > 0) so that they unroll; 0: the size at run time.
template <int N, int NC>
struct Group {
  int n, nc;
  int size() const { return N > 0 ? N : n; }
  int width() const { return NC > 0 ? NC : nc; }
  void cholesky_solve(const double* L, double* x) const { detail::cholesky_solve<N>(L, n, x); }
  bool factor(const double* H, double* L, double proximal) const {
    return regularized_cholesky<N>(H, size(), proximal, L);
  }
  /// E's equality columns: A_g' (A: me x p, column-major; they follow the
  /// nc - me global columns).
  void equality_columns(const double* A, int me, const int* gv, double* E) const {
    const int m = size(), ng = width() - me;
    for (int k = 0; k < me; ++k)
      for (int i = 0; i < m; ++i) E[(ng + k) * m + i] = A[gv[i] * me + k];
  }
  double dot(const double* a, const double* b) const {
    double s = 0;
    for (int i = 0; i < size(); ++i) s += a[i] * b[i];
    return s;
  }
  /// X = H^-1 E (nc columns) and S -= E'X (S: nc x nc, column-major).
  void eliminate(const double* L, const double* E, double* X, double* S) const {
    const int m = size(), w = width();
    std::copy(E, E + m * w, X);
    for (int c = 0; c < w; ++c) cholesky_solve(L, X + c * m);
    for (int c = 0; c < w; ++c)
      for (int r = c; r < w; ++r) {
        const double v = dot(E + r * m, X + c * m);
        S[c * w + r] -= v;
        if (r != c) S[r * w + c] -= v;
      }
  }
  /// t = H^-1 r[gv]; rc -= E't.
  void forward(const double* L, const double* E, const int* gv, const double* r, double* t, double* rc) const {
    for (int i = 0; i < size(); ++i) t[i] = r[gv[i]];
    cholesky_solve(L, t);
    for (int c = 0; c < width(); ++c) rc[c] -= dot(E + c * size(), t);
  }
  /// dx[gv] = t - X u.
  void back(const double* X, const int* gv, const double* t, const double* u, double* dx) const {
    for (int i = 0; i < size(); ++i) {
      double a = t[i];
      for (int c = 0; c < width(); ++c) a -= X[c * size() + i] * u[c];
      dx[gv[i]] = a;
    }
  }
};

/// Calls f(Group<N, NC>{n, nc}) with N = n for the common group sizes and
/// NC = nc for the common couplings (6 equality rows, perhaps with one
/// global), 0 otherwise.
template <int N, typename F>
void with_coupling(int n, int nc, F&& f) {
  switch (nc) {
    case 6: return f(Group<N, 6>{n, nc});
    case 7: return f(Group<N, 7>{n, nc});
    default: return f(Group<N, 0>{n, nc});
  }
}
template <typename F>
void with_group(int n, int nc, F&& f) {
  switch (n) {
    case 1: return with_coupling<1>(n, nc, f);
    case 2: return with_coupling<2>(n, nc, f);
    case 3: return with_coupling<3>(n, nc, f);
    case 4: return with_coupling<4>(n, nc, f);
    case 6: return with_coupling<6>(n, nc, f);
    default: return with_coupling<0>(n, nc, f);
  }
}

}  // namespace

bool GroupedElimination::setup(int p, int me, const std::vector<int>& vars, const std::vector<int>& offsets,
                       const std::vector<int>& rows, int max_group) {
  p_ = p;
  me_ = me;
  const int nb = static_cast<int>(offsets.size()) - 1;
  std::vector<int> count(p, 0);
  for (int v : vars) ++count[v];
  std::vector<char> global = shared_variables(count, kGlobalBlocks);
  int shared = 0;
  for (int v = 0; v < p; ++v) shared += global[v];
  if (shared > kMaxGlobals) return false;  // (not a grouped structure)
  // Groups: the variables that blocks tie together (globals aside). While a
  // group is too large, or its blocks have fewer rows than it has variables
  // (its matrix would be singular, whatever the data: the factor's shift
  // would then decide the solve), its variable in the most blocks (a shared
  // bound, a small grasp's margin) goes global, up to kMaxGlobals of them.
  VariableGroups grouping;
  std::vector<int> size(p), height(p);
  for (int tries = 0;; ++tries) {
    grouping.reset(p);
    for (int j = 0; j < nb; ++j) grouping.tie(vars.data() + offsets[j], offsets[j + 1] - offsets[j], global);
    std::fill(size.begin(), size.end(), 0);
    std::fill(height.begin(), height.end(), 0);
    for (int v = 0; v < p; ++v)
      if (!global[v]) ++size[grouping.root(v)];
    for (int j = 0; j < nb; ++j)
      for (int k = offsets[j]; k < offsets[j + 1]; ++k)
        if (!global[vars[k]]) {
          height[grouping.root(vars[k])] += rows[j];
          break;
        }
    int worst = -1;  // the most shared variable of a group that is too large or short
    for (int v = 0; v < p; ++v) {
      if (global[v]) continue;
      const int r = grouping.root(v);
      if ((size[r] > max_group || height[r] < size[r]) && (worst < 0 || count[v] > count[worst])) worst = v;
    }
    if (worst < 0) break;
    int globals = 0;
    for (int v = 0; v < p; ++v) globals += global[v];
    // (A variable in two blocks does not tie groups together more than any
    // other: the structure is not grouped.)
    if (globals >= kMaxGlobals || count[worst] <= 2) return false;
    global[worst] = 1;
  }
  std::vector<int> var_group, var_local, global_index;
  grouping.number(global, var_group, var_local, group_size_, globals_, global_index);
  ng_ = static_cast<int>(globals_.size());
  nc_ = ng_ + me;
  const int G = num_groups();
  var_off_.assign(G + 1, 0);
  h_off_.assign(G + 1, 0);
  e_off_.assign(G + 1, 0);
  for (int g = 0; g < G; ++g) {
    const int n = group_size_[g];
    var_off_[g + 1] = var_off_[g] + n;
    h_off_[g + 1] = h_off_[g] + n * n;
    e_off_[g + 1] = e_off_[g] + n * nc_;
  }
  group_var_.assign(var_off_[G], 0);
  for (int v = 0; v < p; ++v)
    if (var_group[v] >= 0) group_var_[var_off_[var_group[v]] + var_local[v]] = v;
  e_at_ = h_off_[G];
  c_at_ = e_at_ + e_off_[G];
  const int spare = c_at_ + ng_ * ng_;
  slot_off_.assign(nb + 1, 0);
  slot_.clear();
  for (int j = 0; j < nb; ++j) {
    const int off = offsets[j], nv = offsets[j + 1] - off;
    int g = -1;
    for (int k = off; k < off + nv; ++k)
      if (!global[vars[k]]) g = var_group[vars[k]];
    const int n = g >= 0 ? group_size_[g] : 0;
    for (int b = 0; b < nv; ++b) {
      const int vb = vars[off + b];
      for (int a = 0; a < nv; ++a) {
        const int va = vars[off + a];
        int at = spare;
        if (!global[va] && !global[vb]) {
          at = h_off_[g] + var_local[vb] * n + var_local[va];
        } else if (!global[va]) {
          at = e_at_ + e_off_[g] + global_index[vb] * n + var_local[va];  // the group's row, a global's column
        } else if (global[vb]) {
          at = c_at_ + global_index[vb] * ng_ + global_index[va];
        }
        slot_.push_back(at);
      }
    }
    slot_off_[j + 1] = static_cast<int>(slot_.size());
  }
  acc_.setZero(spare + 1);
  L_.setZero(h_off_[G]);
  X_.setZero(e_off_[G]);
  t_.setZero(var_off_[G]);
  S_.setZero(nc_, nc_);
  rc_.setZero(nc_);
  u_.setZero(nc_);
  pivots_.assign(nc_, 0);
  return true;
}

void GroupedElimination::begin() {
  // (E's equality columns are zeroed too: factor sets them.)
  acc_.setZero();
}

bool GroupedElimination::factor(const MatX& A, double proximal) {
  // S = D - sum_g E_g' H_g^-1 E_g, with D = [M_GG, A_G'; A_G, 0].
  S_.setZero();
  const double* C = acc_.data() + c_at_;
  for (int a = 0; a < ng_; ++a) {
    for (int b = 0; b < ng_; ++b) S_(a, b) = C[b * ng_ + a];
    S_(a, a) += proximal * (1.0 + std::abs(C[a * ng_ + a]));
    for (int k = 0; k < me_; ++k) S_(a, ng_ + k) = S_(ng_ + k, a) = A(k, globals_[a]);
  }
  for (int g = 0; g < num_groups(); ++g) {
    const double* H = acc_.data() + h_off_[g];
    double* L = L_.data() + h_off_[g];
    double* E = acc_.data() + e_at_ + e_off_[g];
    const int* gv = group_var_.data() + var_off_[g];
    bool ok = true;
    with_group(group_size_[g], nc_, [&](auto grp) {
      ok = grp.factor(H, L, proximal);
      if (!ok) return;
      grp.equality_columns(A.data(), me_, gv, E);
      grp.eliminate(L, E, X_.data() + e_off_[g], S_.data());
    });
    if (!ok) return false;
  }
  return nc_ == 0 || lu_factor(S_.data(), nc_, pivots_.data());
}

void GroupedElimination::solve(const VecX& r, const VecX& q, VecX& dx, VecX& dy) {
  for (int a = 0; a < ng_; ++a) rc_[a] = r[globals_[a]];
  for (int k = 0; k < me_; ++k) rc_[ng_ + k] = q[k];
  const double* R = r.data();
  double* rc = rc_.data();
  const double* E = acc_.data() + e_at_;
  for (int g = 0; g < num_groups(); ++g)
    with_group(group_size_[g], nc_, [&](auto grp) {
      grp.forward(L_.data() + h_off_[g], E + e_off_[g], group_var_.data() + var_off_[g], R,
                  t_.data() + var_off_[g], rc);
    });
  u_ = rc_;
  if (nc_ > 0) lu_solve(S_.data(), nc_, pivots_.data(), u_.data());
  double* DX = dx.data();
  for (int g = 0; g < num_groups(); ++g)
    with_group(group_size_[g], nc_, [&](auto grp) {
      grp.back(X_.data() + e_off_[g], group_var_.data() + var_off_[g], t_.data() + var_off_[g], u_.data(), DX);
    });
  for (int a = 0; a < ng_; ++a) dx[globals_[a]] = u_[a];
  for (int k = 0; k < me_; ++k) dy[k] = u_[ng_ + k];
}

}  // namespace grasplmi::solver::detail
