// `fasp keys`: the key listing, the Markdown tables of docs/scenarios.md, --update-doc, and a
// scenario naming a shipped vehicle from outside the source tree.
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "sim/scenario/scenario_schema.h"
#include "tests/support/cli_harness.h"
#include "tests/support/files.h"

using fasp::testing::RunFasp;
using fasp::testing::TempDir;

using fasp::testing::ReadFile;

namespace {}  // namespace

TEST_CASE("fasp keys lists every key, --markdown prints the documented tables") {
  auto r = RunFasp("keys");
  REQUIRE(r.status == 0);
  for (const auto& t : fasp::sim::schema::ScenarioTables()) {
    for (const auto& f : t.fields) {
      INFO(t.name + "." + f.key);
      CHECK(r.out.find(t.name + "." + f.key) != std::string::npos);
    }
  }
  r = RunFasp("keys --markdown --table vehicle");
  REQUIRE(r.status == 0);
  CHECK(r.out == "### `[vehicle]`\n\n" + fasp::sim::schema::KeysMarkdown("vehicle"));
  r = RunFasp("keys --table nosuch");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("nosuch") && Catch::Contains("controller"));
}

TEST_CASE("fasp keys --update-doc rewrites stale generated tables and leaves current ones") {
  TempDir dir;
  const std::string doc = ReadFile(std::string(FASP_SOURCE_DIR) + "/docs/scenarios.md");
  auto f = dir.Write("scenarios.md", doc);
  auto r = RunFasp("keys --update-doc " + f.string());
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("up to date"));
  std::string stale = doc;
  const size_t at = stale.find("| `risk` |");
  REQUIRE(at != std::string::npos);
  stale.insert(at, "| `riskk` | stale row |\n");
  f = dir.Write("stale.md", stale);
  r = RunFasp("keys --update-doc " + f.string());
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("updated"));
  CHECK(ReadFile(f) == doc);
}

TEST_CASE("a scenario outside the source tree finds the shipped vehicles by name") {
  TempDir dir;
  auto f = dir.Write("van.toml", R"([scenario]
name = "t"
mode = "aeb"
initial_speed_kph = 60
vehicle = "van"
[friction]
lower = 0.6
upper = 1.0
spatially_uniform = true
)");
  auto r = RunFasp("risk --scenario " + f.string() + " --speed-kph 50 --distance-m 30");
  INFO(r.err);
  CHECK(r.status == 0);
  f = dir.Write("tank.toml", R"([scenario]
name = "t"
mode = "aeb"
initial_speed_kph = 60
vehicle = "tank"
[friction]
lower = 0.6
upper = 1.0
)");
  r = RunFasp("risk --scenario " + f.string() + " --speed-kph 50 --distance-m 30");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("tank.toml:5:11") && Catch::Contains("no vehicle \"tank\""));
}
