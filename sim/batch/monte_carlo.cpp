// Monte Carlo engine: parallel independent runs, deterministic gathering in run order,
// atomic outputs, progress, checkpoint/resume, and sweep tables. RunMonteCarlo takes one of
// four paths: a batch already finished on disk (--resume of a suite), a rank other than 0
// (serves rank 0), a batch found in the RunCache, or a fresh batch (RootBatch: checkpoint,
// local threads, the other ranks, progress, signals, outputs).
#include "sim/batch/monte_carlo.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "dist/mpi_context.h"
#include "gp/friction_field.h"
#include "results/atomic_file.h"
#include "results/batch_folder.h"
#include "results/shard.h"
#include "results/statistics.h"
#include "sim/batch/mc_internal.h"
#include "sim/batch/mc_messages.h"
#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"

namespace fasp::sim {

std::atomic<bool>& InterruptFlag() {
  static std::atomic<bool> flag{false};
  return flag;
}

results::BatchInfo BatchInfoOf(const Scenario& s, std::uint64_t seed) {
  results::BatchInfo b;
  b.name = s.name;
  b.label = s.label;
  b.scenario_hash = ScenarioHash(s);
  b.mode = s.mode;
  b.controller = s.controller_kind;
  b.solver = s.solver;
  b.seed = seed;
  b.risk = s.controller.risk;
  b.braking_model = std::string(controller::ToString(s.controller.braking_model));
  b.parameters = EffectiveParameters(s);
  return b;
}

results::McSummary Summarize(const Scenario& s, const std::vector<RunRow>& rows, std::uint64_t seed) {
  return results::Summarize(BatchInfoOf(s, seed), rows);
}

namespace {

using Clock = std::chrono::steady_clock;
using internal::BatchRows;
using internal::CheckpointFile;
using internal::kTagResult;
using internal::kTagWork;
using internal::ParallelRuns;
using internal::Scheduler;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The shard options, checked before anything runs.
void ValidateMcOptions(const McOptions& options) {
  const std::string shard =
      "--shard " + std::to_string(options.shard_index) + "/" + std::to_string(options.shard_count);
  if (options.shard_count < 1 || options.shard_index < 0 || options.shard_index >= options.shard_count) {
    throw std::invalid_argument(shard + ": need 0 <= i < n");
  }
  if (options.shard_count > 1 && options.shard_count > options.runs) {
    throw std::invalid_argument(shard + ": more shards than runs (" + std::to_string(options.runs) + ")");
  }
}

// Where a batch runs: its slice of the runs, the ranks, and the threads of this process.
struct BatchShape {
  int runs = 0;
  int ranks = 1;
  bool sharded = false;
  results::ShardSlice slice;
  int total = 0;  // runs of the slice
  int cores = 1;
  int jobs = 1;
};

BatchShape ShapeOf(const McOptions& options) {
  BatchShape b;
  b.runs = options.runs;
  b.ranks = dist::Size();
  b.sharded = options.shard_count > 1;
  b.slice = b.sharded ? results::SliceOf(b.runs, options.shard_index, options.shard_count)
                      : results::ShardSlice{0, b.runs};
  b.total = b.slice.end - b.slice.begin;
  b.cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // Default threads: the cores of the node shared by the ranks on it.
  const int default_jobs = std::max(1, b.cores / std::max(1, dist::LocalSize()));
  b.jobs = std::max(1, std::min(options.jobs > 0 ? options.jobs : default_jobs, std::max(1, b.total)));
  return b;
}

std::string FormatDuration(double s) {
  char buf[32];
  if (s < 90) {
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  } else if (s < 5400) {
    std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  }
  return buf;
}

// The files of a batch folder: runs.csv and summary.json, or for a shard records.csv
// (`shard_records`), then timing.json.
void WriteBatchFolder(const std::filesystem::path& out_dir, const McResult& result,
                      const std::string* shard_records = nullptr) {
  if (shard_records != nullptr) {
    results::WriteShardBatchFolder(out_dir, *shard_records, result.timing);
  } else {
    results::WriteBatchFolder(out_dir, result.rows, result.summary, result.timing);
  }
}

// The timing of a batch that ran nothing here (finished on disk, or reused).
results::McTiming UnrunTiming(const BatchShape& shape, Clock::time_point start) {
  results::McTiming t;
  t.wall_time_s = SecondsSince(start);
  t.jobs = shape.jobs;
  t.cores = shape.cores;
  return t;
}

// --resume of a suite: a batch that finished in the interrupted run is taken as it is on
// disk (its files are not rewritten). In one process only: under MPI the other ranks
// cannot see rank 0's folder, so a finished batch is run again (the same bytes).
std::optional<McResult> TakeFinishedBatch(const Scenario& scenario, const McOptions& options,
                                          const std::filesystem::path& out_dir, const BatchShape& shape,
                                          Clock::time_point start) {
  if (!options.resume || options.finished_batches == nullptr || shape.ranks != 1 || shape.sharded ||
      out_dir.empty() || options.finished_batches->count(out_dir.lexically_normal().string()) == 0 ||
      std::filesystem::exists(out_dir / "runs.partial.csv")) {
    return std::nullopt;
  }
  std::optional<results::McSummary> done =
      internal::FinishedBatch(scenario, options.seed, shape.runs, out_dir);
  if (!done) return std::nullopt;
  McResult result;
  result.summary = std::move(*done);
  result.timing = UnrunTiming(shape, start);
  result.timing.runs_resumed = shape.runs;
  return result;
}

// A batch found in options.reuse: its first `runs` rows (or all of them) are this batch's.
std::optional<McResult> TakeReusedBatch(const Scenario& scenario, const McOptions& options,
                                        const std::filesystem::path& out_dir, const BatchShape& shape,
                                        Clock::time_point start) {
  if (options.reuse == nullptr || options.proposal != nullptr || shape.ranks != 1 || shape.sharded ||
      options.resume) {
    return std::nullopt;
  }
  const std::vector<RunRow>* earlier = options.reuse->Find(scenario, options.seed, shape.runs);
  if (earlier == nullptr) return std::nullopt;
  McResult result;
  const std::size_t taken =
      options.reuse_whole_batch ? earlier->size() : static_cast<std::size_t>(shape.runs);
  result.rows.assign(earlier->begin(), earlier->begin() + static_cast<std::ptrdiff_t>(taken));
  result.summary = Summarize(scenario, result.rows, options.seed);
  result.timing = UnrunTiming(shape, start);
  result.timing.runs_reused = static_cast<std::int64_t>(taken);
  if (!out_dir.empty()) {
    WriteBatchFolder(out_dir, result);
    if (options.on_batch_written) options.on_batch_written(out_dir);
  }
  return result;
}

// One thread's runner: a closed loop kept across runs (allocated once), replaced after a
// run that threw.
struct Runner {
  const Scenario& scenario;
  const gp::FrictionField& field;
  const McOptions& options;
  std::unique_ptr<ClosedLoop> loop;
  std::vector<double> solve_times;

  void Run(int i, RunRow* row) {
    if (!loop) loop = std::make_unique<ClosedLoop>(scenario, field);
    RunOptions ro;
    ro.keep_log = false;
    ro.keep_plans = false;
    ro.solve_times_s = &solve_times;
    ro.proposal = options.proposal;
    const std::uint64_t seed = MixSeed(options.seed, i);
    row->run_index = i;
    row->seed = seed;
    try {
      if (options.before_run) options.before_run(i);
      RunLog log = loop->Run(seed, i, ro);
      row->metrics = log.metrics;
      row->status = RunStatus::kOk;
      row->error.clear();
    } catch (const std::exception& e) {
      // One run's fault does not end the batch: record it, start the next run on a fresh
      // runner (the failed one may hold a half-updated state).
      row->metrics = results::FailedRunMetrics();
      row->status = RunStatus::kFailed;
      row->error = e.what();
      loop.reset();
    }
  }
};

// The threads of a rank other than 0: they run the indices rank 0 sent (a queue) and collect
// the records in an outbox; after Push of no indices ("stop") they finish what is queued.
class RankWorkers {
 public:
  RankWorkers(const Scenario& scenario, const gp::FrictionField& field, const McOptions& options, int jobs)
      : jobs_(jobs), running_threads_(jobs) {
    for (int w = 0; w < jobs; ++w) {
      threads_.emplace_back([this, &scenario, &field, &options]() {
        Serve(Runner{scenario, field, options, {}, {}});
      });
    }
  }
  ~RankWorkers() { Stop(); }

  void Push(const std::vector<int>& runs) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (runs.empty()) stopped_ = true;
    queue_.insert(queue_.end(), runs.begin(), runs.end());
    wake_.notify_all();
  }
  struct State {
    bool failed = false;    // a thread threw
    bool want = false;      // ask for the next chunk: fewer runs queued than threads
    bool finished = false;  // stopped and every thread has ended
  };
  State Poll(bool requested) {
    std::lock_guard<std::mutex> lock(mutex_);
    State s;
    s.failed = static_cast<bool>(error_);
    s.want = !requested && !stopped_ && static_cast<int>(queue_.size()) < jobs_;
    s.finished = stopped_ && running_threads_ == 0;
    return s;
  }
  // The message to rank 0 with the records finished since the last one.
  std::string TakeOutbox(bool final) {
    std::lock_guard<std::mutex> lock(mutex_);
    internal::WorkerMessage m;
    m.threads = jobs_;
    m.final = final;
    m.solves = outbox_solves_;
    m.records = std::move(outbox_);
    outbox_.clear();
    outbox_solves_ = 0;
    return internal::EncodeWorkerMessage(m);
  }
  // Ends the threads after what is queued; rethrows the first exception a thread threw.
  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopped_ = true;
    }
    wake_.notify_all();
    for (auto& t : threads_) {
      if (t.joinable()) t.join();
    }
  }
  void RethrowError() {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void Serve(Runner runner) {
    try {
      while (true) {
        int i = 0;
        {
          std::unique_lock<std::mutex> lock(mutex_);
          wake_.wait(lock, [&] { return !queue_.empty() || stopped_ || error_; });
          if (queue_.empty() || error_) break;
          i = queue_.front();
          queue_.pop_front();
        }
        RunRow row;
        runner.Run(i, &row);
        std::lock_guard<std::mutex> lock(mutex_);
        outbox_.push_back(std::move(row));
        outbox_solves_ += static_cast<long long>(runner.solve_times.size());
        runner.solve_times.clear();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
      wake_.notify_all();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    --running_threads_;
  }

  const int jobs_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<int> queue_;
  std::vector<RunRow> outbox_;
  long long outbox_solves_ = 0;
  bool stopped_ = false;
  std::exception_ptr error_;
  int running_threads_;
  std::vector<std::thread> threads_;
};

// A rank other than 0: ask rank 0 for work, run it on `jobs` threads, send the records
// back. The next chunk is asked for while fewer runs than threads are still waiting, so
// the threads never idle between chunks; after "stop" the rank finishes what it holds and
// sends it with "final".
void ServeAsWorker(const Scenario& scenario, const gp::FrictionField& field, const McOptions& options,
                   int jobs) {
  RankWorkers workers(scenario, field, options, jobs);
  bool requested = false;
  while (true) {
    if (requested && dist::Probe(kTagWork, 0) >= 0) {
      const std::string work = dist::ReceiveText(0, kTagWork);
      requested = false;
      std::vector<int> runs;
      if (!internal::DecodeWork(work, &runs)) throw std::runtime_error("malformed work message from rank 0");
      workers.Push(runs);
    }
    const RankWorkers::State state = workers.Poll(requested);
    if (state.failed || state.finished) break;
    if (state.want) {
      dist::SendText(0, kTagResult, workers.TakeOutbox(false));
      requested = true;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  workers.Stop();
  workers.RethrowError();
  dist::SendText(0, kTagResult, workers.TakeOutbox(true));
}

// Every rank runs the same command; rank 0 schedules, the others serve until it says
// stop, then all receive the summary (so every rank continues with the same result,
// e.g. into the next row of a sweep). Only rank 0 holds the rows.
McResult RunAsOtherRank(const Scenario& scenario, const gp::FrictionField& field, const McOptions& options,
                        const BatchShape& shape) {
  try {
    ServeAsWorker(scenario, field, options, shape.jobs);
  } catch (const std::exception& e) {
    dist::Abort(std::string("failure: ") + e.what(), 1);
  }
  const std::string all = dist::BroadcastText("");
  McResult result;
  if (all.rfind("complete\n", 0) != 0) {
    result.interrupted = true;
    return result;
  }
  result.summary = results::McSummaryFromJson(nlohmann::ordered_json::parse(all.substr(9)), "<from rank 0>");
  result.timing.ranks = shape.ranks;
  result.timing.jobs = shape.jobs;
  return result;
}

// Rank 0's service of the other ranks: store the records they send, answer with the next
// chunk of pending runs.
class MpiCoordinator {
 public:
  MpiCoordinator(const BatchShape& shape, int chunk_runs_per_thread, Scheduler* scheduler, BatchRows* batch,
                 const std::atomic<bool>* stop)
      : shape_(shape),
        chunk_runs_per_thread_(chunk_runs_per_thread),
        scheduler_(scheduler),
        batch_(batch),
        stop_(stop),
        rank_threads_(static_cast<std::size_t>(shape.ranks), shape.jobs) {}

  void Serve() {
    for (int src = dist::Probe(kTagResult); src >= 0; src = dist::Probe(kTagResult)) {
      const std::string text = dist::ReceiveText(src, kTagResult);
      internal::WorkerMessage m;
      if (!internal::DecodeWorkerMessage(text, &m)) {
        dist::Abort("failure: rank " + std::to_string(src) + " sent a malformed record message", 1);
      }
      rank_threads_[static_cast<std::size_t>(src)] = m.threads;
      remote_solves_ += m.solves;
      Store(src, &m.records);
      if (m.final) {
        ++finished_ranks_;
        continue;
      }
      std::vector<int> work;
      if (!stop_->load()) work = scheduler_->Take(ChunkFor(m.threads));
      dist::SendText(src, kTagWork, internal::EncodeWork(work));
    }
  }
  // Every other rank has sent its last message.
  bool others_finished() const { return finished_ranks_ == shape_.ranks - 1; }
  long long remote_solves() const { return remote_solves_; }

 private:
  void Store(int src, std::vector<RunRow>* records) {
    for (RunRow& row : *records) {
      const int i = row.run_index;
      if (i < shape_.slice.begin || i >= shape_.slice.end || batch_->done[i].load()) {
        dist::Abort("failure: rank " + std::to_string(src) + " sent run " + std::to_string(i) +
                        ", not a pending run of this batch",
                    1);
      }
      batch_->rows[i] = std::move(row);
      batch_->done[i].store(true, std::memory_order_release);
      batch_->completed.fetch_add(1);
    }
  }
  // A chunk for a rank with `threads` threads: guided self-scheduling, a share of what is
  // left (1 / (2 × all threads) per thread), at most chunk_runs_per_thread and at least 1
  // per thread: large chunks early keep rank 0's message rate low, small ones at the end
  // let the ranks finish together (ACC runs cost up to 3× AEB runs). docs/scaling.md.
  std::size_t ChunkFor(int threads) const {
    long long all_threads = 0;
    for (int t : rank_threads_) all_threads += t;
    const long long left = static_cast<long long>(scheduler_->Remaining());
    const long long per_thread = std::clamp((left + 2 * all_threads - 1) / (2 * all_threads), 1LL,
                                            static_cast<long long>(std::max(1, chunk_runs_per_thread_)));
    return static_cast<std::size_t>(per_thread * threads);
  }

  const BatchShape& shape_;
  const int chunk_runs_per_thread_;
  Scheduler* scheduler_;
  BatchRows* batch_;
  const std::atomic<bool>* stop_;
  // Threads of every rank, as they report them (until then assumed equal to rank 0's).
  std::vector<int> rank_threads_;
  long long remote_solves_ = 0;
  int finished_ranks_ = 0;
};

// Progress: a line redrawn on a terminal; under mpirun stderr is a pipe, so rank 0
// prints a line every 10 s for the first minute, then every minute.
class ProgressMeter {
 public:
  ProgressMeter(const McOptions& options, const BatchShape& shape, Clock::time_point start, int resumed)
      : label_(options.progress_label),
        tty_(options.progress && ::isatty(2)),
        log_(options.progress && !tty_ && shape.ranks > 1),
        ranks_(shape.ranks),
        total_(shape.total),
        resumed_(resumed),
        start_(start) {}

  // Draws the line when it is due; `all`: the batch has ended.
  void Tick(const std::atomic<int>& completed, bool all) {
    const double since = std::chrono::duration<double>(Clock::now() - last_).count();
    const double el = SecondsSince(start_);
    if ((tty_ && (all || since > 0.1)) || (log_ && !all && since > (el < 60 ? 10.0 : 60.0) && el > 5)) {
      last_ = Clock::now();
      Draw(completed.load(), all);
    }
  }

 private:
  void Draw(int c, bool last) const {
    const double el = SecondsSince(start_);
    const double rate = el > 0 ? (c - resumed_) / el : 0.0;
    const double eta = rate > 0 ? (total_ - c) / rate : 0.0;
    const std::string where = ranks_ > 1 ? "  (" + std::to_string(ranks_) + " ranks)" : "";
    std::fprintf(
        stderr, tty_ ? "\r%s runs %d/%d  %.1f runs/s  ETA %s%s   " : "%s runs %d/%d  %.1f runs/s  ETA %s%s\n",
        label_.c_str(), c, total_, rate, FormatDuration(eta).c_str(), where.c_str());
    if (tty_ && last) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

  const std::string label_;
  const bool tty_, log_;
  const int ranks_, total_, resumed_;
  const Clock::time_point start_;
  Clock::time_point last_{};
};

void OnSigint(int) {
  InterruptFlag().store(true);
}

// SIGTERM under MPI: the launcher ends the job because a rank died or the job was
// cancelled; it sends SIGKILL ~1 s later. Rank 0 says what happened and where the finished
// runs are (a signal handler may only write(2)), and its main loop writes a last checkpoint
// and exits.
char g_term_message[1024];
std::size_t g_term_length = 0;
volatile std::sig_atomic_t g_terminated = 0;
void OnSigterm(int) {
  if (!g_terminated) {
    const ssize_t n = ::write(2, g_term_message, g_term_length);
    (void)n;
  }
  g_terminated = 1;
  InterruptFlag().store(true);
}

// While a batch runs on rank 0: SIGINT sets InterruptFlag (cleared here), and under MPI
// SIGTERM as well, after writing `term_message`. The previous handlers come back on
// Restore or destruction.
class SignalGuard {
 public:
  SignalGuard(int ranks, const std::string& term_message) : mpi_(ranks > 1) {
    InterruptFlag().store(false);
    previous_int_ = std::signal(SIGINT, OnSigint);
    if (mpi_) {
      g_term_length = std::min(term_message.size(), sizeof g_term_message);
      std::memcpy(g_term_message, term_message.data(), g_term_length);
      g_terminated = 0;
      previous_term_ = std::signal(SIGTERM, OnSigterm);
    }
  }
  ~SignalGuard() { Restore(); }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

  void Restore() {
    if (restored_) return;
    restored_ = true;
    std::signal(SIGINT, previous_int_);
    if (mpi_) std::signal(SIGTERM, previous_term_);
  }
  static bool terminated() { return g_terminated != 0; }

 private:
  const bool mpi_;
  bool restored_ = false;
  void (*previous_int_)(int) = SIG_DFL;
  void (*previous_term_)(int) = SIG_DFL;
};

// What rank 0 says when the MPI launcher ends the job.
std::string TermMessage(int ranks, const std::filesystem::path& partial, bool resumable) {
  return "\nfasp: rank 0 of " + std::to_string(ranks) +
         ": ended by the MPI launcher (a rank died or the job was cancelled: see the launcher's message); " +
         (partial.empty() ? std::string("this batch has no checkpoint (no output folder)")
          : resumable     ? "the finished runs are checkpointed in " + partial.string() +
                            ": rerun the same command with --resume"
                      : "the finished runs of this batch are in " + partial.string()) +
         "\n";
}

// A batch run here (rank 0, or the only process): its pending runs on this process's
// threads and, under MPI, on the other ranks; checkpointed while it runs; its results
// files written at the end.
class RootBatch {
 public:
  RootBatch(const Scenario& scenario, const gp::FrictionField& field, const McOptions& options,
            const std::filesystem::path& out_dir, const BatchShape& shape, Clock::time_point start)
      : scenario_(scenario),
        field_(field),
        options_(options),
        out_dir_(out_dir),
        shape_(shape),
        start_(start),
        batch_(shape.runs),
        checkpoint_(out_dir, scenario, options.seed, shape.runs, shape.slice, options.shard_index,
                    options.shard_count),
        checkpoint_interval_s_(options.checkpoint_interval_s) {}

  McResult Run() {
    Resume();
    Scheduler scheduler(PendingRuns());
    std::vector<std::unique_ptr<Runner>> runners;
    for (int w = 0; w < shape_.jobs; ++w) {
      runners.push_back(std::make_unique<Runner>(Runner{scenario_, field_, options_, {}, {}}));
    }
    std::atomic<bool>& interrupted = InterruptFlag();
    MpiCoordinator coordinator(shape_, options_.chunk_runs_per_thread, &scheduler, &batch_, &interrupted);
    std::exception_ptr error;
    {
      SignalGuard signals(shape_.ranks, TermMessage(shape_.ranks, checkpoint_.path(), options_.resumable));
      ParallelRuns pool(shape_.jobs, &scheduler, &interrupted, [&](int w, int i) {
        runners[static_cast<std::size_t>(w)]->Run(i, &batch_.rows[i]);
        batch_.done[i].store(true, std::memory_order_release);
        batch_.completed.fetch_add(1);
      });
      Drive(&pool, &coordinator);
      pool.Join();
      signals.Restore();
      error = pool.error();
    }
    if (error) Fail(error);
    if (interrupted.load()) return Interrupted();
    return Complete(runners, coordinator.remote_solves());
  }

 private:
  // Under MPI a refusal on rank 0 must end every rank (they wait for work).
  void Refuse(const std::string& message) const {
    if (shape_.ranks > 1) dist::Abort("error: " + message, 2);
    throw std::invalid_argument(message);
  }

  void Resume() {
    if (options_.resume) {
      resumed_ = checkpoint_.Resume(&batch_, [this](const std::string& m) { Refuse(m); });
    }
    checkpoint_.RemoveStaleTemporaries();
    batch_.completed.store(resumed_);
  }

  std::vector<int> PendingRuns() const {
    std::vector<int> pending;
    for (int i = shape_.slice.begin; i < shape_.slice.end; ++i) {
      if (!batch_.done[i].load()) pending.push_back(i);
    }
    return pending;
  }

  // Rank 0's main loop until every run has ended (or the batch was interrupted): the other
  // ranks' messages, progress, checkpoints.
  void Drive(ParallelRuns* pool, MpiCoordinator* coordinator) {
    ProgressMeter progress(options_, shape_, start_, resumed_);
    last_checkpoint_ = Clock::now();
    try {
      while (true) {
        if (SignalGuard::terminated()) {
          try {
            checkpoint_.Write(batch_);
          } catch (...) {
          }
          ::_exit(143);
        }
        if (shape_.ranks > 1) coordinator->Serve();
        const bool all = coordinator->others_finished() && !pool->running();
        progress.Tick(batch_.completed, all);
        if (all) break;
        if (!CheckpointWhenDue(pool)) continue;
        // Polling the other ranks every ~1 ms costs nothing next to runs of tens of ms;
        // alone, the loop only draws progress and checkpoints.
        if (shape_.ranks > 1) {
          std::this_thread::sleep_for(std::chrono::microseconds(1000));
        } else {
          pool->WaitFor(std::chrono::milliseconds(100));
        }
      }
    } catch (const std::exception& e) {
      if (shape_.ranks > 1) dist::Abort(std::string("failure: ") + e.what(), 1);
      throw;
    }
  }

  // Writes the checkpoint once its interval has passed; the interval grows to 20× the time
  // a write takes. False when the write failed: the batch then stops with the reason (e.g.
  // a full disk).
  bool CheckpointWhenDue(ParallelRuns* pool) {
    if (SecondsSince(last_checkpoint_) < checkpoint_interval_s_) return true;
    const auto t0 = Clock::now();
    try {
      checkpoint_.Write(batch_);
    } catch (...) {
      pool->Fail(std::current_exception());
      return false;
    }
    last_checkpoint_ = Clock::now();
    checkpoint_interval_s_ = std::max(options_.checkpoint_interval_s,
                                      20.0 * std::chrono::duration<double>(last_checkpoint_ - t0).count());
    return true;
  }

  // A run or a checkpoint write threw: under MPI every rank ends (after a last checkpoint);
  // alone, the exception goes to the caller.
  [[noreturn]] void Fail(std::exception_ptr error) {
    if (shape_.ranks > 1) {
      try {
        std::rethrow_exception(error);
      } catch (const std::exception& e) {
        try {
          checkpoint_.Write(batch_);
        } catch (...) {
        }
        dist::Abort(std::string("failure: ") + e.what(), 1);
      }
    }
    std::rethrow_exception(error);
  }

  McResult Interrupted() {
    checkpoint_.Write(batch_);
    if (shape_.ranks > 1) dist::BroadcastText("interrupted");
    McResult result;
    result.interrupted = true;
    return result;
  }

  McResult Complete(const std::vector<std::unique_ptr<Runner>>& runners, long long remote_solves) {
    McResult result;
    if (shape_.sharded) {
      for (int i = shape_.slice.begin; i < shape_.slice.end; ++i)
        result.rows.push_back(std::move(batch_.rows[i]));
    } else {
      result.rows = std::move(batch_.rows);
    }
    result.summary = Summarize(scenario_, result.rows, options_.seed);
    if (shape_.ranks > 1) dist::BroadcastText("complete\n" + results::ToJson(result.summary).dump());
    result.timing = Timing(runners, remote_solves);
    if (!out_dir_.empty()) {
      if (shape_.sharded) {
        const std::string records =
            results::RecordsText(BatchInfoOf(scenario_, options_.seed), options_.seed, shape_.runs,
                                 options_.shard_index, options_.shard_count, result.rows);
        WriteBatchFolder(out_dir_, result, &records);
      } else {
        WriteBatchFolder(out_dir_, result);
      }
      checkpoint_.Remove();
      if (!shape_.sharded && options_.on_batch_written) options_.on_batch_written(out_dir_);
    }
    if (options_.reuse != nullptr && options_.proposal == nullptr && shape_.ranks == 1 && !shape_.sharded) {
      options_.reuse->Store(scenario_, options_.seed, result.rows);
    }
    return result;
  }

  results::McTiming Timing(const std::vector<std::unique_ptr<Runner>>& runners,
                           long long remote_solves) const {
    const double wall = SecondsSince(start_);
    std::vector<double> all_times;
    for (auto& r : runners) all_times.insert(all_times.end(), r->solve_times.begin(), r->solve_times.end());
    results::McTiming t;
    t.wall_time_s = wall;
    t.runs_per_s = wall > 0 ? (shape_.total - resumed_) / wall : 0.0;
    t.runs_resumed = resumed_;
    // Under MPI the solve-time quantiles are rank 0's threads' (a sample of the batch); the
    // count is all ranks'.
    t.solves = static_cast<std::int64_t>(all_times.size()) + remote_solves;
    auto ms = [](double v) { return std::isfinite(v) ? std::optional<double>(v * 1e3) : std::nullopt; };
    t.solve_time_ms_median = ms(results::Quantile(all_times, 0.5));
    t.solve_time_ms_p95 = ms(results::Quantile(all_times, 0.95));
    t.solve_time_ms_max = ms(results::Quantile(all_times, 1.0));
    t.jobs = shape_.jobs;
    t.cores = shape_.cores;
    t.ranks = shape_.ranks;
    return t;
  }

  const Scenario& scenario_;
  const gp::FrictionField& field_;
  const McOptions& options_;
  const std::filesystem::path& out_dir_;
  const BatchShape& shape_;
  const Clock::time_point start_;
  BatchRows batch_;
  CheckpointFile checkpoint_;
  int resumed_ = 0;
  Clock::time_point last_checkpoint_;
  double checkpoint_interval_s_;
};

}  // namespace

McResult RunMonteCarlo(const Scenario& scenario, const McOptions& options,
                       const std::filesystem::path& out_dir) {
  const auto start = Clock::now();
  ValidateMcOptions(options);
  const BatchShape shape = ShapeOf(options);
  const gp::FrictionField field(scenario.friction);
  if (std::optional<McResult> done = TakeFinishedBatch(scenario, options, out_dir, shape, start)) {
    return std::move(*done);
  }
  if (!dist::IsRoot()) return RunAsOtherRank(scenario, field, options, shape);
  if (std::optional<McResult> reused = TakeReusedBatch(scenario, options, out_dir, shape, start)) {
    return std::move(*reused);
  }
  return RootBatch(scenario, field, options, out_dir, shape, start).Run();
}

std::string RunCache::Key(const Scenario& scenario, std::uint64_t seed) {
  std::string key = "seed=" + std::to_string(seed);
  for (const auto& [name, value] : EffectiveParameters(scenario)) {
    if (name == "scenario.name" || name == "scenario.description" || name.rfind("monte_carlo.", 0) == 0)
      continue;
    key += '\n' + name + '=' + value;
  }
  return key;
}

const std::vector<RunRow>* RunCache::Find(const Scenario& scenario, std::uint64_t seed, int runs) const {
  const std::string key = Key(scenario, seed);
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = batches_.find(key);
  if (it == batches_.end() || static_cast<int>(it->second->size()) < runs) return nullptr;
  ++hits_;
  return it->second.get();
}

void RunCache::Store(const Scenario& scenario, std::uint64_t seed, const std::vector<RunRow>& rows) {
  std::string key = Key(scenario, seed);
  std::lock_guard<std::mutex> lock(mutex_);
  auto& slot = batches_[std::move(key)];
  if (!slot || slot->size() < rows.size()) slot = std::make_unique<std::vector<RunRow>>(rows);
}

int RunCache::hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}

bool RunSweep(const ScenarioSet& set, const McOptions& options, const std::filesystem::path& out_dir,
              const std::string& table_name, results::SweepTable* table_out,
              results::SweepTiming* timing_out) {
  // Only rank 0 writes; every rank runs every batch (each is a collective step).
  const bool writes = dist::IsRoot() && !out_dir.empty();
  const bool sharded = options.shard_count > 1;
  results::SweepTable table;
  table.name = table_name;
  table.title = set.base.name;
  table.scenario_file = "scenario.toml";
  for (const auto& a : set.axes) table.sweep_keys.push_back(a.key);
  results::SweepTiming timing;
  timing.name = table_name;
  results::ShardManifest manifest;
  manifest.index = options.shard_index;
  manifest.count = options.shard_count;
  manifest.seed = options.seed;
  manifest.runs = options.runs;
  manifest.sweep = true;
  if (writes) results::WriteFileAtomic(out_dir / "scenario.toml", set.base.source_text);
  int index = 0;
  for (const Scenario& s : set.combinations) {
    ++index;
    std::string slug = set.axes.empty() ? "default" : Slug(s.label);
    std::filesystem::path dir = out_dir / slug;
    if (writes) std::filesystem::create_directories(dir);
    McOptions o = options;
    o.progress_label = "[" + std::to_string(index) + "/" + std::to_string(set.combinations.size()) + "] " +
                       (s.label.empty() ? s.name : s.label);
    McResult r = RunMonteCarlo(s, o, writes ? dir : std::filesystem::path());
    if (r.interrupted) return false;
    results::SweepRow row;
    row.label = s.label.empty() ? s.name : s.label;
    row.dir = slug;
    for (const auto& [k, v] : s.overrides) {
      nlohmann::ordered_json value = nlohmann::ordered_json::parse(v, nullptr, false);
      if (value.is_discarded()) value = v;
      row.values[k] = std::move(value);
    }
    if (sharded) {
      manifest.batches.push_back({slug, BatchInfoOf(s, options.seed)});
      results::SweepRow skeleton = row;
      manifest.table.rows.push_back(std::move(skeleton));
    }
    row.summary = std::move(r.summary);
    timing.rows.push_back({row.label, row.dir, r.timing});
    table.rows.push_back(std::move(row));
  }
  if (writes && sharded) {
    manifest.table.name = table.name;
    manifest.table.title = table.title;
    manifest.table.scenario_file = table.scenario_file;
    manifest.table.sweep_keys = table.sweep_keys;
    results::WriteFileAtomic(out_dir / "shard.json", results::ToJson(manifest).dump(2) + "\n");
  } else if (writes) {
    results::WriteSweepTableFiles(out_dir, table, timing);
  }
  if (table_out) *table_out = std::move(table);
  if (timing_out) *timing_out = std::move(timing);
  return true;
}

void WriteShardManifest(const Scenario& scenario, const McOptions& options,
                        const std::filesystem::path& out_dir) {
  if (!dist::IsRoot() || options.shard_count <= 1) return;
  results::ShardManifest m;
  m.index = options.shard_index;
  m.count = options.shard_count;
  m.seed = options.seed;
  m.runs = options.runs;
  m.sweep = false;
  m.batches.push_back({"", BatchInfoOf(scenario, options.seed)});
  results::WriteFileAtomic(out_dir / "shard.json", results::ToJson(m).dump(2) + "\n");
}

}  // namespace fasp::sim
