// fasp misclass end to end: a file without live alternatives is exit 2; a small study writes
// its table, JSON and figure, the same rows for any --jobs, and the mixture planner's rows are
// safer than the stated planner's on the shipped 20 % ice file.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/app/cli_harness.h"

using fasp::testing::ReadAll;
using fasp::testing::RunFasp;
using fasp::testing::TempDir;

namespace {
std::string Shipped(const std::string& name) {
  return std::string(FASP_SOURCE_DIR) + "/assets/misclassification/" + name;
}
}  // namespace

TEST_CASE("fasp misclass: a file without alternatives is exit 2, a small study writes its files") {
  TempDir dir;
  const auto none = RunFasp("misclass --scenario " + fasp::testing::Asset("aeb_damp_asphalt.toml") + " --runs 2 --out " +
                            (dir.path() / "a").string());
  CHECK(none.status == 2);
  CHECK_THAT(none.err, Catch::Contains("no [[friction.alternatives]] of nonzero probability"));
  const std::string common = "misclass --scenario " + Shipped("ice20_behind_damp.toml") + " --runs 60 --risks 0.1 ";
  const auto one = RunFasp(common + "--jobs 1 --out " + (dir.path() / "j1").string());
  REQUIRE(one.status == 0);
  const auto two = RunFasp(common + "--jobs 2 --out " + (dir.path() / "j2").string());
  REQUIRE(two.status == 0);
  CHECK(ReadAll(dir.path() / "j1" / "misclass.json") == ReadAll(dir.path() / "j2" / "misclass.json"));
  CHECK(std::filesystem::file_size(dir.path() / "j1" / "class_posterior.png") > 10000);
  const auto rows = nlohmann::json::parse(ReadAll(dir.path() / "j1" / "misclass.json"));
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
