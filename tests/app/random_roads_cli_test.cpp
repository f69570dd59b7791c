// `fasp calibrate --random-roads`: the generated roads are written where the table says and
// rerun as a suite give the same table; the option is refused with a suite folder or out of
// range (exit 2).
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include <catch2/catch.hpp>

#include "tests/support/cli_harness.h"

namespace {

using fasp::testing::ReadFile;
using fasp::testing::RunFasp;
using fasp::testing::TempDir;

TEST_CASE("fasp calibrate --random-roads writes its roads and runs them as a suite", "[app][random_roads]") {
  TempDir dir;
  const auto a = dir.path() / "a";
  const auto b = dir.path() / "b";
  auto r = RunFasp("calibrate --random-roads 2 --road-seed 5 --runs 3 --jobs 2 --out " + a.string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(a / "roads"))
    files += e.path().extension() == ".toml";
  CHECK(files == 2);
  const std::string table = ReadFile(a / "calibration.csv");
  CHECK(std::count(table.begin(), table.end(), '\n') == 1 + 2 * 4);  // header + 2 roads x 4 risks
  // The written files are the suite: rerun from them, the table is the same bytes.
  r = RunFasp("calibrate --suite " + (a / "roads").string() + " --runs 3 --jobs 1 --out " + b.string());
  REQUIRE(r.status == 0);
  CHECK(ReadFile(b / "calibration.csv") == table);
}

TEST_CASE("fasp calibrate --random-roads refuses a suite folder and a count out of range",
          "[app][random_roads]") {
  TempDir dir;
  auto r = RunFasp("calibrate --random-roads 2 --suite " + dir.path().string() + " --out " +
                   (dir.path() / "o").string());
  CHECK(r.status == 2);
  CHECK(r.err.find("excludes") != std::string::npos);
  r = RunFasp("calibrate --random-roads 0 --out " + (dir.path() / "o").string());
  CHECK(r.status == 2);
  CHECK(r.err.find("--random-roads") != std::string::npos);
  CHECK(!std::filesystem::exists(dir.path() / "o"));
}

}  // namespace

TEST_CASE("fasp calibrate --resume continues an interrupted suite to the bytes of an uninterrupted one",
          "[app][resume]") {
  TempDir dir;
  const auto a = dir.path() / "a";
  const auto b = dir.path() / "b";
  const std::string roads = "calibrate --random-roads 2 --road-seed 3 ";
  auto r = RunFasp(roads + "--runs 6 --jobs 1 --out " + a.string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_FALSE(std::filesystem::exists(a / "calibration.resume.json"));  // removed at the end
  // b: an older, complete suite at another run count, then this one interrupted (Ctrl-C) at
  // its 15th run: two rows of the first road finished, the third has a checkpoint, the rest
  // still hold the older suite's files (which must not be taken).
  REQUIRE(RunFasp(roads + "--runs 4 --jobs 2 --out " + b.string()).status == 0);
  ::setenv("FASP_TEST_INTERRUPT_AT_RUN", "15", 1);
  r = RunFasp(roads + "--runs 6 --jobs 1 --out " + b.string());
  ::unsetenv("FASP_TEST_INTERRUPT_AT_RUN");
  REQUIRE(r.status == 130);
  CHECK(r.err.find("--resume") != std::string::npos);
  REQUIRE(std::filesystem::exists(b / "calibration.resume.json"));
  // Another seed cannot continue it; a corrupt finished row is named (both exit 2).
  r = RunFasp(roads + "--runs 6 --seed 9 --out " + b.string() + " --resume");
  CHECK(r.status == 2);
  CHECK(r.err.find("another command or build") != std::string::npos);
  std::vector<std::filesystem::path> dirs;
  for (const auto& e : std::filesystem::directory_iterator(b))
    if (e.is_directory() && e.path().filename() != "roads") dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  REQUIRE(dirs.size() == 2);
  const std::filesystem::path row = dirs[0] / "risk-1";
  const std::string good = ReadFile(row / "summary.json"), timing = ReadFile(row / "timing.json");
  { std::ofstream(row / "summary.json") << "{\"runs\": "; }
  r = RunFasp(roads + "--runs 6 --out " + b.string() + " --resume");
  CHECK(r.status == 2);
  CHECK(r.err.find("risk-1/summary.json") != std::string::npos);
  { std::ofstream(row / "summary.json") << good; }
  // The same command with --resume: every results file is the uninterrupted run's.
  r = RunFasp(roads + "--runs 6 --jobs 2 --out " + b.string() + " --resume");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(ReadFile(b / "calibration.csv") == ReadFile(a / "calibration.csv"));
  for (const auto& d : dirs) {
    for (const char* risk : {"risk-1", "risk-5", "risk-10", "risk-30"}) {
      INFO(d.filename().string() << "/" << risk);
      CHECK(ReadFile(d / risk / "runs.csv") == ReadFile(a / d.filename() / risk / "runs.csv"));
      CHECK(ReadFile(d / risk / "summary.json") == ReadFile(a / d.filename() / risk / "summary.json"));
    }
  }
  CHECK(ReadFile(row / "timing.json") == timing);  // a finished row is taken, not rerun
  CHECK_FALSE(std::filesystem::exists(b / "calibration.resume.json"));
  // Nothing left to resume.
  r = RunFasp(roads + "--runs 6 --out " + b.string() + " --resume");
  CHECK(r.status == 2);
  CHECK(r.err.find("no interrupted fasp calibrate") != std::string::npos);
}
