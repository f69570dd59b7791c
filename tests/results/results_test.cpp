// The results module: every results type survives write → read unchanged (round trip),
// the readers refuse malformed files naming file, line or key, the Wilson interval against
// an independent form, the atomic write leaves the target whole on failure.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "results/atomic_file.h"
#include "results/error.h"
#include "results/mc_summary.h"
#include "results/mc_timing.h"
#include "results/run_record.h"
#include "results/statistics.h"
#include "results/sweep_table.h"
#include "tests/support/files.h"

namespace fs = std::filesystem;
using namespace fasp::results;
using fasp::testing::ReadFile;
using fasp::testing::TempDir;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Records with awkward values: NaN metrics, a failed run with commas, percent signs and a
// newline in its error, extreme seeds, non-terminating binary fractions.
std::vector<RunRecord> SampleRecords() {
  std::vector<RunRecord> out;
  for (int i = 0; i < 6; ++i) {
    RunRecord r;
    r.run_index = i;
    r.seed = i == 5 ? std::numeric_limits<std::uint64_t>::max() : 0x9e3779b97f4a7c15ULL * (i + 1);
    RunMetrics& m = r.metrics;
    m.hit = i % 2 == 1;
    m.pre_braking_speed_mps = 1.0 / 3.0 + i;
    m.impact_speed_mps = m.hit ? 0.1 * i : kNaN;
    m.pre_braking_gap_m = i == 3 ? kNaN : 12.345678901234567 * i;
    m.friction_bound = 0.6 + 1e-13 * i;
    m.true_mu_min = 0.55;
    m.true_mu_mean = 0.8 - 1e-17;
    m.rms_jerk_mps3 = std::sqrt(2.0) * i;
    m.p95_abs_jerk_mps3 = -0.0;
    m.solver_failures = i;
    m.fallback_steps = 2 * i;
    m.fallback_reasons = {i, 0, 1, 0, i - (i > 0 ? 1 : 0)};
    m.solve_time_s_total = 1e-3 * i;
    m.braking_work_true_J_per_kg = 250.125 + i;
    m.braking_work_quantile_J_per_kg = 240.0625;
    m.friction_event = i == 1;
    out.push_back(r);
  }
  out[4].status = RunStatus::kFailed;
  out[4].metrics = FailedRunMetrics();
  out[4].error = "solver: 50% of nodes, non-finite\nat node 3, value nan";
  return out;
}

McSummary SampleSummary(Mode mode) {
  BatchInfo b;
  b.name = "aeb test";
  b.label = "risk 10 %";
  b.scenario_hash = "0123456789abcdef";
  b.mode = mode;
  b.controller = ControllerKind::kMpc;
  b.solver = "fast";
  b.seed = 7;
  b.risk = 0.1;
  b.braking_model = "abs";
  b.parameters = {{"scenario.mode", "\"aeb\""},
                  {"controller.risk", "0.1"},
                  {"friction.lower", "0.6"},
                  {"scenario.note", "plain text"},
                  {"aeb.braking_start_m", "50"}};
  return Summarize(b, SampleRecords());
}

}  // namespace

TEST_CASE("a run record survives the checkpoint and record lines bit for bit") {
  for (const RunRecord& r : SampleRecords()) {
    const auto back = ParseRecordLine(RecordLine(r));
    REQUIRE(back);
    CHECK(SameRecord(*back, r));
    CHECK(RecordLine(*back) == RecordLine(r));
    if (r.status == RunStatus::kOk) {
      const auto cp = ParseCheckpointLine(CheckpointLine(r));
      REQUIRE(cp);
      CHECK(SameRecord(*cp, r));
    }
  }
  CHECK_FALSE(ParseRecordLine("1,2,3"));
  CHECK_FALSE(ParseCheckpointLine(CheckpointLine(SampleRecords()[0]) + ",extra"));
  CHECK_FALSE(ParseRecordLine(RecordLine(SampleRecords()[0]) + "%4"));  // broken escape
}

TEST_CASE("runs.csv written, read and written again is the same text, values within its rounding") {
  TempDir tmp("runs-csv");
  const auto records = SampleRecords();
  const std::string text = RunsCsv(records);
  const fs::path file = tmp.path() / "runs.csv";
  WriteFileAtomic(file, text);
  const auto back = ReadRunsCsv(file);
  REQUIRE(back.size() == records.size());
  CHECK(RunsCsv(back) == text);
  for (std::size_t i = 0; i < records.size(); ++i) {
    CHECK(back[i].run_index == records[i].run_index);
    CHECK(back[i].seed == records[i].seed);
    CHECK(back[i].status == records[i].status);
    CHECK(back[i].metrics.hit == records[i].metrics.hit);
    if (records[i].status == RunStatus::kOk) {
      CHECK(back[i].metrics.pre_braking_speed_mps * 3.6 ==
            Approx(records[i].metrics.pre_braking_speed_mps * 3.6).margin(5e-7));
    }
  }
}

TEST_CASE("runs.csv reader names the file and line of a malformed row") {
  const std::string good = RunsCsv(SampleRecords());
  auto message = [](const std::string& text) {
    try {
      ParseRunsCsv(text, "x/runs.csv");
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  CHECK(message("a,b\n").rfind("x/runs.csv:1: not the runs.csv header", 0) == 0);
  std::string bad = good;
  bad.replace(bad.find(",ok,"), 4, ",maybe,");
  CHECK(message(bad) == "x/runs.csv:2: status 'maybe' is not ok or failed");
  CHECK(message(std::string(RunsCsvHeader()) + "\n1,2\n") == "x/runs.csv:2: 2 fields, runs.csv has 18");
  CHECK(message("") == "x/runs.csv:1: empty file (no header)");
}

TEST_CASE("summary.json round trip: write, read, equal, and the same bytes again") {
  TempDir tmp("summary");
  for (Mode mode : {Mode::kAeb, Mode::kAcc}) {
    const McSummary s = SampleSummary(mode);
    const fs::path file = tmp.path() / "summary.json";
    const std::string text = ToJson(s).dump(2) + "\n";
    WriteFileAtomic(file, text);
    const McSummary back = ReadMcSummary(file);
    CHECK(back == s);
    CHECK(ToJson(back).dump(2) + "\n" == text);
  }
}

TEST_CASE("the summary of records: counts, means over completed runs, failed runs listed") {
  const McSummary s = SampleSummary(Mode::kAeb);
  CHECK(s.runs == 5);  // run 4 failed
  CHECK(s.runs_failed == 1);
  REQUIRE(s.failed_runs.size() == 1);
  CHECK(s.failed_runs[0].run_index == 4);
  CHECK(s.hits == 3);  // runs 1, 3, 5
  CHECK(s.hits_friction == 1);
  CHECK(s.hit_rate == Approx(s.hits / 5.0));
  const Interval ci = WilsonInterval(s.hits, 5);
  CHECK(s.hit_rate_ci95 == ci);
  double mean = 0.0;
  for (int i : {0, 1, 2, 3, 5}) mean += (1.0 / 3.0 + i) * 3.6;
  CHECK(*s.pre_braking_speed_kph_mean == Approx(mean / 5));
  CHECK_FALSE(s.pre_braking_gap_m_mean);                 // AEB: not applicable
  CHECK(s.parameters.begin().key() == "scenario.mode");  // the scenario's order is kept
  CHECK(s.parameters["scenario.note"] == "plain text");
  CHECK(s.parameters["aeb.braking_start_m"] == 50);
  CHECK(s.BriefReport().find("5 runs, 3 hits") != std::string::npos);
}

TEST_CASE("parameters keep their order and the last of a repeated key wins (10,000 keys)") {
  BatchInfo b;
  b.name = "many";
  b.risk = 0.1;
  for (int i = 0; i < 10000; ++i)
    b.parameters.push_back({"observation." + std::to_string(9999 - i), std::to_string(i)});
  b.parameters.push_back({"observation.9999", "-1"});
  const McSummary s = Summarize(b, {});
  REQUIRE(s.parameters.size() == 10000);
  CHECK(s.parameters.begin().key() == "observation.9999");
  CHECK(s.parameters["observation.9999"] == -1);
  CHECK(s.parameters["observation.0"] == 9999);
  CHECK(s.runs == 0);
  CHECK(s.hit_rate_ci95 == Interval{0.0, 1.0});
}

TEST_CASE("summary reader names the key of a wrong field") {
  nlohmann::ordered_json j = ToJson(SampleSummary(Mode::kAeb));
  j["mode"] = "bus";
  try {
    McSummaryFromJson(j, "s.json");
    FAIL("accepted");
  } catch (const FileError& e) {
    CHECK(std::string(e.what()) == "s.json: key 'mode': 'bus' is not \"aeb\" or \"acc\"");
  }
  j = ToJson(SampleSummary(Mode::kAeb));
  j["fallback_reasons"]["other"] = "x";
  CHECK_THROWS_WITH(McSummaryFromJson(j, "s.json"),
                    "s.json: key 'fallback_reasons.other': expected an integer, found string");
}

TEST_CASE("timing.json round trip, with and without MPI ranks and reused runs") {
  TempDir tmp("timing");
  McTiming t;
  t.wall_time_s = 12.3456789;
  t.runs_per_s = 81.0 / 7.0;
  t.runs_resumed = 3;
  t.solves = 4000;
  t.solve_time_ms_median = 0.025;
  t.solve_time_ms_max = 1.5;
  t.jobs = 2;
  t.cores = 2;
  for (int ranks : {1, 3}) {
    t.ranks = ranks;
    WriteFileAtomic(tmp.path() / "timing.json", ToJson(t).dump(2));
    CHECK(ReadMcTiming(tmp.path() / "timing.json") == t);
  }
  CHECK(ToJson(t).contains("ranks"));
  // runs_reused (sim::RunCache) is written only when some runs were reused.
  CHECK_FALSE(ToJson(t).contains("runs_reused"));
  t.runs_reused = 40;
  WriteFileAtomic(tmp.path() / "timing.json", ToJson(t).dump(2));
  CHECK(ReadMcTiming(tmp.path() / "timing.json") == t);
}

TEST_CASE("table.json, table.csv and table_timing.json round trip") {
  TempDir tmp("table");
  SweepTable t;
  t.name = "table1";
  t.title = "AEB damp asphalt";
  t.scenario_file = "scenario.toml";
  t.sweep_keys = {"controller.risk"};
  for (int k = 0; k < 3; ++k) {
    SweepRow r;
    r.label = "risk " + std::to_string(k) + " %";
    r.dir = "risk-" + std::to_string(k);
    r.values["controller.risk"] = 0.01 * k;
    r.summary = SampleSummary(k == 2 ? Mode::kAcc : Mode::kAeb);
    t.rows.push_back(r);
  }
  const std::string text = ToJson(t).dump(2) + "\n";
  WriteFileAtomic(tmp.path() / "table.json", text);
  const SweepTable back = ReadSweepTable(tmp.path() / "table.json");
  CHECK(back == t);
  CHECK(ToJson(back).dump(2) + "\n" == text);
  CHECK(TableCsv(back) == TableCsv(t));
  CHECK(TableCsv(t).find("\"risk 1 %\",5,3,0.6,") != std::string::npos);
  CHECK(ToJson(t).dump().find("timing") == std::string::npos);  // results only

  SweepTiming timing;
  timing.name = "table1";
  for (const SweepRow& r : t.rows) {
    McTiming m;
    m.wall_time_s = 1.25;
    m.jobs = 2;
    timing.rows.push_back({r.label, r.dir, m});
  }
  WriteFileAtomic(tmp.path() / "table_timing.json", ToJson(timing).dump(2));
  CHECK(ReadSweepTiming(tmp.path() / "table_timing.json") == timing);

  nlohmann::ordered_json escaping = ToJson(t);
  escaping["rows"][1]["dir"] = "../elsewhere";
  CHECK_THROWS_WITH(SweepTableFromJson(escaping, "t.json"),
                    "t.json: key 'rows[1].dir': '../elsewhere' is not a relative path inside the folder");
}

TEST_CASE("Wilson interval: endpoints solve (p̂ − p)² = z² p(1 − p)/n, bad counts refused") {
  for (auto [hits, runs] : {std::pair{62, 1000}, {0, 20}, {20, 20}, {3, 7}}) {
    const Interval ci = WilsonInterval(hits, runs);
    const double ph = static_cast<double>(hits) / runs, z = kZ95;
    // Independent form: the roots of the quadratic (n + z²) p² − (2 n p̂ + z²) p + n p̂² = 0.
    const double a = runs + z * z, b = 2.0 * runs * ph + z * z, c = runs * ph * ph;
    const double root = std::sqrt(std::max(0.0, b * b - 4 * a * c));
    CHECK(ci.lo == Approx((b - root) / (2 * a)).margin(1e-12));
    CHECK(ci.hi == Approx((b + root) / (2 * a)).margin(1e-12));
  }
  CHECK(WilsonInterval(0, 20).lo == 0.0);
  CHECK(WilsonInterval(20, 20).hi == 1.0);
  CHECK_THROWS_AS(WilsonInterval(3, 2), std::invalid_argument);
  CHECK_THROWS_AS(WilsonInterval(0, 0), std::invalid_argument);
}

TEST_CASE("quantile: type 7 interpolation, NaN when empty") {
  CHECK(Quantile({3.0, 1.0, 2.0, 4.0}, 0.5) == 2.5);
  CHECK(Quantile({3.0, 1.0, 2.0, 4.0}, 1.0) == 4.0);
  CHECK(Quantile({5.0}, 0.95) == 5.0);
  CHECK(Quantile({0.0, 10.0}, 0.95) == Approx(9.5));
  CHECK(std::isnan(Quantile({}, 0.5)));
}

TEST_CASE("quantile equals type 7 on a fully sorted copy, ties and every q") {
  // Values with many ties (a run's |jerk| series repeats values), shuffled by a fixed LCG.
  std::vector<double> values;
  std::uint64_t x = 12345;
  for (int i = 0; i < 257; ++i) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    values.push_back(static_cast<double>((x >> 33) % 40) * 0.25);
  }
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  for (double q : {0.0, 0.01, 0.25, 0.5, 0.73, 0.95, 0.999, 1.0}) {
    const double h = (sorted.size() - 1) * q;
    const std::size_t lo = static_cast<std::size_t>(std::floor(h));
    const std::size_t hi = std::min(sorted.size() - 1, lo + 1);
    const double expected = sorted[lo] + (h - lo) * (sorted[hi] - sorted[lo]);
    CHECK(Quantile(values, q) == expected);
  }
}

TEST_CASE("an atomic write that fails half-way leaves the old file and no temporary") {
  TempDir tmp("atomic");
  const fs::path file = tmp.path() / "out.txt";
  WriteFileAtomic(file, "old");
  CHECK_THROWS_WITH(WriteFileAtomic(file, std::string(1000, 'x'),
                                    [](const fs::path& temp) {
                                      CHECK(fs::file_size(temp) == 500);
                                      throw std::runtime_error("injected");
                                    }),
                    "injected");
  CHECK(ReadFile(file) == "old");
  CHECK(std::distance(fs::directory_iterator(tmp.path()), fs::directory_iterator()) == 1);
  WriteFileAtomic(file, "new", [](const fs::path&) {});
  CHECK(ReadFile(file) == "new");
  // A folder that does not exist: the message names the file and the reason.
  CHECK_THROWS_WITH(WriteFileAtomic(tmp.path() / "no" / "x.txt", "a"),
                    Catch::Contains("no/x.txt: cannot open for writing: No such file or directory"));
  // Stale temporaries of a killed writer are cleared.
  std::ofstream(TemporaryPrefixFor(file).string() + "7") << "partial";
  RemoveStaleTemporaries(file);
  CHECK(std::distance(fs::directory_iterator(tmp.path()), fs::directory_iterator()) == 1);
}
