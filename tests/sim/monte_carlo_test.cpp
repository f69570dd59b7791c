// Monte Carlo engine: Wilson interval, determinism across --jobs, replay of run k, reuse of
// an identical earlier batch (RunCache), and
// the closed loop's hit logic at the extremes.
#include "sim/batch/monte_carlo.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "gp/normal.h"
#include "results/mc_summary.h"
#include "results/run_record.h"
#include "results/statistics.h"
#include "results/sweep_table.h"
#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"
#include "tests/support/files.h"
#include "tests/support/scenario_texts.h"

using fasp::testing::ReadFile;
using fasp::testing::TempDir;

namespace {

fasp::sim::Scenario Aeb(double risk, const std::string& extra = "") {
  const std::string text = fasp::testing::TinyAebText("aeb test", std::to_string(risk), extra);
  return fasp::sim::ParseScenario(text, "inline.toml").base;
}

}  // namespace

TEST_CASE("Wilson interval on known counts") {
  // Reference values from the score formula with z = 1.959963985 (evaluated independently).
  auto [lo, hi] = fasp::results::WilsonInterval(62, 1000);
  CHECK(lo == Approx(0.0486642).margin(1e-7));
  CHECK(hi == Approx(0.0786881).margin(1e-7));
  auto [lo0, hi0] = fasp::results::WilsonInterval(0, 1000);
  CHECK(lo0 == Approx(0.0).margin(1e-15));
  CHECK(hi0 == Approx(0.00382676).margin(1e-8));
  auto [lo1, hi1] = fasp::results::WilsonInterval(10, 10);
  CHECK(hi1 == Approx(1.0));
  CHECK(lo1 == Approx(0.7224672).margin(1e-7));
}

TEST_CASE("the results module's z_0.975 is the normal quantile the summaries were always computed with") {
  CHECK(fasp::results::kZ95 == fasp::gp::NormalQuantile(0.975));
}

TEST_CASE("seeds mix run index and base seed") {
  // SplitMix64 reference: the first output of a generator with state 0.
  CHECK(fasp::sim::SplitMix64(0) == 0xE220A8397B1DCDAFULL);
  CHECK(fasp::sim::MixSeed(1, 0) != fasp::sim::MixSeed(1, 1));
  CHECK(fasp::sim::MixSeed(1, 0) != fasp::sim::MixSeed(2, 0));
  CHECK(fasp::sim::MixSeed(7, 3) == fasp::sim::MixSeed(7, 3));
}

TEST_CASE("one job and two jobs give byte-identical summary.json and runs.csv, and run k replays its row") {
  auto s = Aeb(0.5);
  fasp::sim::McOptions o;
  o.runs = 6;
  o.seed = 11;
  o.progress = false;
  auto d1 = TempDir("j1"), d2 = TempDir("j2");
  o.jobs = 1;
  auto r1 = fasp::sim::RunMonteCarlo(s, o, d1);
  o.jobs = 2;
  auto r2 = fasp::sim::RunMonteCarlo(s, o, d2);
  CHECK(ReadFile(d1 / "runs.csv") == ReadFile(d2 / "runs.csv"));
  CHECK(ReadFile(d1 / "summary.json") == ReadFile(d2 / "summary.json"));
  CHECK_FALSE(std::filesystem::exists(d1 / "runs.partial.csv"));

  // Replay run 4 on its own.
  fasp::gp::FrictionField field(s.friction);
  fasp::sim::ClosedLoop loop(s, field);
  auto log = loop.Run(fasp::sim::MixSeed(11, 4), 4, {});
  fasp::sim::RunRow row;
  row.run_index = 4;
  row.seed = fasp::sim::MixSeed(11, 4);
  row.metrics = log.metrics;
  CHECK(fasp::sim::RunsCsvLine(row) == fasp::sim::RunsCsvLine(r1.rows[4]));
}

TEST_CASE("a batch found in the run cache is not run again and writes the bytes a fresh batch writes") {
  fasp::sim::RunCache cache;
  fasp::sim::McOptions o;
  o.runs = 6;
  o.seed = 5;
  o.jobs = 2;
  o.progress = false;
  o.reuse = &cache;
  auto s = Aeb(0.3);
  auto d_first = TempDir("cache-first"), d_again = TempDir("cache-again"), d_fresh = TempDir("cache-fresh");
  const auto first = fasp::sim::RunMonteCarlo(s, o, d_first);
  CHECK(first.timing.runs_reused == 0);
  CHECK(cache.hits() == 0);

  // The same batch under another name and label, with fewer runs: its first runs, not run.
  auto renamed = s;
  renamed.name = "another name";
  renamed.label = "a row label";
  int ran = 0;
  o.before_run = [&](int) { ++ran; };
  o.runs = 4;
  const auto again = fasp::sim::RunMonteCarlo(renamed, o, d_again);
  CHECK(ran == 0);
  CHECK(cache.hits() == 1);
  CHECK(again.timing.runs_reused == 4);
  // What a batch run without the cache writes.
  fasp::sim::McOptions plain = o;
  plain.reuse = nullptr;
  const auto fresh = fasp::sim::RunMonteCarlo(renamed, plain, d_fresh);
  CHECK(ran == 4);
  CHECK(ReadFile(d_again / "runs.csv") == ReadFile(d_fresh / "runs.csv"));
  CHECK(ReadFile(d_again / "summary.json") == ReadFile(d_fresh / "summary.json"));
  CHECK(ReadFile(d_again / "timing.json").find("\"runs_reused\": 4") != std::string::npos);
  // reuse_whole_batch: the earlier batch is taken whole (its 6 runs), as the batch of 6
  // writes it.
  o.reuse_whole_batch = true;
  const auto whole = fasp::sim::RunMonteCarlo(s, o, {});
  o.reuse_whole_batch = false;
  CHECK(ran == 4);
  CHECK(whole.rows.size() == 6);
  CHECK(whole.timing.runs_reused == 6);
  CHECK(fasp::results::ToJson(whole.summary).dump() == fasp::results::ToJson(first.summary).dump());

  // More runs than the cache holds, another seed, or any other parameter: run.
  ran = 0;
  o.runs = 7;
  fasp::sim::RunMonteCarlo(s, o, {});
  CHECK(ran == 7);
  ran = 0;
  o.runs = 4;
  o.seed = 6;
  fasp::sim::RunMonteCarlo(s, o, {});
  CHECK(ran == 4);
  ran = 0;
  o.seed = 5;
  auto other = s;
  other.controller.risk = 0.31;
  fasp::sim::RunMonteCarlo(other, o, {});
  CHECK(ran == 4);
  auto heavier = s;
  heavier.vehicle.mass_kg += 1.0;
  ran = 0;
  fasp::sim::RunMonteCarlo(heavier, o, {});
  CHECK(ran == 4);
  CHECK(cache.hits() == 2);  // `again` and `whole`
}

TEST_CASE("a sweep's results files are byte-identical across two runs and --jobs 1 vs 2, timings apart") {
  const std::string text = fasp::testing::TinyAebText("aeb sweep", "0.2", fasp::testing::kTwoRiskSweep);
  const fasp::sim::ScenarioSet set = fasp::sim::ParseScenario(text, "sweep.toml");
  fasp::sim::McOptions o;
  o.runs = 4;
  o.seed = 3;
  o.progress = false;
  auto a = TempDir("sweep-a"), b = TempDir("sweep-b"), c = TempDir("sweep-c");
  o.jobs = 1;
  fasp::results::SweepTable table;
  fasp::results::SweepTiming timing;
  REQUIRE(fasp::sim::RunSweep(set, o, a, "t", &table, &timing));
  REQUIRE(fasp::sim::RunSweep(set, o, b, "t"));
  o.jobs = 2;
  REQUIRE(fasp::sim::RunSweep(set, o, c, "t"));
  for (const char* f : {"table.json", "table.csv", "scenario.toml", "risk-10/runs.csv",
                        "risk-10/summary.json", "risk-50/runs.csv", "risk-50/summary.json"}) {
    INFO(f);
    CHECK(ReadFile(a / f) == ReadFile(b / f));
    CHECK(ReadFile(a / f) == ReadFile(c / f));
  }
  // table.json holds results only; the timings are in table_timing.json (and timing.json).
  CHECK(ReadFile(a / "table.json").find("wall_time_s") == std::string::npos);
  CHECK(fasp::results::ReadSweepTable(a / "table.json") == table);
  CHECK(fasp::results::ReadSweepTiming(a / "table_timing.json") == timing);
  REQUIRE(timing.rows.size() == 2);
  CHECK(timing.rows[1].dir == "risk-50");
  CHECK(timing.rows[1].timing == fasp::results::ReadMcTiming(a / "risk-50" / "timing.json"));
  CHECK(table.rows[0].summary == fasp::results::ReadMcSummary(a / "risk-10" / "summary.json"));
}

TEST_CASE("closed loop: truth far above the planning bound never hits, far below always hits") {
  auto s = Aeb(0.10);
  fasp::gp::FrictionField field(s.friction);
  fasp::sim::ClosedLoop loop(s, field);
  auto constant = [](double mu) {
    fasp::gp::FrictionProfile p;
    p.start_m = -10.0;
    p.step_m = 1.0;
    p.mu.assign(300, mu);
    return p;
  };
  auto high = loop.RunOn(constant(1.0), 1, 0, {});
  CHECK_FALSE(high.metrics.hit);
  CHECK(high.metrics.pre_braking_speed_mps > 40.0 / 3.6);
  CHECK(high.metrics.solver_failures == 0);
  auto low = loop.RunOn(constant(0.3), 1, 0, {});
  CHECK(low.metrics.hit);
  CHECK(low.metrics.impact_speed_mps > 5.0 / 3.6);
}

TEST_CASE("the Ipopt backend runs a two-job batch (MUMPS serialised) with the same results as one job") {
  auto s = Aeb(0.5, "solver = \"ipopt\"\n");
  fasp::sim::McOptions o;
  o.runs = 4;
  o.seed = 5;
  o.progress = false;
  o.jobs = 2;
  auto two = fasp::sim::RunMonteCarlo(s, o, {});
  o.jobs = 1;
  auto one = fasp::sim::RunMonteCarlo(s, o, {});
  CHECK(fasp::sim::RunsCsv(two.rows) == fasp::sim::RunsCsv(one.rows));
}

TEST_CASE("a run that throws is recorded as failed, the batch goes on and the summary counts it") {
  auto s = Aeb(0.5);
  fasp::sim::McOptions o;
  o.runs = 5;
  o.seed = 21;
  o.progress = false;
  o.jobs = 2;
  auto clean_dir = TempDir("fault-ref"), dir = TempDir("fault");
  auto clean = fasp::sim::RunMonteCarlo(s, o, clean_dir);
  o.before_run = [](int i) {
    if (i == 2) throw std::domain_error("injected: non-finite friction work");
  };
  auto r = fasp::sim::RunMonteCarlo(s, o, dir);
  REQUIRE(r.rows.size() == 5);
  CHECK(r.rows[2].status == fasp::sim::RunStatus::kFailed);
  CHECK(r.rows[2].error == "injected: non-finite friction work");
  for (int i : {0, 1, 3, 4}) {
    CHECK(r.rows[i].status == fasp::sim::RunStatus::kOk);
    // The failure does not disturb its neighbours (the worker restarts on a fresh runner).
    CHECK(fasp::sim::RunsCsvLine(r.rows[i]) == fasp::sim::RunsCsvLine(clean.rows[i]));
  }
  const auto sm = fasp::results::ToJson(r.summary);
  CHECK(sm["runs"] == 4);
  CHECK(sm["runs_failed"] == 1);
  REQUIRE(sm["failed_runs"].size() == 1);
  CHECK(sm["failed_runs"][0]["run_index"] == 2);
  CHECK(sm["failed_runs"][0]["error"] == "injected: non-finite friction work");
  long hits = 0;
  for (int i : {0, 1, 3, 4}) hits += clean.rows[i].metrics.hit ? 1 : 0;
  CHECK(sm["hits"] == hits);
  CHECK(sm["hit_rate"].get<double>() == Approx(hits / 4.0));
  CHECK(clean.summary.runs_failed == 0);
  // runs.csv: every run with its status; the failed row has no metrics.
  const std::vector<fasp::results::RunRecord> runs = fasp::results::ReadRunsCsv(dir / "runs.csv");
  REQUIRE(runs.size() == 5);
  int failed = 0;
  for (const fasp::results::RunRecord& run : runs) {
    if (run.status == fasp::results::RunStatus::kFailed) {
      ++failed;
      CHECK(run.run_index == 2);
      CHECK(std::isnan(run.metrics.impact_speed_mps));
    }
  }
  CHECK(failed == 1);
}

TEST_CASE("an interrupted batch resumes from its checkpoint to byte-identical outputs") {
  auto s = Aeb(0.3);
  fasp::sim::McOptions o;
  o.runs = 6;
  o.seed = 9;
  o.progress = false;
  o.jobs = 1;
  auto ref = TempDir("resume-ref"), dir = TempDir("resume");
  fasp::sim::RunMonteCarlo(s, o, ref);
  // Interrupt (as SIGINT does) when run 3 starts; runs 0-2 are done, 3 is finished too
  // (the worker completes the run it is in), 4-5 are not started.
  o.before_run = [](int i) {
    if (i == 3) fasp::sim::InterruptFlag().store(true);
  };
  auto first = fasp::sim::RunMonteCarlo(s, o, dir);
  CHECK(first.interrupted);
  REQUIRE(std::filesystem::exists(dir / "runs.partial.csv"));
  CHECK_FALSE(std::filesystem::exists(dir / "runs.csv"));
  std::istringstream cp(ReadFile(dir / "runs.partial.csv"));
  std::string line;
  std::getline(cp, line);
  CHECK(line.rfind("checkpoint v4,scenario_hash=", 0) == 0);
  int rows = 0;
  while (std::getline(cp, line)) ++rows;
  CHECK(rows == 4);
  // A leftover temporary of a killed writer is cleaned up, never read.
  std::ofstream(dir / ".runs.partial.csv.tmp-1-0") << "garbage";

  o.before_run = nullptr;
  o.resume = true;
  auto second = fasp::sim::RunMonteCarlo(s, o, dir);
  CHECK_FALSE(second.interrupted);
  CHECK(second.timing.runs_resumed == 4);
  CHECK(ReadFile(dir / "runs.csv") == ReadFile(ref / "runs.csv"));
  CHECK(ReadFile(dir / "summary.json") == ReadFile(ref / "summary.json"));
  CHECK_FALSE(std::filesystem::exists(dir / "runs.partial.csv"));
  CHECK_FALSE(std::filesystem::exists(dir / ".runs.partial.csv.tmp-1-0"));
}

TEST_CASE("resume refuses a checkpoint of another batch or a corrupt one, naming the file and line") {
  auto s = Aeb(0.3);
  fasp::sim::McOptions o;
  o.runs = 3;
  o.seed = 4;
  o.progress = false;
  o.jobs = 1;
  o.resume = true;
  auto dir = TempDir("resume-bad");
  o.before_run = [](int i) {
    if (i == 1) fasp::sim::InterruptFlag().store(true);
  };
  o.resume = false;
  REQUIRE(fasp::sim::RunMonteCarlo(s, o, dir).interrupted);
  o.before_run = nullptr;
  o.resume = true;
  const std::string good = ReadFile(dir / "runs.partial.csv");
  o.seed = 5;  // another batch
  CHECK_THROWS_WITH(fasp::sim::RunMonteCarlo(s, o, dir),
                    Catch::Contains("runs.partial.csv:1:") && Catch::Contains("another batch"));
  o.seed = 4;
  std::ofstream(dir / "runs.partial.csv") << good << "1,2,3\n";
  CHECK_THROWS_WITH(fasp::sim::RunMonteCarlo(s, o, dir),
                    Catch::Contains("runs.partial.csv:4:") && Catch::Contains("not a checkpoint row"));
  CHECK_THROWS_AS(fasp::sim::RunMonteCarlo(s, o, dir), std::invalid_argument);
}

TEST_CASE("fallback reasons are counted per run, sum to the fallback steps, and reach the summary") {
  // A low, uncertain road at 90 km/h with a strict risk: the controller is driven into
  // plans it cannot meet (the supervisor proves many of them infeasible).
  std::string text = R"([scenario]
name = "aeb trouble"
mode = "aeb"
initial_speed_kph = 90

[friction]
lower = 0.15
upper = 0.9
spatially_uniform = true

[controller]
risk = 0.01
)";
  auto s = fasp::sim::ParseScenario(text, "inline.toml").base;
  fasp::sim::McOptions o;
  o.runs = 3;
  o.seed = 2;
  o.progress = false;
  o.jobs = 1;
  auto r = fasp::sim::RunMonteCarlo(s, o, {});
  long fallbacks = 0, reasons = 0;
  for (const auto& row : r.rows) {
    const auto& w = row.metrics.fallback_reasons;
    const int sum = w.proven_infeasible + w.solver_infeasible + w.iteration_limit + w.non_finite + w.other;
    CHECK(sum == row.metrics.fallback_steps);
    // Solver failures are the fallbacks that did go through a solve.
    CHECK(row.metrics.solver_failures == sum - w.proven_infeasible);
    fallbacks += row.metrics.fallback_steps;
    reasons += sum;
  }
  CHECK(fallbacks > 0);
  const auto& why = r.summary.fallback_reasons;
  CHECK(why.proven_infeasible + why.solver_infeasible + why.iteration_limit + why.non_finite + why.other ==
        r.summary.fallback_steps);
  CHECK(r.summary.fallback_steps == fallbacks);
}
