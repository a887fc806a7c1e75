#include "grouping.hpp"

#include <cstddef>
#include <numeric>

namespace grasplmi::solver::detail {

std::vector<char> shared_variables(const std::vector<int>& count, int most) {
  std::vector<char> shared(count.size());
  for (std::size_t v = 0; v < count.size(); ++v) shared[v] = count[v] > most || count[v] == 0;
  return shared;
}

void VariableGroups::reset(int p) {
  parent_.resize(p);
  std::iota(parent_.begin(), parent_.end(), 0);
}

void VariableGroups::number(const std::vector<char>& shared, std::vector<int>& var_group, std::vector<int>& var_local,
                            std::vector<int>& sizes, std::vector<int>& globals, std::vector<int>& var_global) {
  const int p = static_cast<int>(parent_.size());
  std::vector<int> group_of_root(p, -1);
  var_group.assign(p, -1);
  var_local.assign(p, -1);
  var_global.assign(p, -1);
  sizes.clear();
  globals.clear();
  for (int v = 0; v < p; ++v) {
    if (shared[v]) {
      var_global[v] = static_cast<int>(globals.size());
      globals.push_back(v);
      continue;
    }
    int& g = group_of_root[root(v)];
    if (g < 0) {
      g = static_cast<int>(sizes.size());
      sizes.push_back(0);
    }
    var_group[v] = g;
    var_local[v] = sizes[g]++;
  }
}

}  // namespace grasplmi::solver::detail
