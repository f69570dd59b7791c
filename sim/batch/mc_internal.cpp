// The scheduler, the thread pool, the batch rows and the checkpoint file of mc_internal.h.
#include "sim/batch/mc_internal.h"

#include <fstream>
#include <stdexcept>

#include "results/atomic_file.h"
#include "results/error.h"
#include "results/statistics.h"
#include "sim/batch/monte_carlo.h"
#include "sim/run/seeding.h"

namespace fasp::sim::internal {

std::vector<int> Scheduler::Take(std::size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<int> out;
  while (out.size() < n && next_ < pending_.size()) out.push_back(pending_[next_++]);
  return out;
}

std::size_t Scheduler::Remaining() {
  std::lock_guard<std::mutex> lock(mutex_);
  return pending_.size() - next_;
}

ParallelRuns::ParallelRuns(int threads, Scheduler* scheduler, std::atomic<bool>* stop, RunFn run)
    : scheduler_(scheduler), stop_(stop), run_(std::move(run)), running_(threads) {
  for (int w = 0; w < threads; ++w) threads_.emplace_back([this, w]() { Serve(w); });
}

ParallelRuns::~ParallelRuns() {
  bool joinable = false;
  for (const std::thread& t : threads_) joinable = joinable || t.joinable();
  if (!joinable) return;
  stop_->store(true);
  Join();
}

void ParallelRuns::Serve(int thread) {
  try {
    while (!stop_->load()) {
      const std::vector<int> one = scheduler_->Take(1);
      if (one.empty()) break;
      run_(thread, one[0]);
    }
  } catch (...) {
    Fail(std::current_exception());
  }
  // The last thread to end wakes the caller's WaitFor, which otherwise sleeps its whole
  // timeout (a batch would end that much late on average, every core idle).
  if (running_.fetch_sub(1) == 1) {
    std::lock_guard<std::mutex> lock(finish_mutex_);
    finished_.notify_all();
  }
}

void ParallelRuns::WaitFor(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(finish_mutex_);
  finished_.wait_for(lock, timeout, [&] { return running_.load() == 0; });
}

void ParallelRuns::Join() {
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

void ParallelRuns::Fail(std::exception_ptr error) {
  std::lock_guard<std::mutex> lock(error_mutex_);
  if (!error_) error_ = std::move(error);
  stop_->store(true);
}

std::exception_ptr ParallelRuns::error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return error_;
}

BatchRows::BatchRows(int runs) : rows(static_cast<std::size_t>(runs)), done(new std::atomic<bool>[runs]) {
  for (int i = 0; i < runs; ++i) done[i].store(false);
}

namespace {

// First line of runs.partial.csv: which batch the rows belong to.
std::string CheckpointHeader(const Scenario& s, std::uint64_t seed, int runs, int shard_index,
                             int shard_count) {
  return "checkpoint v4,scenario_hash=" + ScenarioHash(s) + ",seed=" + std::to_string(seed) +
         ",runs=" + std::to_string(runs) +
         (shard_count > 1 ? ",shard=" + std::to_string(shard_index) + "/" + std::to_string(shard_count)
                          : std::string());
}

}  // namespace

CheckpointFile::CheckpointFile(const std::filesystem::path& out_dir, const Scenario& scenario,
                               std::uint64_t seed, int runs, const results::ShardSlice& slice,
                               int shard_index, int shard_count)
    : path_(out_dir.empty() ? "" : out_dir / "runs.partial.csv"),
      header_(CheckpointHeader(scenario, seed, runs, shard_index, shard_count)),
      slice_(slice),
      seed_(seed) {}

int CheckpointFile::Resume(BatchRows* batch, const std::function<void(const std::string&)>& refuse) const {
  if (path_.empty() || !std::filesystem::exists(path_)) return 0;
  std::ifstream in(path_);
  std::string line;
  std::getline(in, line);
  if (line != header_) {
    refuse(path_.string() +
           ":1: checkpoint belongs to another batch (scenario, seed, run count or shard "
           "differ): '" +
           line.substr(0, 200) + "', this batch is '" + header_ + "'; remove it or rerun without --resume");
  }
  int line_no = 1, resumed = 0;
  while (std::getline(in, line)) {
    ++line_no;
    auto row = results::ParseCheckpointLine(line);
    if (!row || row->run_index < slice_.begin || row->run_index >= slice_.end ||
        row->seed != MixSeed(seed_, row->run_index) || batch->done[row->run_index].load()) {
      refuse(path_.string() + ":" + std::to_string(line_no) +
             ": not a checkpoint row of this batch (format, run index or seed)");
    }
    batch->rows[row->run_index] = *row;
    batch->done[row->run_index].store(true);
    ++resumed;
  }
  return resumed;
}

void CheckpointFile::RemoveStaleTemporaries() const {
  if (!path_.empty()) results::RemoveStaleTemporaries(path_);
}

void CheckpointFile::Write(const BatchRows& batch) {
  if (path_.empty()) return;
  std::string text = header_ + "\n";
  int n = 0;
  for (int i = slice_.begin; i < slice_.end; ++i) {
    if (batch.done[i].load(std::memory_order_acquire)) {
      ++n;
      if (batch.rows[i].status == RunStatus::kOk) text += results::CheckpointLine(batch.rows[i]) + "\n";
    }
  }
  if (n == written_) return;
  results::WriteFileAtomic(path_, text);
  written_ = n;
}

void CheckpointFile::Remove() const {
  std::error_code ec;
  std::filesystem::remove(path_, ec);
}

std::optional<results::McSummary> FinishedBatch(const Scenario& scenario, std::uint64_t seed, int runs,
                                                const std::filesystem::path& out_dir) {
  const std::filesystem::path summary_file = out_dir / "summary.json", runs_file = out_dir / "runs.csv";
  if (!std::filesystem::exists(summary_file) || !std::filesystem::exists(runs_file)) return std::nullopt;
  // A file that does not read back is bad input to --resume (exit 2), not a failure.
  auto unreadable = [](const std::exception& e) {
    throw std::invalid_argument(std::string(e.what()) +
                                " (under --resume: remove the folder's files, or rerun without --resume)");
  };
  results::McSummary done;
  try {
    done = results::ReadMcSummary(summary_file);
  } catch (const results::FileError& e) {
    unreadable(e);
  }
  const results::McSummary want = results::Summarize(BatchInfoOf(scenario, seed), {});
  auto differs = [&](const std::string& what) {
    throw std::invalid_argument(summary_file.string() + ": a finished batch of another " + what +
                                " is in this folder; remove it, or rerun without --resume");
  };
  if (done.scenario_hash != want.scenario_hash || done.name != want.name || done.label != want.label)
    differs("scenario");
  if (done.seed != want.seed) differs("seed (" + std::to_string(done.seed) + ")");
  if (done.runs + done.runs_failed != runs)
    differs("run count (" + std::to_string(done.runs + done.runs_failed) + ")");
  if (done.mode != want.mode || done.controller != want.controller || done.solver != want.solver ||
      done.risk != want.risk || done.braking_model != want.braking_model ||
      done.parameters != want.parameters)
    differs("parameter set (an override such as --braking-model or --solver differs)");
  try {
    if (static_cast<int>(results::ReadRunsCsv(runs_file).size()) != runs) differs("run count (runs.csv)");
  } catch (const results::FileError& e) {
    unreadable(e);
  }
  return done;
}

}  // namespace fasp::sim::internal
