// `fasp calibrate --random-roads`: the generated roads are written where the table says and
// rerun as a suite give the same table; the option is refused with a suite folder or out of
// range (exit 2).
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <vector>

#include "tests/app/cli_harness.h"

namespace {

using fasp::testing::ReadAll;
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
  for (const auto& e : std::filesystem::directory_iterator(a / "roads")) files += e.path().extension() == ".toml";
  CHECK(files == 2);
  const std::string table = ReadAll(a / "calibration.csv");
  CHECK(std::count(table.begin(), table.end(), '\n') == 1 + 2 * 4);  // header + 2 roads x 4 risks
  // The written files are the suite: rerun from them, the table is the same bytes.
  r = RunFasp("calibrate --suite " + (a / "roads").string() + " --runs 3 --jobs 1 --out " + b.string());
  REQUIRE(r.status == 0);
  CHECK(ReadAll(b / "calibration.csv") == table);
}

TEST_CASE("fasp calibrate --random-roads refuses a suite folder and a count out of range", "[app][random_roads]") {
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

TEST_CASE("fasp calibrate --resume takes finished rows from disk and refuses another batch's", "[app][resume]") {
  TempDir dir;
  const auto a = dir.path() / "a";
  const auto b = dir.path() / "b";
  auto r = RunFasp("calibrate --random-roads 2 --road-seed 3 --runs 4 --jobs 2 --out " + a.string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  // b: the first road finished, the second never started (as after an interruption there).
  r = RunFasp("calibrate --random-roads 2 --road-seed 3 --runs 4 --jobs 2 --out " + b.string());
  REQUIRE(r.status == 0);
  std::vector<std::filesystem::path> roads;
  for (const auto& e : std::filesystem::directory_iterator(b)) {
    if (e.is_directory() && e.path().filename() != "roads") roads.push_back(e.path());
  }
  std::sort(roads.begin(), roads.end());
  REQUIRE(roads.size() == 2);
  const std::filesystem::path first = roads[0], second = roads[1];
  std::filesystem::remove_all(second);
  std::filesystem::remove(b / "calibration.csv");
  const std::string first_timing = ReadAll(first / "risk-1" / "timing.json");
  r = RunFasp("calibrate --random-roads 2 --road-seed 3 --runs 4 --jobs 1 --out " + b.string() + " --resume");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(ReadAll(b / "calibration.csv") == ReadAll(a / "calibration.csv"));
  CHECK(ReadAll(second / "risk-10" / "runs.csv") == ReadAll(a / second.filename() / "risk-10" / "runs.csv"));
  CHECK(ReadAll(first / "risk-1" / "timing.json") == first_timing);  // taken as it was, not rerun
  // Another seed or braking model over the same folder: refused, nothing written.
  r = RunFasp("calibrate --random-roads 2 --road-seed 3 --runs 4 --seed 9 --out " + b.string() + " --resume");
  CHECK(r.status == 2);
  CHECK(r.err.find("another seed") != std::string::npos);
  r = RunFasp("calibrate --random-roads 2 --road-seed 3 --runs 4 --braking-model abs --out " + b.string() +
              " --resume");
  CHECK(r.status == 2);
  CHECK(r.err.find("parameter set") != std::string::npos);
  CHECK(ReadAll(b / "calibration.csv") == ReadAll(a / "calibration.csv"));
  // A finished row whose file does not read back is bad input too (exit 2, the file named).
  { std::ofstream(first / "risk-5" / "summary.json") << "{\"runs\": "; }
  r = RunFasp("calibrate --random-roads 2 --road-seed 3 --runs 4 --out " + b.string() + " --resume");
  CHECK(r.status == 2);
  CHECK(r.err.find("risk-5/summary.json") != std::string::npos);
}
