// Replays every input kept in fuzz/regressions/ (crashes, hangs and sanitizer reports the
// libFuzzer campaign found, each fixed) through the fuzzer's own body: each must now be
// rejected as bad input or run its short closed loop without throwing.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "fuzz/scenario_fuzz_target.h"
#include "tests/support/files.h"

TEST_CASE("fuzzer regression inputs are rejected as bad input or run cleanly") {
  const std::filesystem::path dir = std::filesystem::path(FASP_SOURCE_DIR) / "fuzz" / "regressions";
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().filename() != "README.md") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  REQUIRE_FALSE(files.empty());
  for (const auto& f : files) {
    INFO(f.filename().string());
    CHECK_NOTHROW(fasp::fuzz::RunScenarioInput(fasp::testing::ReadFile(f)));
  }
}

TEST_CASE("the fuzzer body accepts the shipped scenarios and rejects garbage") {
  const std::filesystem::path dir = std::filesystem::path(FASP_SOURCE_DIR) / "assets" / "scenarios";
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    INFO(e.path().filename().string());
    CHECK(fasp::fuzz::RunScenarioInput(fasp::testing::ReadFile(e.path())));
  }
  CHECK_FALSE(fasp::fuzz::RunScenarioInput("[scenario]\nname = 1\n"));
  CHECK_FALSE(fasp::fuzz::RunScenarioInput(std::string("\0\xff[[", 4)));
}
