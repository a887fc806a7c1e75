#pragma once
// The trajectory's way into a GraspSequence: each step's grasp map is
// analysed once, for the step's null space, and the sequence's formulation
// takes that analysis rather than doing it again.
#include "grasp_rank.hpp"
#include "grasplmi/analysis.hpp"

namespace grasplmi::detail {

struct SequenceAccess {
  /// GraspSequence::solve on a problem whose grasp map `analysed` (where
  /// not null) is the analysis of, made with the least-norm force.
  static const GraspResult& solve(GraspSequence& sequence, const GraspProblem& problem, const GraspMapRank* analysed);
};

}  // namespace grasplmi::detail
