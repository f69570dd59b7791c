// Shards: `fasp mc --shard i/n` runs the i-th of n deterministic slices of
// every batch into its own folder, for schedulers without MPI (Slurm arrays, CI matrices,
// Kubernetes jobs); `fasp merge` checks that a set of shard folders belong together and
// writes exactly the files one run would have written. A shard folder holds shard.json
// (this manifest), scenario.toml for a sweep, and per batch records.csv (every field of
// every run of the slice at full precision) and timing.json.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "results/mc_summary.h"
#include "results/run_record.h"
#include "results/sweep_table.h"

namespace fasp::results {

/// Run indices [begin, end) of shard `index` of `count` over `runs` runs: contiguous
/// blocks, sizes differing by at most one.
struct ShardSlice {
  int begin = 0, end = 0;
};
ShardSlice SliceOf(int runs, int index, int count);

struct ShardBatch {
  /// Folder relative to the shard folder ("" for a single batch, the row's slug in a sweep).
  std::string dir;
  BatchInfo batch;
  bool operator==(const ShardBatch&) const = default;
};

struct ShardManifest {
  int index = 0, count = 1;
  std::uint64_t seed = 0;
  int runs = 0;
  /// A sweep: the table without summaries (name, title, keys, rows' labels, dirs, values).
  bool sweep = false;
  SweepTable table;
  std::vector<ShardBatch> batches;
  bool operator==(const ShardManifest&) const = default;
};

nlohmann::ordered_json ToJson(const ShardManifest& manifest);
ShardManifest ShardManifestFromJson(const nlohmann::ordered_json& j, const std::filesystem::path& file);
ShardManifest ReadShardManifest(const std::filesystem::path& file);

/// records.csv: a header naming the batch and slice, then one RecordLine per run.
std::string RecordsText(const BatchInfo& batch, std::uint64_t seed, int runs, int index, int count,
                        const std::vector<RunRecord>& records);
/// Reads records.csv; the header must name this batch and slice. Throws FileError
/// "<file>:<line>: ..." otherwise.
std::vector<RunRecord> ReadRecords(const std::filesystem::path& file, const BatchInfo& batch,
                                   std::uint64_t seed, int runs, int index, int count);

}  // namespace fasp::results
