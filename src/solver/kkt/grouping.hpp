#pragma once
// The one grouping routine of both eliminations (the grouped back end's,
// grouped_elimination.cpp, and the block elimination's, schur.cpp): the
// variables that blocks tie together, found by union-find, with the
// variables that many blocks share (a margin t, a common bound) left out to
// be eliminated densely. Private to the solver.

#include <vector>

namespace grasplmi::solver::detail {

/// Shared variables: those in more than `most` blocks, and those in none
/// (no block determines them). count[v]: the blocks variable v is in. (A
/// contact's forces are in 3 to 5 blocks; a margin or a common bound in all.)
std::vector<char> shared_variables(const std::vector<int>& count, int most);

class VariableGroups {
 public:
  /// Starts over: p variables, each its own group.
  void reset(int p);
  /// Ties the variables vars[0 .. n) that are not shared into one group.
  void tie(const int* vars, int n, const std::vector<char>& shared) {
    int first = -1;
    for (int k = 0; k < n; ++k) {
      const int v = vars[k];
      if (shared[v]) continue;
      if (first < 0) {
        first = v;
      } else {
        parent_[root(v)] = root(first);
      }
    }
  }
  /// The group (its root variable) of v.
  int root(int v) {
    while (parent_[v] != v) v = parent_[v] = parent_[parent_[v]];  // (path halving)
    return v;
  }
  /// Numbers the groups in the order of their first variables: each
  /// non-shared variable's group and its place in it (var_group,
  /// var_local, -1 for shared ones), the groups' sizes, and the shared
  /// variables in order (globals) with their index (var_global, -1 for the
  /// others).
  void number(const std::vector<char>& shared, std::vector<int>& var_group, std::vector<int>& var_local,
              std::vector<int>& sizes, std::vector<int>& globals, std::vector<int>& var_global);

 private:
  std::vector<int> parent_;
};

}  // namespace grasplmi::solver::detail
