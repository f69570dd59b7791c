// fasp falsify and fasp rare-event end to end: bad input is exit 2 with the key; a small
// search writes its files, the same bytes for any --jobs, and each worst road's file repeats
// its verification under fasp mc.
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "tests/support/cli_harness.h"

using fasp::testing::ReadFile;
using fasp::testing::RunFasp;
using fasp::testing::TempDir;

namespace {

// Two free parameters and a risk at which 50 verification runs expect 15 hits (plain MC).
const char* kSpace = R"([space]
name = "tiny"
mode = "aeb"

[parameters]
risk = 0.3
initial_speed_kph = [40, 70]
length_scale_m = { range = [5, 50], scale = "log" }
)";

std::string Falsify(const std::string& space, const std::string& out, const std::string& extra) {
  return "falsify --space " + space + " --out " + out + " " + extra;
}

}  // namespace

TEST_CASE("fasp falsify: bad input is exit 2 naming the option or the key") {
  TempDir dir;
  const std::string space = dir.Write("space.toml", kSpace).string();
  const std::string out = (dir.path() / "out").string();
  struct Case {
    const char* what;
    std::string args;
    std::vector<std::string> expect;
  };
  const std::string empty_range =
      dir.Write("empty.toml", std::string(kSpace) + "lower = [0.7, 0.3]\n").string();
  const std::string unknown_key =
      dir.Write("unknown.toml", std::string(kSpace) + "speed = [40, 70]\n").string();
  const std::vector<Case> cases = {
      {"unknown method", Falsify(space, out, "--method cma"), {"--method", "cma"}},
      {"budget 0", Falsify(space, out, "--budget 0"), {"--budget", "0"}},
      {"budget below one candidate",
       Falsify(space, out, "--budget 50 --runs-per-candidate 100"),
       {"--budget 50", "--runs-per-candidate 100"}},
      {"empty range",
       Falsify(empty_range, out, ""),
       {"empty.toml:9:9", "parameters.lower", "empty range [0.7, 0.3]"}},
      {"unknown key", Falsify(unknown_key, out, ""), {"unknown.toml:9:1", "parameters.speed", "unknown key"}},
      {"missing space file",
       Falsify((dir.path() / "none.toml").string(), out, ""),
       {"none.toml", "no such file"}},
      {"elite fraction 0.9", Falsify(space, out, "--elite-fraction 0.9"), {"--elite-fraction", "0.9"}},
  };
  for (const Case& c : cases) {
    SECTION(c.what) {
      const auto r = RunFasp(c.args);
      INFO(r.err);
      CHECK(r.status == 2);
      for (const std::string& e : c.expect) CHECK(r.err.find(e) != std::string::npos);
      CHECK_FALSE(std::filesystem::exists(dir.path() / "out" / "falsify.json"));
    }
  }
}

TEST_CASE("fasp rare-event: bad input is exit 2 naming the option") {
  TempDir dir;
  const std::string scenario = dir.Write("s.toml", fasp::testing::TinyRiskBatch()).string();
  const std::string out = (dir.path() / "out").string();
  const std::vector<std::pair<std::string, std::string>> cases = {{"--method subset", "--method"},
                                                                  {"--runs 0", "--runs"},
                                                                  {"--level-runs 0", "--level-runs"},
                                                                  {"--windows 0", "--windows"},
                                                                  {"--risk 1.5", "--risk"}};
  for (const auto& [args, key] : cases) {
    SECTION(args) {
      const auto r = RunFasp("rare-event --scenario " + scenario + " --out " + out + " " + args);
      INFO(r.err);
      CHECK(r.status == 2);
      CHECK(r.err.find(key) != std::string::npos);
    }
  }
}

TEST_CASE("fasp falsify writes the same files for any --jobs, and fasp mc repeats each verification") {
  TempDir dir;
  const std::string space = dir.Write("space.toml", kSpace).string();
  const std::string args =
      "--budget 80 --runs-per-candidate 10 --population 4 --top 2 --verify-runs 50 --compare";
  const auto one = RunFasp(Falsify(space, (dir.path() / "j1").string(), args + " --jobs 1"));
  INFO(one.err);
  REQUIRE(one.status == 0);
  const auto two = RunFasp(Falsify(space, (dir.path() / "j2").string(), args + " --jobs 2"));
  REQUIRE(two.status == 0);
  const nlohmann::json j = nlohmann::json::parse(ReadFile(dir.path() / "j1" / "falsify.json"));
  REQUIRE(j["worst"].size() == 2);
  REQUIRE(j["searches"].size() == 2);
  CHECK(j["searches"][0]["method"] == "ce");
  CHECK(j["searches"][1]["method"] == "random");
  CHECK(j["searches"][0]["runs"] == 80);
  std::vector<std::string> files = {"falsify.json", "search.csv"};
  for (const auto& w : j["worst"]) files.push_back(w["file"].get<std::string>());
  for (const std::string& f : files) {
    INFO(f);
    CHECK(ReadFile(dir.path() / "j1" / f) == ReadFile(dir.path() / "j2" / f));
  }
  CHECK(std::filesystem::file_size(dir.path() / "j1" / "search.png") > 10000);
  // search.csv: a header and one line per candidate of both searches.
  const std::string csv = ReadFile(dir.path() / "j1" / "search.csv");
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 1 + 8 + 8);
  // Each worst road's file: its header says the verified rate; fasp mc on it gives the same hits.
  for (const auto& w : j["worst"]) {
    const std::string file = (dir.path() / "j1" / w["file"].get<std::string>()).string();
    INFO(file);
    CHECK(w["verified"]["method"] == "mc");
    CHECK(w["verified"]["runs"] == 50);
    CHECK(ReadFile(file).find("# Verified: hit rate") != std::string::npos);
    const std::string mc_out = (dir.path() / ("mc" + std::to_string(w["rank"].get<int>()))).string();
    const auto mc = RunFasp("mc --scenario " + file + " --out " + mc_out + " --json");
    INFO(mc.err);
    REQUIRE(mc.status == 0);
    const nlohmann::json s = nlohmann::json::parse(ReadFile(std::filesystem::path(mc_out) / "summary.json"));
    CHECK(s["runs"] == 50);
    CHECK(s["hits"] == w["verified"]["estimate"]["hits"]);
  }
}
