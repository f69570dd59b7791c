// `fasp mc`, `fasp run` and `fasp report` end to end: a tiny batch, its replay, bad sweeps
// and bad report inputs (exit 2 naming the file).
#include <fstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "tests/support/cli_harness.h"

using fasp::testing::ReadFile;
using fasp::testing::RunFasp;
using fasp::testing::TempDir;

namespace {

const std::string kAeb =
    fasp::testing::TinyAebText("tiny aeb", "0.5", "\n[monte_carlo]\nruns = 3\nseed = 9\n");

}  // namespace

TEST_CASE("fasp mc writes the batch and fasp run replays one of its rows") {
  TempDir dir;
  auto f = dir.Write("aeb.toml", kAeb);
  auto out = dir.path() / "mc";
  auto r = RunFasp("mc --scenario " + f.string() + " --out " + out.string() + " --json");
  INFO(r.err);
  REQUIRE(r.status == 0);
  auto summary = nlohmann::json::parse(r.out);
  CHECK(summary["runs"] == 3);
  CHECK(summary["hit_rate_ci95"].size() == 2);
  const std::string runs = ReadFile(out / "runs.csv");
  const std::string row2 =
      runs.substr(runs.find("\n2,") + 1, runs.find('\n', runs.find("\n2,") + 1) - runs.find("\n2,") - 1);
  auto replay = RunFasp("run --scenario " + f.string() + " --run-index 2");
  REQUIRE(replay.status == 0);
  CHECK(replay.out.find("runs.csv row     " + row2) != std::string::npos);
}

TEST_CASE("fasp mc: a bad sweep exits 2 with a clear message") {
  TempDir dir;
  struct Bad {
    std::string sweep, expect;
  };
  for (const Bad& b : {Bad{"key = \"controller.nokey\"\nvalues = [1]", "controller.nokey"},
                       Bad{"key = \"controller.risk\"\nvalues = []", "empty list"},
                       Bad{"key = \"controller.risk\"\nvalues = [\"x\"]", "expected a number"}}) {
    auto f = dir.Write("sweep.toml", kAeb + "\n[[sweep]]\n" + b.sweep + "\n");
    auto r = RunFasp("mc --scenario " + f.string() + " --out " + (dir.path() / "o").string());
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK(r.err.find(b.expect) != std::string::npos);
    CHECK(r.err.find("sweep.toml:") != std::string::npos);
  }
}

TEST_CASE("fasp report: a corrupt or missing summary.json exits 2 naming the file") {
  TempDir dir;
  auto f =
      dir.Write("aeb.toml",
                kAeb + "\n[[sweep]]\nkey = \"controller.risk\"\nvalues = [0.5]\nlabels = [\"risk 50 %\"]\n");
  auto out = dir.path() / "table1";
  REQUIRE(RunFasp("mc --scenario " + f.string() + " --out " + out.string()).status == 0);
  auto ok = RunFasp("report --in " + dir.path().string() + " --out " + dir.path().string());
  INFO(ok.err);
  REQUIRE(ok.status == 0);
  CHECK(std::filesystem::exists(dir.path() / "index.html"));

  const auto summary = out / "risk-50" / "summary.json";
  std::ofstream(summary) << "{ not json";
  auto bad = RunFasp("report --in " + dir.path().string() + " --out " + dir.path().string());
  CHECK(bad.status == 2);
  CHECK(bad.err.find(summary.string()) != std::string::npos);
  std::filesystem::remove(summary);
  auto missing = RunFasp("report --in " + dir.path().string() + " --out " + dir.path().string());
  CHECK(missing.status == 2);
  CHECK(missing.err.find("summary.json") != std::string::npos);
}
