#pragma once
/// \file batch.hpp
/// Many grasp problems at once, on every core: how a grasp planner scores
/// candidates. Results come back in input order; a stream is read in
/// bounded chunks, so memory stays flat however long the input.

#include <cstddef>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grasplmi/analysis.hpp"
#include "grasplmi/problem.hpp"

namespace grasplmi {

/// The format's command names of the three problems (`closure`, ...).
std::optional<Analysis> analysis_from_string(std::string_view name);
std::string_view to_string(Analysis analysis);

/// One problem, as the single commands would: `optimize` uses the
/// problem's own objective (else maxdet_all).
GraspResult analyze(const GraspProblem& problem, Analysis analysis);

/// Solves every problem with `threads` workers (0: one per core).
std::vector<GraspResult> analyze_all(const std::vector<GraspProblem>& problems, Analysis analysis, int threads = 0);

/// Progress of a stream: results written, and the fraction of the input
/// read when its size is known (else negative).
using BatchProgress = std::function<void(size_t lines_done, double fraction_read)>;

struct BatchOptions {
  Analysis analysis = Analysis::optimize;
  int threads = 0;                     ///< workers; 0: one per core
  std::string base_dir;                ///< for relative URDF paths
  int linearize = 0;                   ///< > 0: every problem with N-facet pyramids
  std::optional<size_t> input_size;    ///< bytes, when known, for the progress fraction
  BatchProgress progress;              ///< called after each result is handed to the output
  size_t window = 0;                   ///< lines in flight at most; 0: 64 per worker
};

struct BatchSummary {
  size_t lines = 0;   ///< results written
  size_t errors = 0;  ///< lines refused (bad JSON or a bad field)
};

/// JSON Lines in, JSON Lines out: one problem per line, one result per line
/// (the single command's JSON on one line), in input order. A bad line
/// gives `{"line": N, "error": "..."}` (N counted from 1) and the rest go on.
/// One thread reads, the workers solve, this thread writes each result as
/// soon as those before it are written (so a planner feeding one line at a
/// time gets its answer at once); at most `window` lines are held, so
/// memory stays flat however long the input.
BatchSummary run_batch(std::istream& in, std::ostream& out, const BatchOptions& options);

/// The number of workers `threads = 0` means: the hardware's threads.
int default_threads();

}  // namespace grasplmi
