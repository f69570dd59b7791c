// Parts of the Monte Carlo batch (sim/batch/monte_carlo.cpp) that stand on their own: the
// scheduler of pending run indices, a pool of threads that runs indices taken from it with
// one call per index, the rows of a batch as its runs finish, and the checkpoint file
// (runs.partial.csv) with its --resume refusals. ParallelRuns over a Scheduler serves any
// list of run indices with one callback per run (a batch, or an estimator's chosen runs).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "results/mc_summary.h"
#include "results/run_record.h"
#include "results/shard.h"
#include "sim/scenario/scenario.h"

namespace fasp::sim::internal {

/// The pending run indices of a batch, handed out in order: one at a time to rank 0's
/// threads, in chunks to the other ranks. Thread-safe.
class Scheduler {
 public:
  explicit Scheduler(std::vector<int> pending) : pending_(std::move(pending)) {}
  /// The next `n` indices (fewer at the end, none once all are taken).
  std::vector<int> Take(std::size_t n);
  /// How many indices are not taken yet.
  std::size_t Remaining();

 private:
  std::mutex mutex_;
  std::vector<int> pending_;
  std::size_t next_ = 0;
};

/// `threads` threads that take indices one at a time from a Scheduler and call
/// run(thread, index) for each, until the scheduler is empty or `stop` is set. The first
/// exception a call throws is kept (error()) and sets `stop`, so the other threads end after
/// their current call. The last thread to end wakes WaitFor. Join before the state `run`
/// writes is read; the destructor of a pool not joined sets `stop` and joins.
class ParallelRuns {
 public:
  using RunFn = std::function<void(int thread, int index)>;
  ParallelRuns(int threads, Scheduler* scheduler, std::atomic<bool>* stop, RunFn run);
  ~ParallelRuns();
  ParallelRuns(const ParallelRuns&) = delete;
  ParallelRuns& operator=(const ParallelRuns&) = delete;

  /// Some thread has not ended yet.
  bool running() const { return running_.load() != 0; }
  /// Returns once every thread has ended or after `timeout`, whichever comes first.
  void WaitFor(std::chrono::milliseconds timeout);
  void Join();
  /// Keeps `error` unless an earlier one is kept, and sets `stop` (a fault of the caller's,
  /// e.g. a checkpoint that cannot be written, ends the pool like a fault of a run).
  void Fail(std::exception_ptr error);
  std::exception_ptr error() const;

 private:
  void Serve(int thread);

  Scheduler* scheduler_;
  std::atomic<bool>* stop_;
  RunFn run_;
  std::atomic<int> running_;
  std::mutex finish_mutex_;
  std::condition_variable finished_;
  mutable std::mutex error_mutex_;
  std::exception_ptr error_;
  std::vector<std::thread> threads_;
};

/// The rows of a batch of `runs` runs as they finish: rows[i] is run i's once done[i] is set
/// (release store, acquire load), written by rank 0's threads and its service of the other
/// ranks, read by the checkpoint and, once every writer has ended, by the result.
struct BatchRows {
  explicit BatchRows(int runs);
  std::vector<results::RunRecord> rows;
  std::unique_ptr<std::atomic<bool>[]> done;
  /// Finished runs, those taken from the checkpoint included.
  std::atomic<int> completed{0};
};

/// runs.partial.csv of a batch folder: a header naming the batch, then a full-precision line
/// for each finished run that did not fail (a failed run is not checkpointed, so --resume
/// runs it again, deterministically to the same failure). Written atomically, only when
/// more runs have finished since the last write.
class CheckpointFile {
 public:
  /// `out_dir` empty: no checkpoint (every call is then a no-op). The header names the
  /// scenario (hash), the seed, the run count and the shard.
  CheckpointFile(const std::filesystem::path& out_dir, const Scenario& scenario, std::uint64_t seed, int runs,
                 const results::ShardSlice& slice, int shard_index, int shard_count);

  const std::filesystem::path& path() const { return path_; }
  /// --resume: takes the rows of an existing checkpoint into *batch (done, not counted in
  /// completed) and returns how many. A checkpoint of another batch or a row that is not one
  /// of this batch's pending runs is refused: refuse(message), which must not return.
  int Resume(BatchRows* batch, const std::function<void(const std::string&)>& refuse) const;
  /// Removes temporary files of a writer that was killed mid-write (the checkpoint itself
  /// is always whole: it only ever appears by rename).
  void RemoveStaleTemporaries() const;
  /// Writes the finished runs of the slice, unless their count is the last write's.
  void Write(const BatchRows& batch);
  /// Removes the checkpoint (the batch's results files are written).
  void Remove() const;

 private:
  std::filesystem::path path_;
  std::string header_;
  results::ShardSlice slice_;
  std::uint64_t seed_;
  int written_ = -1;
};

/// --resume and a batch that already finished (its folder has summary.json and runs.csv and
/// no checkpoint): the batch's identity in summary.json — scenario hash, label, seed, risk,
/// braking model, solver, every effective parameter, the run count — must be this batch's.
/// Returns the finished summary, nullopt when the folder holds no finished batch; throws
/// std::invalid_argument when it holds another batch's.
std::optional<results::McSummary> FinishedBatch(const Scenario& scenario, std::uint64_t seed, int runs,
                                                const std::filesystem::path& out_dir);

}  // namespace fasp::sim::internal
