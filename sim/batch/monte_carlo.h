// The Monte Carlo engine (§IX, §X): N independent closed-loop runs over worker threads,
// run k seeded with MixSeed(seed, k), results gathered in run order so the output is
// byte-identical for any job count; sweeps run each combination into its own folder and
// add table.csv / table.json (results) and table_timing.json. Outputs are written
// atomically through the results module. While a batch runs, the
// finished runs are checkpointed atomically (runs.partial.csv, at most ~1 s of work
// behind, so SIGKILL, an OOM kill or a power loss lose little); --resume continues from
// it and gives byte-identical outputs. A run that throws is recorded as failed (status
// column, summary counts) and the batch goes on.
//
// Under MPI (dist/mpi_context.h) every rank calls the same functions: rank 0
// schedules the pending runs dynamically — one at a time to its own threads, in guided
// chunks (a share of what is left, at most chunk_runs_per_thread runs per thread) to the
// other ranks, which ask for the next chunk before they run out and send the records of
// finished runs with each request — checkpoints, draws progress, and at the end broadcasts
// the summary so all ranks continue alike (the rows stay on rank 0, the only rank that
// writes). Records travel as results::RecordLine text (full precision), so the outputs are
// byte-identical to one process with --jobs 1 for any rank and job count.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "results/mc_summary.h"
#include "results/mc_timing.h"
#include "results/run_record.h"
#include "results/sweep_table.h"
#include "sim/run/run_log.h"
#include "sim/scenario/scenario.h"

namespace fasp::sim {

class RunCache;
struct InnovationProposal;

struct McOptions {
  int runs = 1000;
  std::uint64_t seed = 1;
  /// Worker threads per process; <= 0 means all cores (under MPI: the node's cores divided
  /// by the ranks on the node).
  int jobs = 0;
  /// Progress line on stderr (only when it is a terminal).
  bool progress = true;
  /// Continue from DIR/runs.partial.csv.
  bool resume = false;
  /// With resume, in one process: batch folders (as passed to RunMonteCarlo) that finished in
  /// the run being resumed (fasp calibrate records them as they finish). Their files are
  /// taken as they are, after checking that summary.json is this very batch's; the result
  /// then has the summary and no rows. Folders not listed run again. nullptr: none.
  const std::set<std::string>* finished_batches = nullptr;
  /// Called on rank 0 once a batch's results files are written (not for shards), with its
  /// folder.
  std::function<void(const std::filesystem::path& out_dir)> on_batch_written;
  /// Label printed in the progress line.
  std::string progress_label;
  /// Shortest time between two checkpoints [s] (the interval grows to 20× the time one
  /// checkpoint write takes, so checkpointing costs at most ~5 % of a worker).
  double checkpoint_interval_s = 1.0;
  /// Shards: run only slice shard_index of shard_count (results::SliceOf);
  /// the folder then holds records.csv (every field, full precision) and timing.json, and
  /// `fasp merge` writes the results files. 1 = no sharding.
  int shard_index = 0;
  int shard_count = 1;
  /// Under MPI, the most runs per worker thread in one chunk sent to a rank (guided: the
  /// chunk is ceil(left / (2 × all threads)) runs per thread, clamped to [1, this], times
  /// the rank's threads; docs/scaling.md).
  int chunk_runs_per_thread = 8;
  /// The command can continue this batch with --resume (fasp mc): said in the message of a
  /// job ended by the MPI launcher.
  bool resumable = false;
  /// Finished batches to reuse (see RunCache), or nullptr. Used only in one process without
  /// shards (under MPI every rank takes part in every batch) and without --resume.
  RunCache* reuse = nullptr;
  /// Importance sampling (sim/studies/rare_event.h): every run draws its truth's innovations from
  /// this proposal; nullptr: the nominal draw. A batch with a proposal is never reused.
  const InnovationProposal* proposal = nullptr;
  /// With reuse: an earlier batch of more runs is taken whole (all of its runs), not only
  /// its first `runs` (fasp paper's readings table shows Table IV's own baseline row at
  /// Table IV's count, so that the report gives one number for one batch).
  bool reuse_whole_batch = false;
  /// Fault injection for tests: called in the worker before run k (an exception thrown
  /// here is handled like one thrown by the run itself).
  std::function<void(int run_index)> before_run;
};

// The types of what a batch produces are the results module's (one schema).
using results::RunStatus;
using results::ToString;
using RunRow = results::RunRecord;
using results::RunsCsv;
using results::RunsCsvLine;

struct McResult {
  /// Every run in run order (a shard: its slice). Under MPI only on rank 0; the other ranks
  /// get the summary.
  std::vector<RunRow> rows;
  results::McSummary summary;
  results::McTiming timing;
  bool interrupted = false;
};

/// Finished batches of one process, for later batches of the same scenario and seed
/// (`fasp paper` meets Table IV's baseline row again as a row of the RSS readings, and
/// Table II's rows again as the sensitivity's points at the chosen values).
/// Two scenarios are the same batch when their effective parameters (EffectiveParameters:
/// every key of the schema, numbers as exact round-trip text) agree apart from the
/// scenario's name and description and the monte_carlo keys. Run k depends only on the
/// scenario, the seed and k (the Monte Carlo rule), so a batch of N runs is the first N rows
/// of any earlier batch of at least N runs, byte for byte. Thread-safe.
class RunCache {
 public:
  /// The rows of an earlier batch of `scenario` with `seed` and at least `runs` runs, or
  /// nullptr. The pointer stays valid until the cache is destroyed.
  const std::vector<RunRow>* Find(const Scenario& scenario, std::uint64_t seed, int runs) const;
  /// Keeps a finished batch's rows (run order, indices 0..n−1).
  void Store(const Scenario& scenario, std::uint64_t seed, const std::vector<RunRow>& rows);
  /// How many batches Find has answered.
  int hits() const;

 private:
  static std::string Key(const Scenario& scenario, std::uint64_t seed);
  mutable std::mutex mutex_;
  std::map<std::string, std::unique_ptr<std::vector<RunRow>>> batches_;
  mutable int hits_ = 0;
};

/// Runs the batch; when out_dir is non-empty writes runs.csv, summary.json (results) and
/// timing.json. With options.reuse: a batch found there is not run again (its timing.json
/// says runs_reused), and a batch run here is stored.
McResult RunMonteCarlo(const Scenario& scenario, const McOptions& options,
                       const std::filesystem::path& out_dir);

/// What the batch of `scenario` with base seed `seed` is, for its summary.
results::BatchInfo BatchInfoOf(const Scenario& scenario, std::uint64_t seed);

/// The summary (results only, no timings) of a set of rows.
results::McSummary Summarize(const Scenario& scenario, const std::vector<RunRow>& rows, std::uint64_t seed);

/// Runs every combination of `set` into out_dir/<slug>/ and writes table.csv, table.json
/// (results only) and table_timing.json. Returns false when interrupted.
bool RunSweep(const ScenarioSet& set, const McOptions& options, const std::filesystem::path& out_dir,
              const std::string& table_name, results::SweepTable* table_out = nullptr,
              results::SweepTiming* timing_out = nullptr);

/// With options.shard_count > 1, writes out_dir/shard.json for a single batch (rank 0).
void WriteShardManifest(const Scenario& scenario, const McOptions& options,
                        const std::filesystem::path& out_dir);

/// Set by the SIGINT handler installed during a batch.
std::atomic<bool>& InterruptFlag();

}  // namespace fasp::sim
