// Batches: a reader, a pool of workers, each with its own problems and solver
// workspaces, and a writer that prints results in input order; they share
// only a bounded window of lines in flight.
#include "grasplmi/batch.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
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
/// Lines of a stream, read a buffer at a time. A line past
/// limits::kFileBytes keeps only its first limit + 1 bytes (the rest is
/// skipped up to its end), so that endless input without a newline cannot
/// exhaust memory. It takes only the bytes that wait already (buffered, left
/// in a regular file, or in a pipe: libstdc++'s filebuf asks the descriptor),
/// and calls `before_wait()` before each read that may block, so that the
/// output can be flushed just then: a caller feeding a line at a time gets
/// its answer at once, while a file's results go out in large writes.
class LineReader {
 public:
  explicit LineReader(std::istream& in) : buf_(in.rdbuf()) {}

  template <class BeforeWait>
  bool next(std::string& line, const BeforeWait& before_wait) {
    line.clear();
    bool any = false;
    while (true) {
      if (pos_ == chunk_.size() && !refill(before_wait)) return any;
      any = true;
      const char* begin = chunk_.data() + pos_;
      const size_t left = chunk_.size() - pos_;
      const void* newline = std::memchr(begin, '\n', left);
      const size_t length = newline ? static_cast<size_t>(static_cast<const char*>(newline) - begin) : left;
      const size_t room = limits::kFileBytes + 1 - std::min(line.size(), limits::kFileBytes + 1);
      line.append(begin, std::min(length, room));
      pos_ += length;
      if (newline) {
        ++pos_;
        return true;
      }
    }
  }

 private:
  static constexpr std::streamsize kChunk = 64 * 1024;

  template <class BeforeWait>
  bool refill(const BeforeWait& before_wait) {
    std::streamsize waiting = buf_->in_avail();
    if (waiting <= 0) {
      before_wait();
      if (buf_->sgetc() == std::char_traits<char>::eof()) return false;  // (blocks until a byte or the end)
      waiting = std::max<std::streamsize>(1, buf_->in_avail());
    }
    chunk_.resize(static_cast<size_t>(std::min(waiting, kChunk)));
    chunk_.resize(static_cast<size_t>(buf_->sgetn(chunk_.data(), static_cast<std::streamsize>(chunk_.size()))));
    pos_ = 0;
    return !chunk_.empty();
  }

  std::streambuf* buf_;
  std::string chunk_;
  size_t pos_ = 0;
};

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

namespace {
/// Parses and solves one line into `result` (its JSON, or its error line);
/// true where the line was refused.
bool solve_line(GraspSolver& solver, const BatchOptions& o, const std::string& text, size_t number,
                std::string& result) {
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
}

/// Results on their way out, written in large pieces: std::filebuf writes
/// any piece of 1 KiB or more straight through with a system call of its
/// own, and a result is about that long.
class ResultWriter {
 public:
  explicit ResultWriter(std::ostream& out) : out_(out) { text_.reserve(2 * kPiece); }
  // (the normal path flushes; leaving by an exception, what is held is
  // written where the stream still takes it, and a second exception is
  // not let out of the unwinding)
  ~ResultWriter() {
    try {
      flush();
    } catch (...) {
    }
  }
  void add(const std::string& result) {
    text_ += result;
    text_ += '\n';
    if (text_.size() >= kPiece) write();
  }
  void flush() {
    write();
    out_.flush();
  }

 private:
  static constexpr size_t kPiece = 64 * 1024;
  void write() {
    out_.write(text_.data(), static_cast<std::streamsize>(text_.size()));
    text_.clear();
  }
  std::ostream& out_;
  std::string text_;
};

double fraction_read(const BatchOptions& o, size_t bytes_read) {
  return o.input_size && *o.input_size > 0 ? std::min(1.0, double(bytes_read) / double(*o.input_size)) : -1.0;
}

/// One worker: this thread reads, solves and writes in turn, with nothing
/// to hand between threads.
BatchSummary run_serial(std::istream& in, std::ostream& out, const BatchOptions& o) {
  BatchSummary summary;
  GraspSolver solver = worker_solver(o.analysis);
  std::string line, result;
  size_t bytes_read = 0;
  ResultWriter writer(out);
  LineReader lines(in);
  while (lines.next(line, [&] { writer.flush(); })) {
    bytes_read += line.size() + 1;
    summary.errors += solve_line(solver, o, line, summary.lines + 1, result);
    writer.add(result);
    ++summary.lines;
    if (o.progress) o.progress(summary.lines, fraction_read(o, bytes_read));
  }
  writer.flush();
  return summary;
}

/// Several workers: one thread reads, the workers solve, this one writes.
BatchSummary run_parallel(std::istream& in, std::ostream& out, const BatchOptions& o, int workers) {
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
  // false while the reader waits for input (and so, perhaps, the caller
  // for the results written so far)
  bool reading = true;
  std::mutex mu;
  std::condition_variable work_ready, result_ready, space_free;

  std::thread reader([&] {
    std::string line;
    LineReader lines(in);
    while (true) {
      const bool got = lines.next(line, [&] {
        const std::lock_guard<std::mutex> lock(mu);
        reading = false;
        result_ready.notify_one();
      });
      std::unique_lock<std::mutex> lock(mu);
      reading = true;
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
        const bool bad = solve_line(solver, o, text, index + 1, result);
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
    ResultWriter writer(out);
    std::unique_lock<std::mutex> lock(mu);
    bool unflushed = false;
    while (true) {
      result_ready.wait(lock, [&] {
        return (!slots.empty() && slots.front().done) || (eof && slots.empty()) || (unflushed && !reading);
      });
      if (slots.empty() && eof) break;
      if (slots.empty() || !slots.front().done) {  // the reader waits for input: flush what is written
        lock.unlock();
        writer.flush();
        unflushed = false;
        lock.lock();
        continue;
      }
      std::string result = std::move(slots.front().result);
      summary.errors += slots.front().bad;
      slots.pop_front();
      ++first;
      space_free.notify_one();
      const double fraction = fraction_read(o, bytes_read);
      lock.unlock();
      writer.add(result);
      unflushed = true;
      ++summary.lines;
      if (o.progress) o.progress(summary.lines, fraction);
      lock.lock();
    }
    lock.unlock();
    writer.flush();
  }
  reader.join();
  for (auto& t : pool) t.join();
  return summary;
}
}  // namespace

BatchSummary run_batch(std::istream& in, std::ostream& out, const BatchOptions& o) {
  const int workers = o.threads > 0 ? o.threads : default_threads();
  // std::cin is tied to std::cout: every read would flush the output (and
  // from the reader thread while this one writes). Untie for the batch.
  std::ostream* const tied = in.tie(nullptr);
  const BatchSummary summary = workers <= 1 ? run_serial(in, out, o) : run_parallel(in, out, o, workers);
  out.flush();
  in.tie(tied);
  return summary;
}

}  // namespace grasplmi
