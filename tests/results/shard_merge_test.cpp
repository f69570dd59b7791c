// Merging shard folders (results/shard_merge.h) without the fasp executable: three shards of
// one batch, written here by hand, merge into the records in run order with the summary of
// all of them; a missing, repeated or foreign shard and a run with the wrong seed are refused
// with the folder or file and line named.
#include "results/shard_merge.h"

#include <cmath>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "results/atomic_file.h"
#include "results/batch_folder.h"
#include "results/error.h"
#include "results/shard.h"
#include "tests/support/files.h"

namespace fs = std::filesystem;
using namespace fasp::results;
using fasp::testing::ReadFile;
using fasp::testing::TempDir;

namespace {

constexpr int kRuns = 7, kShards = 3;
constexpr std::uint64_t kSeed = 11;

// A seed rule of the test's own (the merge takes whichever rule the batch ran with).
std::uint64_t TestSeed(std::uint64_t seed, std::uint64_t run_index) {
  return seed * 1000 + run_index;
}
std::uint64_t OtherSeed(std::uint64_t seed, std::uint64_t run_index) {
  return seed * 1000 + run_index + 1;
}

BatchInfo Batch() {
  BatchInfo b;
  b.name = "merge test";
  b.scenario_hash = "00ff00ff00ff00ff";
  b.solver = "fast";
  b.seed = kSeed;
  b.risk = 0.2;
  b.braking_model = "abs";
  b.parameters = {{"controller.risk", "0.2"}};
  return b;
}

std::vector<RunRecord> Records() {
  std::vector<RunRecord> out;
  for (int k = 0; k < kRuns; ++k) {
    RunRecord r;
    r.run_index = k;
    r.seed = TestSeed(kSeed, k);
    r.metrics.hit = k % 3 == 0;
    r.metrics.pre_braking_speed_mps = 10.0 + k / 3.0;
    r.metrics.impact_speed_mps = r.metrics.hit ? 0.5 * k : 0.0;
    r.metrics.friction_bound = 0.6;
    r.metrics.true_mu_min = 0.61 + 0.01 * k;
    r.metrics.true_mu_mean = 0.8;
    r.metrics.braking_work_true_J_per_kg = 200.0 + k;
    r.metrics.braking_work_quantile_J_per_kg = 203.0;
    r.metrics.friction_event = r.metrics.braking_work_true_J_per_kg < 203.0;
    out.push_back(r);
  }
  return out;
}

// Shard `index` of kShards into `dir`: shard.json, records.csv of runs [begin, end), timing.json.
void WriteShard(const fs::path& dir, int index, int begin, int end, const McTiming& timing,
                const BatchInfo& batch = Batch()) {
  fs::create_directories(dir);
  ShardManifest m;
  m.index = index;
  m.count = kShards;
  m.seed = kSeed;
  m.runs = kRuns;
  m.batches = {{"", batch}};
  WriteFileAtomic(dir / "shard.json", ToJson(m).dump(2) + "\n");
  const std::vector<RunRecord> all = Records();
  const std::vector<RunRecord> part(all.begin() + begin, all.begin() + end);
  WriteShardBatchFolder(dir, RecordsText(batch, kSeed, kRuns, index, kShards, part), timing);
}

McTiming Timing(double wall_s, double runs_per_s, std::int64_t solves, double max_ms) {
  McTiming t;
  t.wall_time_s = wall_s;
  t.runs_per_s = runs_per_s;
  t.solves = solves;
  t.solve_time_ms_max = max_ms;
  t.jobs = 2;
  t.cores = 2;
  return t;
}

std::string MergeError(const std::vector<fs::path>& dirs, RunSeedFn seed = &TestSeed) {
  try {
    MergeShards(dirs, seed);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("three shards merge into the records in run order, their summary and combined timing") {
  // 7 runs in 3 shards: floor(7k/3) = 0, 2, 4, 7.
  CHECK(SliceOf(kRuns, 0, kShards).begin == 0);
  CHECK(SliceOf(kRuns, 1, kShards).begin == 2);
  CHECK(SliceOf(kRuns, 2, kShards).begin == 4);
  CHECK(SliceOf(kRuns, 2, kShards).end == 7);
  const TempDir dir("merge");
  WriteShard(dir / "s0", 0, 0, 2, Timing(2.0, 1.0, 10, 3.0));
  WriteShard(dir / "s1", 1, 2, 4, Timing(4.0, 0.5, 20, 5.0));
  WriteShard(dir / "s2", 2, 4, 7, Timing(1.0, 3.0, 30, 4.0));

  const MergedShards merged = MergeShards({dir / "s2", dir / "s0", dir / "s1"}, &TestSeed);
  REQUIRE(merged.batches.size() == 1);
  const MergedBatch& b = merged.batches[0];
  const std::vector<RunRecord> want = Records();
  REQUIRE(b.rows.size() == want.size());
  for (std::size_t k = 0; k < want.size(); ++k) CHECK(SameRecord(b.rows[k], want[k]));
  CHECK(b.summary == Summarize(Batch(), want));
  CHECK(b.summary.runs == kRuns);
  CHECK(b.summary.hits == 3);  // runs 0, 3, 6
  // Side by side: the longest wall time; the runs computed (2 + 2 + 3) over it.
  CHECK(b.timing.wall_time_s == 4.0);
  CHECK(b.timing.runs_per_s == Approx(7.0 / 4.0).epsilon(1e-15));
  CHECK(b.timing.solves == 60);
  CHECK(b.timing.solve_time_ms_max == 5.0);
  CHECK_FALSE(b.timing.solve_time_ms_median.has_value());

  WriteMergedShards(merged, dir / "out");
  CHECK(ReadFile(dir / "out" / "runs.csv") == RunsCsv(want));
  CHECK(ReadFile(dir / "out" / "summary.json") == ToJson(Summarize(Batch(), want)).dump(2) + "\n");
  CHECK(ReadMcTiming(dir / "out" / "timing.json") == b.timing);
}

TEST_CASE("a missing, repeated or foreign shard, an unfinished one and a wrong seed are refused") {
  const TempDir dir("merge-bad");
  WriteShard(dir / "s0", 0, 0, 2, Timing(1.0, 2.0, 1, 1.0));
  WriteShard(dir / "s1", 1, 2, 4, Timing(1.0, 2.0, 1, 1.0));
  WriteShard(dir / "s2", 2, 4, 7, Timing(1.0, 2.0, 1, 1.0));
  CHECK(MergeError({dir / "s0", dir / "s2"}) == "missing shard(s) 1/3 of the 3");
  CHECK(MergeError({dir / "s0", dir / "s1", dir / "s1"}) ==
        "shard 1/3 given twice: " + (dir / "s1").string() + " and " + (dir / "s1").string());
  BatchInfo other = Batch();
  other.scenario_hash = "1111111111111111";
  WriteShard(dir / "x1", 1, 2, 4, Timing(1.0, 2.0, 1, 1.0), other);
  CHECK(MergeError({dir / "s0", dir / "x1", dir / "s2"}) ==
        (dir / "x1").string() + ": foreign shard: scenario hash 1111111111111111 vs 00ff00ff00ff00ff (from " +
            (dir / "s0").string() + ")");
  WriteShard(dir / "u2", 2, 4, 6, Timing(1.0, 2.0, 1, 1.0));
  CHECK(MergeError({dir / "s0", dir / "s1", dir / "u2"}) ==
        (dir / "u2" / "records.csv").string() + ": 2 records, shard 2/3 has 3 runs (an unfinished shard?)");
  CHECK(MergeError({dir / "s0", dir / "s1", dir / "s2"}, &OtherSeed) ==
        (dir / "s0" / "records.csv").string() + ":2: run 0 is not run 0 of this batch (index or seed)");
  CHECK(MergeError({dir / "s0", dir / "s1", dir / "s2"}).empty());
}
