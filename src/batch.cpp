// Batches: a reader, a pool of workers, each with its own problems and solver
// workspaces, and a writer that prints results in input order; they share
// only a bounded window of lines in flight.
#include "grasplmi/batch.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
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
/// std::getline, but a line past limits::kFileBytes keeps only its first
/// limit + 1 bytes (the rest is skipped up to its end), so that endless
/// input without a newline cannot exhaust memory.
bool read_line(std::istream& in, std::string& line) {
  line.clear();
  std::streambuf* buf = in.rdbuf();
  bool any = false;
  for (int c = buf->sbumpc(); c != std::char_traits<char>::eof(); c = buf->sbumpc()) {
    any = true;
    if (c == '\n') return true;
    if (line.size() <= limits::kFileBytes) line.push_back(static_cast<char>(c));
  }
  return any;
}


/// Runs `work(i, w)` for i in [0, n) on `threads` workers, w the worker's
/// number (in [0, workers)), so that each can keep state of its own.
template <class Work>
void parallel_for(size_t n, int workers, const Work& work) {
  if (workers <= 1) {
    for (size_t i = 0; i < n; ++i) work(i, 0);
    return;
  }
  std::atomic<size_t> next{0};
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w)
    pool.emplace_back([&, w] {
      for (size_t i = next++; i < n; i = next++) work(i, w);
    });
  for (auto& t : pool) t.join();
}

/// What one worker solves with: a GraspSolver for the batch's analysis
/// (each problem's own objective), whose solver is set up once for all the
/// worker's problems of one structure and updated in place for each.
GraspSolver worker_solver(Analysis analysis) { return GraspSolver(analysis); }

std::string error_line(size_t line, const std::string& what) {
  // (a message may quote the line's own bytes, which need not be UTF-8:
  // nlohmann's "last read: ..." of malformed JSON; those print as U+FFFD)
  return nlohmann::json{{"line", line}, {"error", what}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

std::vector<GraspResult> analyze_all(const std::vector<GraspProblem>& problems, Analysis analysis, int threads) {
  std::vector<GraspResult> out(problems.size());
  const int workers =
      static_cast<int>(std::min<size_t>(problems.size(), static_cast<size_t>(threads > 0 ? threads : default_threads())));
  std::vector<GraspSolver> solvers;
  for (int w = 0; w < std::max(workers, 1); ++w) solvers.push_back(worker_solver(analysis));
  parallel_for(problems.size(), workers, [&](size_t i, int w) { out[i] = solvers[w].solve(problems[i]); });
  return out;
}

BatchSummary run_batch(std::istream& in, std::ostream& out, const BatchOptions& o) {
  const int workers = o.threads > 0 ? o.threads : default_threads();
  const size_t window = o.window > 0 ? o.window : 64 * static_cast<size_t>(workers);

  struct Slot {
    std::string text;
    std::string result;
    bool done = false, bad = false;
  };
  // Lines in flight, oldest first; `first` is the input index of the front.
  std::deque<Slot> slots;
  size_t first = 0, next_claim = 0, bytes_read = 0;
  bool eof = false;
  std::mutex mu;
  std::condition_variable work_ready, result_ready, space_free;

  // std::cin is tied to std::cout: every read would flush the output from
  // the reader thread while this one writes. Untie for the batch.
  std::ostream* const tied = in.tie(nullptr);

  std::thread reader([&] {
    std::string line;
    while (true) {
      const bool got = read_line(in, line);
      std::unique_lock<std::mutex> lock(mu);
      if (!got) {
        eof = true;
        break;
      }
      space_free.wait(lock, [&] { return slots.size() < window; });
      bytes_read += line.size() + 1;
      slots.emplace_back();
      slots.back().text = std::move(line);
      work_ready.notify_one();
    }
    work_ready.notify_all();
    result_ready.notify_all();
  });

  const auto solve_line = [&](GraspSolver& solver, const std::string& text, size_t number, std::string& result) {
    if (text.size() > limits::kFileBytes) {
      result = error_line(number, "line is over 256 MiB, the accepted size of a problem");
      return true;
    }
    if (text.find_first_not_of(" \t\r") == std::string::npos) {
      result = error_line(number, "empty line; expected one problem (a JSON object)");
      return true;
    }
    try {
      GraspProblem p = parse_problem(text, nullptr, o.base_dir);
      if (o.linearize > 0) p.linearize = o.linearize;
      result = result_json(solver.solve(p), -1);
      return false;
    } catch (const ProblemError& e) {
      result = error_line(number, e.what());
    } catch (const std::exception& e) {
      result = error_line(number, std::string("internal error: ") + e.what());
    }
    return true;
  };

  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w)
    pool.emplace_back([&] {
      GraspSolver solver = worker_solver(o.analysis);
      std::unique_lock<std::mutex> lock(mu);
      while (true) {
        work_ready.wait(lock, [&] { return next_claim < first + slots.size() || eof; });
        if (next_claim >= first + slots.size()) return;  // eof and nothing left
        const size_t index = next_claim++;
        const std::string text = std::move(slots[index - first].text);
        lock.unlock();
        std::string result;
        const bool bad = solve_line(solver, text, index + 1, result);
        lock.lock();
        Slot& s2 = slots[index - first];
        s2.result = std::move(result);
        s2.bad = bad;
        s2.done = true;
        if (index == first) result_ready.notify_one();
      }
    });

  BatchSummary summary;
  {
    std::unique_lock<std::mutex> lock(mu);
    while (true) {
      result_ready.wait(lock, [&] { return (!slots.empty() && slots.front().done) || (eof && slots.empty()); });
      if (slots.empty()) break;
      std::string result = std::move(slots.front().result);
      summary.errors += slots.front().bad;
      slots.pop_front();
      ++first;
      space_free.notify_one();
      const bool more_ready = !slots.empty() && slots.front().done;
      const double fraction =
          o.input_size && *o.input_size > 0 ? std::min(1.0, double(bytes_read) / double(*o.input_size)) : -1.0;
      lock.unlock();
      out << result << '\n';
      if (!more_ready) out.flush();  // an interactive caller waits for this line
      ++summary.lines;
      if (o.progress) o.progress(summary.lines, fraction);
      lock.lock();
    }
  }
  reader.join();
  for (auto& t : pool) t.join();
  out.flush();
  in.tie(tied);
  return summary;
}

}  // namespace grasplmi
