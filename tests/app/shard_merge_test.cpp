// Shards and merge: `fasp mc --shard i/n` for i = 0, 1, 2 merged by `fasp
// merge` give exactly the files of one run; a missing, duplicated or foreign shard, or a
// shard with a tampered record, is refused with exit 2 and a message naming it.
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>

#include "tests/support/cli_harness.h"

using fasp::testing::kTinyRiskSweep;
using fasp::testing::kTinyRiskSweepFiles;
using fasp::testing::ReadFile;
using fasp::testing::RunFasp;
using fasp::testing::TempDir;
using fasp::testing::TinyRiskBatch;

TEST_CASE("shards 0/3, 1/3, 2/3 of a sweep merged are byte-identical to the single run") {
  TempDir dir;
  const auto f = dir.Write("sweep.toml", kTinyRiskSweep);
  const auto p = [&](const char* name) { return (dir.path() / name).string(); };
  auto ref = RunFasp("mc --scenario " + f.string() + " --runs 7 --seed 4 --jobs 1 --out " + p("ref"));
  REQUIRE(ref.status == 0);
  for (int i = 0; i < 3; ++i) {
    auto r = RunFasp("mc --scenario " + f.string() + " --runs 7 --seed 4 --jobs 2 --shard " +
                     std::to_string(i) + "/3 --out " + p(("s" + std::to_string(i)).c_str()));
    INFO(r.err);
    REQUIRE(r.status == 0);
    // A shard folder holds the slice's records, not a results table.
    CHECK(std::filesystem::exists(dir.path() / ("s" + std::to_string(i)) / "shard.json"));
    CHECK_FALSE(std::filesystem::exists(dir.path() / ("s" + std::to_string(i)) / "table.json"));
  }
  auto m = RunFasp("merge " + p("s2") + " " + p("s0") + " " + p("s1") + " --out " + p("merged"));
  INFO(m.err);
  REQUIRE(m.status == 0);
  for (const char* file : kTinyRiskSweepFiles) {
    INFO(file);
    const std::string want = ReadFile(dir.path() / "ref" / file);
    REQUIRE_FALSE(want.empty());
    CHECK(ReadFile(dir.path() / "merged" / file) == want);
  }
  CHECK(std::filesystem::exists(dir.path() / "merged" / "table_timing.json"));
  CHECK(std::filesystem::exists(dir.path() / "merged" / "risk-10" / "timing.json"));

  // Refusals (no SECTIONs: each would rerun the batches above). None writes its --out.
  {
    INFO("a missing shard");
    auto r = RunFasp("merge " + p("s0") + " " + p("s1") + " --out " + p("m_missing"));
    CHECK(r.status == 2);
    CHECK(r.err.find("missing shard(s) 2/3") != std::string::npos);
  }
  {
    INFO("a duplicated shard");
    auto r =
        RunFasp("merge " + p("s0") + " " + p("s1") + " " + p("s1") + " " + p("s2") + " --out " + p("m_dup"));
    CHECK(r.status == 2);
    CHECK(r.err.find("shard 1/3 given twice") != std::string::npos);
  }
  {
    INFO("a foreign shard (another seed)");
    auto r =
        RunFasp("mc --scenario " + f.string() + " --runs 7 --seed 5 --jobs 1 --shard 1/3 --out " + p("x1"));
    REQUIRE(r.status == 0);
    r = RunFasp("merge " + p("s0") + " " + p("x1") + " " + p("s2") + " --out " + p("m_seed"));
    CHECK(r.status == 2);
    CHECK(r.err.find(p("x1") + ": foreign shard: seed 5 vs 4") != std::string::npos);
  }
  {
    INFO("a foreign shard (another scenario)");
    std::string other = kTinyRiskSweep;
    other.replace(other.find("initial_speed_kph = 60"), 22, "initial_speed_kph = 61");
    const auto g = dir.Write("other.toml", other);
    auto r =
        RunFasp("mc --scenario " + g.string() + " --runs 7 --seed 4 --jobs 1 --shard 2/3 --out " + p("y2"));
    REQUIRE(r.status == 0);
    r = RunFasp("merge " + p("s0") + " " + p("s1") + " " + p("y2") + " --out " + p("m_scenario"));
    CHECK(r.status == 2);
    CHECK(r.err.find(p("y2") + ": foreign shard: scenario hash") != std::string::npos);
  }
  {
    INFO("a shard of another split (other shard count)");
    auto r =
        RunFasp("mc --scenario " + f.string() + " --runs 7 --seed 4 --jobs 1 --shard 1/2 --out " + p("z1"));
    REQUIRE(r.status == 0);
    r = RunFasp("merge " + p("s0") + " " + p("z1") + " " + p("s2") + " --out " + p("m_count"));
    CHECK(r.status == 2);
    CHECK(r.err.find(p("z1") + ": foreign shard: shard count 2 vs 3") != std::string::npos);
  }
  {
    INFO("not a shard folder");
    auto r = RunFasp("merge " + p("ref") + " --out " + p("m_ref"));
    CHECK(r.status == 2);
    CHECK(r.err.find((dir.path() / "ref" / "shard.json").string() + ": missing") != std::string::npos);
  }
  {
    INFO("a tampered record");
    const auto rec = dir.path() / "s1" / "risk-50" / "records.csv";
    std::string text = ReadFile(rec);
    const std::size_t line2 = text.find('\n') + 1;
    text.replace(line2, text.find(',', line2) - line2, "0");
    std::ofstream(rec, std::ios::binary) << text;
    auto r = RunFasp("merge " + p("s0") + " " + p("s1") + " " + p("s2") + " --out " + p("m_tampered"));
    CHECK(r.status == 2);
    CHECK(r.err.find(rec.string() + ":2: run 0 is not run 2 of this batch") != std::string::npos);
  }
  {
    INFO("a shard whose records of one row are missing (unfinished)");
    std::filesystem::remove(dir.path() / "s2" / "risk-10" / "records.csv");
    auto r = RunFasp("merge " + p("s0") + " " + p("s1") + " " + p("s2") + " --out " + p("m_unfinished"));
    CHECK(r.status == 2);
    CHECK(r.err.find((dir.path() / "s2" / "risk-10" / "records.csv").string() + ": missing") !=
          std::string::npos);
  }
  for (const char* out :
       {"m_missing", "m_dup", "m_seed", "m_scenario", "m_count", "m_ref", "m_tampered", "m_unfinished"}) {
    INFO(out);
    CHECK_FALSE(std::filesystem::exists(dir.path() / out));
  }
}

TEST_CASE(
    "a single batch sharded in two and merged equals the unsharded batch, and a bad --shard is refused") {
  TempDir dir;
  const auto f = dir.Write("one.toml", TinyRiskBatch());
  const auto p = [&](const char* name) { return (dir.path() / name).string(); };
  REQUIRE(RunFasp("mc --scenario " + f.string() + " --runs 5 --seed 2 --jobs 1 --out " + p("ref")).status ==
          0);
  REQUIRE(RunFasp("mc --scenario " + f.string() + " --runs 5 --seed 2 --shard 0/2 --out " + p("a")).status ==
          0);
  REQUIRE(RunFasp("mc --scenario " + f.string() + " --runs 5 --seed 2 --shard 1/2 --out " + p("b")).status ==
          0);
  auto m = RunFasp("merge " + p("a") + " " + p("b") + " --out " + p("m"));
  INFO(m.err);
  REQUIRE(m.status == 0);
  for (const char* file : {"runs.csv", "summary.json"}) {
    CHECK(ReadFile(dir.path() / "m" / file) == ReadFile(dir.path() / "ref" / file));
  }
  for (const char* bad : {"2/2", "1", "-1/2", "0/0", "a/b"}) {
    auto r = RunFasp("mc --scenario " + f.string() + " --runs 5 --shard " + bad + " --out " + p("c"));
    INFO(bad);
    CHECK(r.status == 2);
    CHECK(r.err.find("--shard") != std::string::npos);
  }
}

TEST_CASE("the help mentions mpirun exactly when fasp is built with MPI") {
  for (const char* cmd : {"mc", "calibrate", "paper"}) {
    INFO(cmd);
    auto r = RunFasp(std::string(cmd) + " --help");
    REQUIRE(r.status == 0);
    CHECK((r.out.find("mpirun") != std::string::npos) == static_cast<bool>(FASP_BUILT_WITH_MPI));
  }
  auto r = RunFasp("--help");
  REQUIRE(r.status == 0);
  CHECK(r.out.find("mpirun") == std::string::npos);
  CHECK(r.out.find("merge") != std::string::npos);
}
