#pragma once
// The established LP reference: GLPK (Debian's libglpk-dev) on the
// linearized-cone LP min sum d_i n_i, G x = F, L_i x_i >= 0 (the pyramids of
// grasplmi::linearized_cone), lower <= x <= upper.
#include <glpk.h>

#include <climits>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "grasplmi/friction_cone.hpp"
#include "grasplmi/problem.hpp"

namespace glpk_reference {

using namespace grasplmi;

/// The same LP through GLPK: min sum d_i n_i, G x = F, L_i x_i >= 0,
/// lower <= x <= upper. Returns the optimum, or NaN when GLPK finds no
/// feasible point.
inline glp_prob* build(const GraspProblem& p, int facets) {
  const MatX G = grasp_map(p.contacts);
  const int m = static_cast<int>(G.cols());
  glp_term_out(GLP_OFF);  // glp_scale_prob and friends print otherwise
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MIN);
  glp_add_cols(lp, m);
  const auto off = wrench_offsets(p.contacts);
  for (int j = 0; j < m; ++j) {
    const double lo = p.force_bounds ? p.force_bounds->lower[j] : -INFINITY;
    const double hi = p.force_bounds ? p.force_bounds->upper[j] : INFINITY;
    const int type = std::isfinite(lo) ? (std::isfinite(hi) ? GLP_DB : GLP_LO) : (std::isfinite(hi) ? GLP_UP : GLP_FR);
    glp_set_col_bnds(lp, j + 1, type, std::isfinite(lo) ? lo : 0, std::isfinite(hi) ? hi : 0);
  }
  for (size_t i = 0; i < p.contacts.size(); ++i)
    glp_set_obj_coef(lp, off[i] + normal_index(p.contacts[i].model) + 1, p.objective->weights[i]);
  std::vector<int> ia{0}, ja{0};
  std::vector<double> ar{0};
  int row = 0;
  for (int r = 0; r < 6; ++r) {
    glp_add_rows(lp, 1);
    ++row;
    glp_set_row_bnds(lp, row, GLP_FX, p.wrench[r], p.wrench[r]);
    for (int j = 0; j < m; ++j)
      if (G(r, j) != 0) {
        ia.push_back(row);
        ja.push_back(j + 1);
        ar.push_back(G(r, j));
      }
  }
  for (size_t i = 0; i < p.contacts.size(); ++i) {
    const MatX L = linearized_cone(p.contacts[i], facets);
    for (Eigen::Index q = 0; q < L.rows(); ++q) {
      glp_add_rows(lp, 1);
      ++row;
      glp_set_row_bnds(lp, row, GLP_LO, 0, 0);
      for (Eigen::Index a = 0; a < L.cols(); ++a)
        if (L(q, a) != 0) {
          ia.push_back(row);
          ja.push_back(off[i] + static_cast<int>(a) + 1);
          ar.push_back(L(q, a));
        }
    }
  }
  glp_load_matrix(lp, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  return lp;
}

/// Solves an LP from build(): the floating simplex, then the exact one from
/// its basis. Returns the optimum, or NaN when infeasible.
inline double solve(glp_prob* lp) {
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.it_lim = 20000;
  glp_scale_prob(lp, GLP_SF_AUTO);
  // GLPK's floating-point simplex stalls on some of these degenerate LPs
  // and calls a few strictly feasible ones infeasible; its exact (rational)
  // simplex, started from the basis the floating one reached, settles them.
  glp_simplex(lp, &parm);
  parm.it_lim = INT_MAX;
  glp_exact(lp, &parm);
  double out = NAN;
  if (glp_get_status(lp) == GLP_OPT) out = glp_get_obj_val(lp);
  else if (glp_get_status(lp) != GLP_NOFEAS) throw std::runtime_error("GLPK gave no verdict, status " + std::to_string(glp_get_status(lp)));
  return out;
}


/// The optimum of the `facets`-facet LP, or NaN when it has no solution.
inline double min_normal(const GraspProblem& p, int facets) {
  glp_prob* lp = build(p, facets);
  const double out = solve(lp);
  glp_delete_prob(lp);
  return out;
}

}  // namespace glpk_reference
