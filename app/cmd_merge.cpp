// `fasp merge DIR... --out DIR`: the shards of `fasp mc --shard i/n` into
// exactly the files one `fasp mc` would have written (runs.csv, summary.json, timing.json;
// for a sweep also table.csv, table.json, table_timing.json, scenario.toml). Refuses
// (exit 2, naming the folder) a missing, duplicated or foreign shard: all must have the
// same scenario hashes, seed, run count and shard count, and cover 0..n-1 once each.
#include <cstdio>

#include "app/commands.h"
#include "results/error.h"
#include "results/shard_merge.h"
#include "sim/run/seeding.h"

namespace fasp::app {
namespace {

namespace fs = std::filesystem;

int Merge(const std::vector<std::string>& dirs, const fs::path& out) {
  const std::vector<fs::path> paths(dirs.begin(), dirs.end());
  const results::MergedShards merged = results::MergeShards(paths, &sim::MixSeed);
  results::WriteMergedShards(merged, out);
  if (merged.manifest.sweep) {
    std::fputs(merged.table.BriefReport().c_str(), stdout);
  } else {
    for (const results::MergedBatch& m : merged.batches) std::printf("%s\n", m.summary.BriefReport().c_str());
  }
  std::printf("merged %d shards into %s\n", merged.manifest.count, out.c_str());
  return 0;
}

}  // namespace

Action RegisterMerge(CLI::App& app) {
  struct Args {
    std::vector<std::string> dirs;
    std::string out;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "merge", "Merge the shard folders of `fasp mc --shard i/n` into the files of one run");
  cmd->add_option("dirs", args->dirs, "Shard folders (all n of them, any order)")->required();
  cmd->add_option("--out", args->out, "Output directory (created if its parent exists)")->required();
  return [args]() {
    try {
      return Merge(args->dirs, args->out);
    } catch (const results::FileError& e) {
      throw UsageError(e.what());
    }
  };
}

}  // namespace fasp::app
