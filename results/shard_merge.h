// Merging the shard folders of `fasp mc --shard i/n` (results/shard.h) into exactly the files
// one `fasp mc` would have written: per batch runs.csv, summary.json and timing.json; for a
// sweep also table.csv, table.json, table_timing.json and scenario.toml. Everything is read
// and checked before anything is written, so a refused merge leaves no output behind.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "results/mc_summary.h"
#include "results/mc_timing.h"
#include "results/run_record.h"
#include "results/shard.h"
#include "results/sweep_table.h"

namespace fasp::results {

/// One batch of the merged job: every run in run order, its summary and the shards' timing
/// combined (the longest wall time; the solve-time maximum, the only quantile that merges).
struct MergedBatch {
  std::vector<RunRecord> rows;
  McSummary summary;
  McTiming timing;
};

struct MergedShards {
  /// The first shard's manifest (the job's: every shard agrees on all but the index).
  ShardManifest manifest;
  /// In the order of manifest.batches.
  std::vector<MergedBatch> batches;
  /// A sweep: its table with every row's summary, its timing and the first shard's
  /// scenario.toml; unused for a single batch.
  SweepTable table;
  SweepTiming table_timing;
  std::filesystem::path scenario_file;
};

/// The seed run `run_index` of a batch with base seed `seed` must carry (sim::MixSeed).
using RunSeedFn = std::uint64_t (*)(std::uint64_t seed, std::uint64_t run_index);

/// Reads the shard folders `dirs` (all n of them, any order) and checks that they belong
/// together: the same scenario hashes, seed, run count and shard count, indices 0..n-1 once
/// each, every slice complete with the run indices and seeds it must have. Throws FileError
/// naming the folder or file for a missing, duplicated, foreign or unfinished shard.
MergedShards MergeShards(const std::vector<std::filesystem::path>& dirs, RunSeedFn run_seed);

/// Writes the merged job into `out` (created if its parent exists; RequireOutputDir).
void WriteMergedShards(const MergedShards& merged, const std::filesystem::path& out);

}  // namespace fasp::results
