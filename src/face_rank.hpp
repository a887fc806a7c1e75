#pragma once
// Rank tests of an optimum's faces (the gradient's differentiability,
// analysis.cpp): whether no direction of the variables keeps every active
// face, and whether the faces' multipliers are unique. Each active block
// touches one contact's variables and a few shared ones (the margin t, the
// min_max_force bound), while the equilibrium rows touch all: so the tests
// eliminate each contact's variables on their own (a small SVD a contact)
// and leave a dense test of at most the equality rows' and shared
// variables' size. Linear in the contacts, where dense pivoted QRs of the
// whole would be cubic; dense where the blocks share too much (a dense
// admissible basis), with the same answer.
#include <vector>

#include "grasplmi/contact.hpp"

namespace grasplmi::detail {

/// A row (or column) over the n variables, by its nonzero entries.
struct SparseVector {
  std::vector<int> index;
  std::vector<double> value;
};

/// Whether [A; rows] (A dense, me x n; rows sparse) has full column rank:
/// no nonzero d with A d = 0 and r' d = 0 for every row r. Ranks by a
/// relative tolerance of 1e-8, as a pivoted QR of the whole would take them.
/// `shared`: the variables that rows of many groups touch (the margin t, the
/// min_max_force bound); the others split into groups, each row's in one.
bool full_column_rank(const MatX& A, const std::vector<SparseVector>& rows, int n, const std::vector<int>& shared);

/// Whether the columns [A', columns] (A dense, me x n; columns sparse, in
/// R^n) are independent: no nonzero (g, b) with A' g + sum_c b_c c = 0.
bool independent_columns(const MatX& A, const std::vector<SparseVector>& columns, int n,
                         const std::vector<int>& shared);

/// The same tests by one dense pivoted QR of the whole (the reference of
/// the tests, and the path where the blocks share too many variables).
bool full_column_rank_dense(const MatX& A, const std::vector<SparseVector>& rows, int n);
bool independent_columns_dense(const MatX& A, const std::vector<SparseVector>& columns, int n);

}  // namespace grasplmi::detail
