// `fasp mc` under mpirun (issue 16 §1): 1, 2 and 3 ranks with --jobs 1 and 2 give
// byte-identical results files to one process with --jobs 1; a rank that dies ends the
// job with a message naming the checkpoint, which --resume completes byte-identically.
// Built and registered (CTest label `mpi`) only when fasp is built with MPI.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>

#include "tests/app/cli_harness.h"

using fasp::testing::CommandResult;
using fasp::testing::ReadAll;
using fasp::testing::RunFasp;
using fasp::testing::TempDir;

namespace {

const std::string kSweep = R"([scenario]
name = "mpi sweep"
mode = "aeb"
initial_speed_kph = 60

[friction]
lower = 0.6
upper = 1.0
spatially_uniform = true

[controller]
risk = 0.2

[[sweep]]
key = "controller.risk"
values = [0.1, 0.5]
labels = ["risk 10 %", "risk 50 %"]
)";

const char* kResultsFiles[] = {"table.json",           "table.csv",           "scenario.toml",
                               "risk-10/runs.csv",     "risk-10/summary.json", "risk-50/runs.csv",
                               "risk-50/summary.json"};

// mpirun with the flags a container needs (root, more ranks than cores).
CommandResult MpiRun(int ranks, const std::string& args, const std::string& env = "") {
  const std::string cmd = env + " " MPIEXEC " --oversubscribe --allow-run-as-root -n " + std::to_string(ranks) + " " +
                          FASP_BINARY + " " + args;
  const std::filesystem::path out = std::filesystem::temp_directory_path() / ("fasp-mpi-out-" + std::to_string(::getpid()));
  const std::filesystem::path err = std::filesystem::temp_directory_path() / ("fasp-mpi-err-" + std::to_string(::getpid()));
  const int raw = std::system((cmd + " >" + out.string() + " 2>" + err.string()).c_str());
  CommandResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.out = ReadAll(out);
  r.err = ReadAll(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace

TEST_CASE("mpirun -n 1/2/3 with --jobs 1/2: results byte-identical to one process with --jobs 1") {
  TempDir dir;
  const auto f = dir.Write("sweep.toml", kSweep);
  const auto p = [&](const std::string& name) { return (dir.path() / name).string(); };
  const std::string common = "mc --scenario " + f.string() + " --runs 9 --seed 6";
  auto ref = RunFasp(common + " --jobs 1 --out " + p("ref"));
  REQUIRE(ref.status == 0);
  for (auto [ranks, jobs] : {std::pair{1, 1}, {2, 1}, {3, 1}, {2, 2}}) {
    const std::string name = "n" + std::to_string(ranks) + "j" + std::to_string(jobs);
    auto r = MpiRun(ranks, common + " --jobs " + std::to_string(jobs) + " --out " + p(name));
    INFO(name << "\n" << r.err);
    REQUIRE(r.status == 0);
    for (const char* file : kResultsFiles) {
      INFO(file);
      CHECK(ReadAll(dir.path() / name / file) == ReadAll(dir.path() / "ref" / file));
    }
    // Printed once (by rank 0), with the table.
    CHECK(r.out.find("risk 50 %") == r.out.rfind("risk 50 %"));
    if (ranks > 1) CHECK(ReadAll(dir.path() / name / "risk-10" / "timing.json").find("\"ranks\": " + std::to_string(ranks)) != std::string::npos);
  }
}

TEST_CASE("under mpirun a rank that dies ends the job with a message; --resume completes it identically") {
  TempDir dir;
  std::string one = kSweep.substr(0, kSweep.find("[[sweep]]"));
  const auto f = dir.Write("one.toml", one);
  const auto p = [&](const std::string& name) { return (dir.path() / name).string(); };
  const std::string common = "mc --scenario " + f.string() + " --runs 30 --seed 8 --jobs 1";
  REQUIRE(RunFasp(common + " --out " + p("ref")).status == 0);
  // Rank 1 kills itself (SIGKILL) when it is about to start run 20.
  auto r = MpiRun(2, common + " --out " + p("killed"), "FASP_TEST_KILL_RANK=1 FASP_TEST_KILL_AT_RUN=20");
  INFO(r.err);
  CHECK(r.status != 0);
  CHECK(r.err.find("rank 1") != std::string::npos);
  CHECK(r.err.find("--resume") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir.path() / "killed" / "runs.csv"));
  const auto partial = dir.path() / "killed" / "runs.partial.csv";
  if (std::filesystem::exists(partial)) CHECK(ReadAll(partial).rfind("checkpoint v2,", 0) == 0);
  auto resumed = MpiRun(2, common + " --resume --out " + p("killed"));
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  CHECK(ReadAll(dir.path() / "killed" / "runs.csv") == ReadAll(dir.path() / "ref" / "runs.csv"));
  CHECK(ReadAll(dir.path() / "killed" / "summary.json") == ReadAll(dir.path() / "ref" / "summary.json"));
}

TEST_CASE("under mpirun a checkpoint of another batch is refused with exit 2 on every rank") {
  TempDir dir;
  std::string one = kSweep.substr(0, kSweep.find("[[sweep]]"));
  const auto f = dir.Write("one.toml", one);
  std::filesystem::create_directories(dir.path() / "o");
  dir.Write("o/runs.partial.csv", "checkpoint v2,scenario_hash=0,seed=1,runs=3\n");
  auto r = MpiRun(2, "mc --scenario " + f.string() + " --runs 4 --resume --out " + (dir.path() / "o").string());
  CHECK(r.status == 2);
  CHECK(r.err.find("checkpoint belongs to another batch") != std::string::npos);
}
