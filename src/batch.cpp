// Batches: a pool of workers over chunks of input, each worker with its own
// problems and solver workspaces (nothing is shared but the chunk's slots),
// output written in input order after each chunk.
#include "grasplmi/batch.hpp"

#include <algorithm>
#include <atomic>
#include <istream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <thread>

#include "grasplmi/report.hpp"

namespace grasplmi {

std::optional<Analysis> analysis_from_string(std::string_view name) {
  for (auto a : {Analysis::closure, Analysis::feasibility, Analysis::optimize})
    if (to_string(a) == name) return a;
  return std::nullopt;
}

std::string_view to_string(Analysis analysis) {
  switch (analysis) {
    case Analysis::closure: return "closure";
    case Analysis::feasibility: return "feasibility";
    case Analysis::optimize: return "optimize";
  }
  return "unknown";
}

int default_threads() { return std::max(1u, std::thread::hardware_concurrency()); }

GraspResult analyze(const GraspProblem& problem, Analysis analysis) {
  switch (analysis) {
    case Analysis::closure: return force_closure(problem);
    case Analysis::feasibility: return force_feasibility(problem);
    case Analysis::optimize: break;
  }
  return force_optimization(problem, problem.objective_or_default());
}

namespace {

/// Runs `work(i)` for i in [0, n) on `threads` workers.
template <class Work>
void parallel_for(size_t n, int threads, const Work& work) {
  const int workers = static_cast<int>(std::min<size_t>(n, static_cast<size_t>(threads > 0 ? threads : default_threads())));
  if (workers <= 1) {
    for (size_t i = 0; i < n; ++i) work(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w)
    pool.emplace_back([&] {
      for (size_t i = next++; i < n; i = next++) work(i);
    });
  for (auto& t : pool) t.join();
}

std::string error_line(size_t line, const std::string& what) {
  return nlohmann::json{{"line", line}, {"error", what}}.dump();
}

}  // namespace

std::vector<GraspResult> analyze_all(const std::vector<GraspProblem>& problems, Analysis analysis, int threads) {
  std::vector<GraspResult> out(problems.size());
  parallel_for(problems.size(), threads, [&](size_t i) { out[i] = analyze(problems[i], analysis); });
  return out;
}

BatchSummary run_batch(std::istream& in, std::ostream& out, Analysis analysis, int threads, const std::string& base_dir,
                       std::optional<size_t> input_size, const BatchProgress& progress) {
  const int workers = threads > 0 ? threads : default_threads();
  // Enough lines per chunk to keep every worker busy, few enough that a
  // chunk's text and results stay small.
  const size_t chunk = 64 * static_cast<size_t>(workers);
  BatchSummary summary;
  std::vector<std::string> lines, results;
  std::vector<char> bad;
  size_t line_number = 0, bytes_read = 0;
  std::string line;
  while (in) {
    lines.clear();
    while (lines.size() < chunk && std::getline(in, line)) {
      bytes_read += line.size() + 1;
      lines.push_back(std::move(line));
    }
    if (lines.empty()) break;
    results.assign(lines.size(), std::string());
    bad.assign(lines.size(), 0);
    parallel_for(lines.size(), workers, [&](size_t i) {
      const size_t number = line_number + i + 1;
      const std::string& text = lines[i];
      if (text.find_first_not_of(" \t\r") == std::string::npos) {
        results[i] = error_line(number, "empty line; expected one problem (a JSON object)");
        bad[i] = 1;
        return;
      }
      try {
        const GraspProblem p = parse_problem(text, nullptr, base_dir);
        results[i] = result_json(analyze(p, analysis), -1);
      } catch (const ProblemError& e) {
        results[i] = error_line(number, e.what());
        bad[i] = 1;
      } catch (const std::exception& e) {
        results[i] = error_line(number, std::string("internal error: ") + e.what());
        bad[i] = 1;
      }
    });
    for (size_t i = 0; i < results.size(); ++i) {
      out << results[i] << '\n';
      summary.errors += bad[i];
    }
    out.flush();
    line_number += lines.size();
    summary.lines += lines.size();
    if (progress)
      progress(summary.lines, input_size && *input_size > 0 ? std::min(1.0, double(bytes_read) / double(*input_size)) : -1.0);
  }
  return summary;
}

}  // namespace grasplmi
