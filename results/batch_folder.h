// The files of a batch folder and of a sweep's table, written in one place for a batch that
// ran, a batch taken from an earlier one, a shard and a merge of shards: runs.csv,
// summary.json, timing.json (or records.csv for a shard); table.csv, table.json,
// table_timing.json. Each file atomically (WriteFileAtomic).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "results/mc_summary.h"
#include "results/mc_timing.h"
#include "results/run_record.h"
#include "results/sweep_table.h"

namespace fasp::results {

/// DIR/runs.csv, DIR/summary.json and DIR/timing.json.
void WriteBatchFolder(const std::filesystem::path& dir, const std::vector<RunRecord>& rows,
                      const McSummary& summary, const McTiming& timing);
/// A shard's DIR/records.csv (the records text) and DIR/timing.json.
void WriteShardBatchFolder(const std::filesystem::path& dir, const std::string& records,
                           const McTiming& timing);
/// DIR/table.csv, DIR/table.json and DIR/table_timing.json.
void WriteSweepTableFiles(const std::filesystem::path& dir, const SweepTable& table,
                          const SweepTiming& timing);

}  // namespace fasp::results
