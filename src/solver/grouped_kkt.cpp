#include "grouped_kkt.hpp"

#include <numeric>

#include "small_dense.hpp"

namespace grasplmi::solver::detail {

namespace {
// A variable in more blocks than this is global (a margin, a shared bound;
// a contact's forces are in 3-5 blocks).
constexpr int kGlobalBlocks = 8;
// At most this many global variables (they are eliminated densely).
constexpr int kMaxGlobals = 16;
// Proximal term on the diagonal, relative to its largest entry: keeps
// variables that no block determines solvable (refinement removes it). Of
// rounding's size: at 1e-13 it swamped the small eigenvalue of a contact
// whose cone is active near the end (its matrix spans 1/mu to mu), and
// refinement stalled; on a 1000-contact grasp 93 linear solves a solve
// became 78, with the same iterations.
constexpr double kProximal = 1e-16;

/// Loops over a group's n variables, with n fixed at compile time for the
/// sizes contacts give (N > 0) so that they unroll; N = 0: n at run time.
template <int N>
struct Group {
  int n;
  int size() const { return N > 0 ? N : n; }
  void cholesky_solve(const double* L, double* x) const { detail::cholesky_solve<N>(L, n, x); }
  double dot(const double* a, const double* b) const {
    double s = 0;
    for (int i = 0; i < size(); ++i) s += a[i] * b[i];
    return s;
  }
  /// X = H^-1 E (nc columns) and S -= E'X (S: nc x nc, column-major).
  void eliminate(const double* L, const double* E, double* X, int nc, double* S) const {
    const int m = size();
    std::copy(E, E + m * nc, X);
    for (int c = 0; c < nc; ++c) cholesky_solve(L, X + c * m);
    for (int c = 0; c < nc; ++c)
      for (int r = c; r < nc; ++r) {
        const double v = dot(E + r * m, X + c * m);
        S[c * nc + r] -= v;
        if (r != c) S[r * nc + c] -= v;
      }
  }
  /// t = H^-1 r[gv]; rc -= E't.
  void forward(const double* L, const double* E, const int* gv, const double* r, double* t, double* rc,
               int nc) const {
    for (int i = 0; i < size(); ++i) t[i] = r[gv[i]];
    cholesky_solve(L, t);
    for (int c = 0; c < nc; ++c) rc[c] -= dot(E + c * size(), t);
  }
  /// dx[gv] = t - X u.
  void back(const double* X, const int* gv, const double* t, const double* u, double* dx, int nc) const {
    for (int i = 0; i < size(); ++i) {
      double a = t[i];
      for (int c = 0; c < nc; ++c) a -= X[c * size() + i] * u[c];
      dx[gv[i]] = a;
    }
  }
};

/// Calls f(Group<N>{n}) with N = n for the common sizes, 0 otherwise.
template <typename F>
void with_group(int n, F&& f) {
  switch (n) {
    case 1: return f(Group<1>{1});
    case 2: return f(Group<2>{2});
    case 3: return f(Group<3>{3});
    case 4: return f(Group<4>{4});
    case 6: return f(Group<6>{6});
    default: return f(Group<0>{n});
  }
}

int find(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}
}  // namespace

bool GroupedKkt::setup(int p, int me, const std::vector<int>& vars, const std::vector<int>& offsets,
                       const std::vector<int>& rows, int max_group) {
  p_ = p;
  me_ = me;
  offsets_ = offsets;
  const int nb = static_cast<int>(offsets.size()) - 1;
  std::vector<int> count(p, 0);
  for (int v : vars) ++count[v];
  std::vector<char> global(p);
  int shared = 0;
  for (int v = 0; v < p; ++v) {
    global[v] = count[v] > kGlobalBlocks || count[v] == 0;
    shared += global[v];
  }
  if (shared > kMaxGlobals) return false;  // (not a grouped structure)
  // Groups: the variables that blocks tie together (globals aside). While a
  // group is too large, or its blocks have fewer rows than it has variables
  // (its matrix would be singular, whatever the data: the factor's shift
  // would then decide the solve), its variable in the most blocks (a shared
  // bound, a small grasp's margin) goes global, up to kMaxGlobals of them.
  std::vector<int> parent(p), size(p), height(p);
  for (int tries = 0;; ++tries) {
    std::iota(parent.begin(), parent.end(), 0);
    for (int j = 0; j < nb; ++j) {
      int first = -1;
      for (int k = offsets[j]; k < offsets[j + 1]; ++k) {
        const int v = vars[k];
        if (global[v]) continue;
        if (first < 0) {
          first = v;
        } else {
          parent[find(parent, v)] = find(parent, first);
        }
      }
    }
    std::fill(size.begin(), size.end(), 0);
    std::fill(height.begin(), height.end(), 0);
    for (int v = 0; v < p; ++v)
      if (!global[v]) ++size[find(parent, v)];
    for (int j = 0; j < nb; ++j)
      for (int k = offsets[j]; k < offsets[j + 1]; ++k)
        if (!global[vars[k]]) {
          height[find(parent, vars[k])] += rows[j];
          break;
        }
    int worst = -1;  // the most shared variable of a group that is too large or short
    for (int v = 0; v < p; ++v) {
      if (global[v]) continue;
      const int r = find(parent, v);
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
  std::vector<int> group_of_root(p, -1), var_group(p, -1), var_local(p, -1), global_index(p, -1);
  group_size_.clear();
  globals_.clear();
  for (int v = 0; v < p; ++v) {
    if (global[v]) {
      global_index[v] = static_cast<int>(globals_.size());
      globals_.push_back(v);
      continue;
    }
    int& g = group_of_root[find(parent, v)];
    if (g < 0) {
      g = static_cast<int>(group_size_.size());
      group_size_.push_back(0);
    }
    var_group[v] = g;
    var_local[v] = group_size_[g]++;
  }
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
  block_group_.assign(nb, -1);
  code_.assign(vars.size(), 0);
  for (int j = 0; j < nb; ++j)
    for (int k = offsets[j]; k < offsets[j + 1]; ++k) {
      const int v = vars[k];
      if (global[v]) {
        code_[k] = -1 - global_index[v];
      } else {
        code_[k] = var_local[v];
        block_group_[j] = var_group[v];
      }
    }
  H_.setZero(h_off_[G]);
  L_.setZero(h_off_[G]);
  E_.setZero(e_off_[G]);
  X_.setZero(e_off_[G]);
  t_.setZero(var_off_[G]);
  C_.setZero(ng_, ng_);
  S_.setZero(nc_, nc_);
  rc_.setZero(nc_);
  u_.setZero(nc_);
  pivots_.assign(nc_, 0);
  return true;
}

void GroupedKkt::begin() {
  H_.setZero();
  C_.setZero();
  // (E's coupling to the globals accumulates; its equality columns are set
  // by factor.)
  for (int g = 0; g < num_groups(); ++g) {
    const int n = group_size_[g];
    std::fill(E_.data() + e_off_[g], E_.data() + e_off_[g] + n * ng_, 0.0);
  }
}

void GroupedKkt::add(int j, const double* K) {
  const int off = offsets_[j], nv = offsets_[j + 1] - off, g = block_group_[j];
  const int* code = code_.data() + off;
  const int n = g >= 0 ? group_size_[g] : 0;
  double* H = g >= 0 ? H_.data() + h_off_[g] : nullptr;
  double* E = g >= 0 ? E_.data() + e_off_[g] : nullptr;
  for (int b = 0; b < nv; ++b) {
    const int cb = code[b];
    for (int a = 0; a < nv; ++a) {
      const int ca = code[a];
      const double k = K[b * nv + a];
      if (ca >= 0 && cb >= 0) {
        H[cb * n + ca] += k;
      } else if (ca >= 0) {
        E[(-1 - cb) * n + ca] += k;  // M_gG: the group's rows, a global's column
      } else if (cb < 0) {
        C_(-1 - ca, -1 - cb) += k;
      }
    }
  }
}

bool GroupedKkt::factor(const MatX& A) {
  // S = D - sum_g E_g' H_g^-1 E_g, with D = [M_GG, A_G'; A_G, 0].
  S_.setZero();
  for (int a = 0; a < ng_; ++a) {
    for (int b = 0; b < ng_; ++b) S_(a, b) = C_(a, b);
    S_(a, a) += kProximal * (1.0 + std::abs(C_(a, a)));
    for (int k = 0; k < me_; ++k) S_(a, ng_ + k) = S_(ng_ + k, a) = A(k, globals_[a]);
  }
  for (int g = 0; g < num_groups(); ++g) {
    const int n = group_size_[g];
    const double* H = H_.data() + h_off_[g];
    double* L = L_.data() + h_off_[g];
    double big = 0;
    for (int i = 0; i < n; ++i) big = std::max(big, std::abs(H[i * n + i]));
    // Near the boundary a group's matrix can lose definiteness to rounding: a
    // larger shift then restores it, and refinement works against the
    // unshifted system.
    bool ok = false;
    for (double shift = kProximal; !ok && shift < 1e-4; shift *= 100) {
      std::copy(H, H + n * n, L);
      for (int i = 0; i < n; ++i) L[i * n + i] += shift * (1.0 + big);
      ok = cholesky(L, n);
    }
    if (!ok) return false;
    double* E = E_.data() + e_off_[g];
    const int* gv = group_var_.data() + var_off_[g];
    const double* a = A.data();  // (me x p, column-major)
    for (int k = 0; k < me_; ++k)
      for (int i = 0; i < n; ++i) E[(ng_ + k) * n + i] = a[gv[i] * me_ + k];
    with_group(n, [&](auto grp) { grp.eliminate(L, E, X_.data() + e_off_[g], nc_, S_.data()); });
  }
  return nc_ == 0 || lu_factor(S_.data(), nc_, pivots_.data());
}

void GroupedKkt::solve(const VecX& r, const VecX& q, VecX& dx, VecX& dy) {
  for (int a = 0; a < ng_; ++a) rc_[a] = r[globals_[a]];
  for (int k = 0; k < me_; ++k) rc_[ng_ + k] = q[k];
  const double* R = r.data();
  double* rc = rc_.data();
  for (int g = 0; g < num_groups(); ++g)
    with_group(group_size_[g], [&](auto grp) {
      grp.forward(L_.data() + h_off_[g], E_.data() + e_off_[g], group_var_.data() + var_off_[g], R,
                  t_.data() + var_off_[g], rc, nc_);
    });
  u_ = rc_;
  if (nc_ > 0) lu_solve(S_.data(), nc_, pivots_.data(), u_.data());
  double* DX = dx.data();
  for (int g = 0; g < num_groups(); ++g)
    with_group(group_size_[g], [&](auto grp) {
      grp.back(X_.data() + e_off_[g], group_var_.data() + var_off_[g], t_.data() + var_off_[g], u_.data(), DX,
               nc_);
    });
  for (int a = 0; a < ng_; ++a) dx[globals_[a]] = u_[a];
  for (int k = 0; k < me_; ++k) dy[k] = u_[ng_ + k];
}

}  // namespace grasplmi::solver::detail
