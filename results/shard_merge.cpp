// Merging shard folders (see shard_merge.h).
#include "results/shard_merge.h"

#include <algorithm>
#include <map>
#include <string>

#include "results/atomic_file.h"
#include "results/batch_folder.h"
#include "results/error.h"

namespace fasp::results {
namespace {

namespace fs = std::filesystem;

struct Shard {
  fs::path dir;
  ShardManifest manifest;
};

std::string SliceName(int index, int count) {
  return std::to_string(index) + "/" + std::to_string(count);
}

// What makes two shards parts of the same job (everything but the index); "" when they are.
std::string Foreign(const ShardManifest& a, const ShardManifest& b) {
  if (a.count != b.count) return "shard count " + std::to_string(b.count) + " vs " + std::to_string(a.count);
  if (a.seed != b.seed) return "seed " + std::to_string(b.seed) + " vs " + std::to_string(a.seed);
  if (a.runs != b.runs) return "runs " + std::to_string(b.runs) + " vs " + std::to_string(a.runs);
  if (a.sweep != b.sweep) return "a sweep and a single batch";
  if (a.batches.size() != b.batches.size()) return "a different number of batches";
  for (std::size_t k = 0; k < a.batches.size(); ++k) {
    if (a.batches[k].dir != b.batches[k].dir)
      return "batch folder '" + b.batches[k].dir + "' vs '" + a.batches[k].dir + "'";
    if (a.batches[k].batch.scenario_hash != b.batches[k].batch.scenario_hash) {
      return "scenario hash " + b.batches[k].batch.scenario_hash + " vs " + a.batches[k].batch.scenario_hash +
             (a.batches[k].dir.empty() ? "" : " (row " + a.batches[k].dir + ")");
    }
    if (!(a.batches[k].batch == b.batches[k].batch)) {
      return "the parameters of batch '" + a.batches[k].dir + "' (solver, braking model or overrides)";
    }
  }
  if (!(a.table == b.table)) return "the sweep table (name, labels or values)";
  return "";
}

McTiming MergedTiming(const std::vector<McTiming>& parts) {
  McTiming t;
  double computed = 0.0;
  for (const McTiming& p : parts) {
    t.wall_time_s = std::max(t.wall_time_s, p.wall_time_s);
    computed += p.runs_per_s * p.wall_time_s;
    t.runs_resumed += p.runs_resumed;
    t.solves += p.solves;
    if (p.solve_time_ms_max)
      t.solve_time_ms_max = std::max(t.solve_time_ms_max.value_or(0.0), *p.solve_time_ms_max);
    t.jobs = std::max(t.jobs, p.jobs);
    t.cores = std::max(t.cores, p.cores);
    t.ranks = std::max(t.ranks, p.ranks);
  }
  // Shards ran side by side: the wall time is the longest one's; quantiles of the solve
  // times cannot be merged from per-shard quantiles (only the maximum can).
  t.runs_per_s = t.wall_time_s > 0 ? computed / t.wall_time_s : 0.0;
  return t;
}

}  // namespace

MergedShards MergeShards(const std::vector<fs::path>& dirs, RunSeedFn run_seed) {
  std::vector<Shard> shards;
  for (const fs::path& d : dirs) shards.push_back({d, ReadShardManifest(d / "shard.json")});
  const ShardManifest& first = shards.front().manifest;
  std::map<int, const Shard*> by_index;
  for (const Shard& s : shards) {
    const std::string why = Foreign(first, s.manifest);
    if (!why.empty()) {
      throw FileError(s.dir.string() + ": foreign shard: " + why + " (from " + shards.front().dir.string() +
                      ")");
    }
    const auto [it, fresh] = by_index.emplace(s.manifest.index, &s);
    if (!fresh) {
      throw FileError("shard " + SliceName(s.manifest.index, first.count) +
                      " given twice: " + it->second->dir.string() + " and " + s.dir.string());
    }
  }
  std::string missing;
  for (int i = 0; i < first.count; ++i) {
    if (!by_index.count(i)) missing += (missing.empty() ? "" : ", ") + SliceName(i, first.count);
  }
  if (!missing.empty())
    throw FileError("missing shard(s) " + missing + " of the " + std::to_string(first.count));

  MergedShards merged;
  merged.manifest = first;
  for (std::size_t k = 0; k < first.batches.size(); ++k) {
    const ShardBatch& b = first.batches[k];
    MergedBatch m;
    std::vector<McTiming> timings;
    for (const auto& [i, shard] : by_index) {
      const fs::path dir = shard->dir / b.dir;
      const fs::path file = dir / "records.csv";
      std::vector<RunRecord> part = ReadRecords(file, b.batch, first.seed, first.runs, i, first.count);
      const ShardSlice slice = SliceOf(first.runs, i, first.count);
      if (static_cast<int>(part.size()) != slice.end - slice.begin) {
        throw FileError(file.string() + ": " + std::to_string(part.size()) + " records, shard " +
                        SliceName(i, first.count) + " has " + std::to_string(slice.end - slice.begin) +
                        " runs (an unfinished shard?)");
      }
      for (std::size_t r = 0; r < part.size(); ++r) {
        const int want = slice.begin + static_cast<int>(r);
        if (part[r].run_index != want ||
            part[r].seed != run_seed(first.seed, static_cast<std::uint64_t>(want))) {
          throw FileError(file.string() + ":" + std::to_string(r + 2) + ": run " +
                          std::to_string(part[r].run_index) + " is not run " + std::to_string(want) +
                          " of this batch (index or seed)");
        }
        m.rows.push_back(std::move(part[r]));
      }
      timings.push_back(ReadMcTiming(dir / "timing.json"));
    }
    m.summary = Summarize(b.batch, m.rows);
    m.timing = MergedTiming(timings);
    merged.batches.push_back(std::move(m));
  }
  if (first.sweep) {
    merged.scenario_file = shards.front().dir / "scenario.toml";
    if (!fs::is_regular_file(merged.scenario_file))
      throw FileError(merged.scenario_file.string() + ": missing");
    merged.table = first.table;
    merged.table_timing.name = merged.table.name;
    for (std::size_t k = 0; k < first.batches.size(); ++k) {
      merged.table.rows.at(k).summary = merged.batches[k].summary;
      merged.table_timing.rows.push_back(
          {merged.table.rows[k].label, merged.table.rows[k].dir, merged.batches[k].timing});
    }
  }
  return merged;
}

void WriteMergedShards(const MergedShards& merged, const fs::path& out) {
  RequireOutputDir(out, true);
  for (std::size_t k = 0; k < merged.manifest.batches.size(); ++k) {
    const fs::path dir = out / merged.manifest.batches[k].dir;
    fs::create_directories(dir);
    const MergedBatch& m = merged.batches[k];
    WriteBatchFolder(dir, m.rows, m.summary, m.timing);
  }
  if (merged.manifest.sweep) {
    CopyFileAtomic(merged.scenario_file, out / "scenario.toml");
    WriteSweepTableFiles(out, merged.table, merged.table_timing);
  }
}

}  // namespace fasp::results
