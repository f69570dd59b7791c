// `fasp rare-event` end to end: the output files and their fields, a risk list's table,
// bad input (exit 2 with the option), and the report's "Risk at low levels" section built
// from the command's folder.
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "tests/support/cli_harness.h"

using fasp::testing::Asset;
using fasp::testing::ReadFile;
using fasp::testing::RunFasp;
using fasp::testing::TempDir;

TEST_CASE(
    "fasp rare-event writes rare_event.json and runs.csv with the estimate, its interval and the weights") {
  TempDir dir;
  const std::string out = (dir.path() / "re").string();
  auto r = RunFasp("rare-event --scenario " + Asset("aeb_damp_asphalt.toml") + " --risk 1e-3 --runs 200 " +
                   "--level-runs 150 --seed 4 --jobs 2 --out " + out);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("hit probability") != std::string::npos);
  const auto j = nlohmann::json::parse(ReadFile(out + "/rare_event.json"));
  for (const char* k :
       {"risk", "hit_probability", "ci95", "relative_error", "runs", "effective_sample_size", "method"}) {
    CHECK(j.contains(k));
  }
  CHECK(j["risk"].get<double>() == 1e-3);
  CHECK(j["method"] == "ce-is");
  const double p = j["hit_probability"].get<double>();
  CHECK(j["ci95"][0].get<double>() <= p);
  CHECK(p <= j["ci95"][1].get<double>());
  // runs.csv: one line per run of every stage, the final stage's weights below 1/λ = 20.
  const std::string csv = ReadFile(out + "/runs.csv");
  CHECK(csv.rfind("stage,run_index,seed,status,hit,friction_event,margin_J_per_kg,log_weight,weight\n", 0) ==
        0);
  long lines = 0, final_lines = 0;
  for (std::size_t at = csv.find('\n') + 1; at < csv.size(); at = csv.find('\n', at) + 1) {
    ++lines;
    if (csv.compare(at, 6, "final,") == 0) ++final_lines;
  }
  CHECK(lines == j["runs"].get<long>());
  CHECK(final_lines == 200);
}

TEST_CASE("fasp rare-event --risk LIST writes one folder per risk and a table, and the report shows them") {
  TempDir dir;
  const std::string run = (dir.path() / "run").string();
  // A report needs a table: a small batch beside the estimates.
  REQUIRE(RunFasp("mc --scenario " + Asset("table1_aeb_risk.toml") + " --runs 2 --out " + run).status == 0);
  std::filesystem::create_directories(run + "/rare_event");
  const std::string out = run + "/rare_event/road";
  auto r = RunFasp("rare-event --scenario " + Asset("aeb_damp_asphalt.toml") +
                   " --risk 1e-2,1e-4 --runs 100 " + "--level-runs 60 --method ce-is --out " + out);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(std::filesystem::exists(out + "/risk-1e-02/rare_event.json"));
  CHECK(std::filesystem::exists(out + "/risk-1e-04/runs.csv"));
  const auto table = nlohmann::json::parse(ReadFile(out + "/table.json"));
  REQUIRE(table["rows"].size() == 2);
  CHECK(table["rows"][1]["risk"].get<double>() == 1e-4);
  CHECK(ReadFile(out + "/table.csv").find("\"risk 1e-04\",0.0001,ce-is,") != std::string::npos);
  // A falsify folder beside the estimates: its worst roads join the section.
  std::filesystem::create_directories(run + "/falsify/worst");
  std::ofstream(run + "/falsify/worst/w1.toml") << "# a worst road\n";
  std::ofstream(run + "/falsify/falsify.json")
      << R"({"worst": [{"rank": 1, "file": "worst/w1.toml", "description": "AEB, a planted road",
           "search": {"runs": 100, "hits": 7}, "verified": {"method": "mc", "runs": 2000, "risk": 0.05,
           "hit_rate": 0.041, "ci95": [0.033, 0.05], "hit_over_risk": 0.82, "verdict": "within"}}]})";
  auto rep = RunFasp("report --in " + run + " --out " + (dir.path() / "report").string());
  INFO(rep.err);
  REQUIRE(rep.status == 0);
  const std::string html = ReadFile(dir.path() / "report" / "index.html");
  CHECK(html.find("<section id=\"low-risk\"><h2>Risk at low levels</h2>") != std::string::npos);
  CHECK(html.find("estimates hold</span>") != std::string::npos);
  CHECK(std::filesystem::exists(dir.path() / "report" / "rare_event" / "road" / "table.json"));
  CHECK(html.find("Worst roads found by the search") != std::string::npos);
  CHECK(html.find("AEB, a planted road</a>") != std::string::npos);
  CHECK(std::filesystem::exists(dir.path() / "report" / "falsify" / "worst" / "w1.toml"));
}

TEST_CASE("fasp rare-event: bad input exits 2 with the option") {
  TempDir dir;
  const std::string base = "rare-event --scenario " + Asset("aeb_damp_asphalt.toml") + " --out ";
  auto method = RunFasp(base + (dir.path() / "a").string() + " --method splitting");
  CHECK(method.status == 2);
  CHECK(method.err.find("--method") != std::string::npos);
  auto risk = RunFasp(base + (dir.path() / "b").string() + " --risk 1e-3,2");
  CHECK(risk.status == 2);
  CHECK(risk.err.find("risk") != std::string::npos);
  auto runs = RunFasp(base + (dir.path() / "c").string() + " --runs 0");
  CHECK(runs.status == 2);
  CHECK(runs.err.find("--runs") != std::string::npos);
  auto out = RunFasp(base + (dir.path() / "no" / "such" / "dir").string());
  CHECK(out.status == 2);
}
