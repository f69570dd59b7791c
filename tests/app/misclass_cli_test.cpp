// fasp misclass end to end: a file without live alternatives is exit 2; a small study writes
// its table, JSON and figure, and the mixture planner's rows are safer than the stated
// planner's on the shipped 20 % ice file (the rows' independence of --jobs: tests/sim).
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "tests/support/cli_harness.h"

using fasp::testing::ReadFile;
using fasp::testing::RunFasp;
using fasp::testing::TempDir;

namespace {
std::string Shipped(const std::string& name) {
  return std::string(FASP_SOURCE_DIR) + "/assets/misclassification/" + name;
}
}  // namespace

TEST_CASE("fasp misclass: a file without alternatives is exit 2, a small study writes its files") {
  TempDir dir;
  const auto none = RunFasp("misclass --scenario " + fasp::testing::Asset("aeb_damp_asphalt.toml") +
                            " --runs 2 --out " + (dir.path() / "a").string());
  CHECK(none.status == 2);
  CHECK_THAT(none.err, Catch::Contains("no [[friction.alternatives]] of nonzero probability"));
  const auto run =
      RunFasp("misclass --scenario " + Shipped("ice20_behind_damp.toml") +
              " --runs 16 --risks 0.1 --figure-runs 1 --jobs 2 --out " + (dir.path() / "j2").string());
  REQUIRE(run.status == 0);
  CHECK(std::filesystem::file_size(dir.path() / "j2" / "class_posterior.png") > 10000);
  CHECK_THAT(ReadFile(dir.path() / "j2" / "misclass.md"), Catch::Contains("| mixture | on, 40 km/h | 16 |"));
  const auto rows = nlohmann::json::parse(ReadFile(dir.path() / "j2" / "misclass.json"));
  REQUIRE(rows.size() == 8);  // 2 roads x 1 risk x 2 estimation x 2 planners
  for (std::size_t i = 0; i + 1 < rows.size(); i += 2) {
    INFO("row " << i);
    REQUIRE(rows[i]["prior_model"] == "stated");
    REQUIRE(rows[i + 1]["prior_model"] == "mixture");
    // Every ice run hits under the stated planner; the mixture planner stops some of them.
    CHECK(rows[i]["misclassified_hits"] == rows[i]["misclassified_runs"]);
    CHECK(rows[i + 1]["misclassified_hits"].get<int>() < rows[i + 1]["misclassified_runs"].get<int>());
    CHECK(rows[i + 1]["hits"].get<int>() < rows[i]["hits"].get<int>());
  }
}
