// `fasp mc` and `fasp calibrate` under mpirun: 1, 2 and 3 ranks with --jobs 1
// and 2 give byte-identical results files to one process with --jobs 1; a rank that dies
// ends the job with a message naming the checkpoint, which --resume completes
// byte-identically; refusals end every rank with exit 2; a binary whose MPI_Comm_rank is
// another library's stand-in is stopped in dist::Init. Built and registered (CTest label
// `mpi`) only when fasp is built with MPI. mpirun runs with --oversubscribe (more ranks
// than cores) and --allow-run-as-root (containers).
#include <cstdlib>
#include <filesystem>
#include <utility>

#include <catch2/catch.hpp>

#include "tests/support/cli_harness.h"

using fasp::testing::Asset;
using fasp::testing::CommandResult;
using fasp::testing::kTinyRiskSweep;
using fasp::testing::kTinyRiskSweepFiles;
using fasp::testing::ReadFile;
using fasp::testing::RunFasp;
using fasp::testing::TempDir;
using fasp::testing::TinyRiskBatch;

namespace {

CommandResult MpiRun(const TempDir& dir, int ranks, const std::string& args, const std::string& env = "") {
  static int n = 0;
  const std::filesystem::path out = dir.path() / ("mpi-out-" + std::to_string(n));
  const std::filesystem::path err = dir.path() / ("mpi-err-" + std::to_string(n++));
  std::string sanitizer_env;
#ifdef __SANITIZE_ADDRESS__
  // Under `make sanitize`: full malloc stacks, so that scripts/lsan.supp's Open MPI entries
  // match through its uninstrumented libraries (their frames have no frame pointers, and the
  // leaks of components that MPI_Finalize dlclose()s have no module name of their own), and
  // Mesa's softpipe instead of llvmpipe: llvmpipe registers the unwind tables of the code it
  // compiles (__register_frame), and GCC 12's unwinder then allocates while it holds its
  // lock, which an unwinding malloc re-enters, so a rank that draws a figure (calibrate's
  // rank 0) would wait on itself for ever. DEVELOPERS.md "Sanitizers".
  sanitizer_env =
      "LSAN_OPTIONS=\"${LSAN_OPTIONS:+$LSAN_OPTIONS:}fast_unwind_on_malloc=0\" GALLIUM_DRIVER=softpipe ";
#endif
  const std::string cmd = sanitizer_env + env + " " MPIEXEC " --oversubscribe --allow-run-as-root -n " +
                          std::to_string(ranks) + " " + FASP_BINARY + " " + args + " >" + out.string() +
                          " 2>" + err.string();
  const int raw = std::system(cmd.c_str());
  CommandResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.out = ReadFile(out);
  r.err = ReadFile(err);
  return r;
}

}  // namespace

TEST_CASE("mpirun -n 1/2/3 with --jobs 1/2: results byte-identical to one process with --jobs 1") {
  TempDir dir;
  const auto f = dir.Write("sweep.toml", kTinyRiskSweep);
  const auto p = [&](const std::string& name) { return (dir.path() / name).string(); };
  const std::string common = "mc --scenario " + f.string() + " --runs 9 --seed 6";
  auto ref = RunFasp(common + " --jobs 1 --out " + p("ref"));
  REQUIRE(ref.status == 0);
  for (auto [ranks, jobs] : {std::pair{1, 1}, {1, 2}, {2, 1}, {2, 2}, {3, 1}, {3, 2}}) {
    const std::string name = "n" + std::to_string(ranks) + "j" + std::to_string(jobs);
    auto r = MpiRun(dir, ranks, common + " --jobs " + std::to_string(jobs) + " --out " + p(name));
    INFO(name << "\n" << r.err);
    REQUIRE(r.status == 0);
    for (const char* file : kTinyRiskSweepFiles) {
      INFO(file);
      const std::string want = ReadFile(dir.path() / "ref" / file);
      REQUIRE_FALSE(want.empty());
      CHECK(ReadFile(dir.path() / name / file) == want);
    }
    // Printed once (by rank 0), with the table; the timing says how it ran.
    CHECK(r.out.find("risk 50 %") != std::string::npos);
    CHECK(r.out.find("risk 50 %") == r.out.rfind("risk 50 %"));
    const std::string timing = ReadFile(dir.path() / name / "risk-10" / "timing.json");
    CHECK(timing.find("\"jobs\": " + std::to_string(jobs)) != std::string::npos);
    if (ranks > 1) CHECK(timing.find("\"ranks\": " + std::to_string(ranks)) != std::string::npos);
  }
}

TEST_CASE(
    "under mpirun a rank that dies ends the job with a message, the checkpoint survives and --resume "
    "completes it identically") {
  TempDir dir;
  const auto f = dir.Write("one.toml", TinyRiskBatch());
  const auto p = [&](const std::string& name) { return (dir.path() / name).string(); };
  // 100 runs: far more than rank 0 can finish alone before rank 1 has asked for work, even
  // when the ranks start apart on a loaded machine.
  const std::string common = "mc --scenario " + f.string() + " --runs 100 --seed 8 --jobs 1";
  REQUIRE(RunFasp(common + " --out " + p("ref")).status == 0);
  // Rank 1 kills itself (SIGKILL) before its first run, once a checkpoint exists (cmd_mc.cpp).
  auto r = MpiRun(dir, 2, common + " --out " + p("killed"), "FASP_TEST_KILL_RANK=1 FASP_TEST_KILL_AT_RUN=0");
  INFO(r.err);
  CHECK(r.status != 0);
  CHECK(r.err.find("rank 1") != std::string::npos);
  CHECK(r.err.find("ended by the MPI launcher") != std::string::npos);
  CHECK(r.err.find("rerun the same command with --resume") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir.path() / "killed" / "runs.csv"));
  const std::string partial = ReadFile(dir.path() / "killed" / "runs.partial.csv");
  REQUIRE(partial.rfind("checkpoint v4,", 0) == 0);
  CHECK(partial.find("\n0,") != std::string::npos);  // holds finished runs
  auto resumed = MpiRun(dir, 2, common + " --resume --out " + p("killed"));
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  CHECK(ReadFile(dir.path() / "killed" / "runs.csv") == ReadFile(dir.path() / "ref" / "runs.csv"));
  CHECK(ReadFile(dir.path() / "killed" / "summary.json") == ReadFile(dir.path() / "ref" / "summary.json"));
  CHECK(ReadFile(dir.path() / "killed" / "timing.json").find("\"runs_resumed\": 0") == std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir.path() / "killed" / "runs.partial.csv"));
}

TEST_CASE("under mpirun refusals end every rank with exit 2 and one message") {
  TempDir dir;
  const auto f = dir.Write("one.toml", TinyRiskBatch());
  std::filesystem::create_directories(dir.path() / "o");
  dir.Write("o/runs.partial.csv", "checkpoint v4,scenario_hash=0,seed=1,runs=3\n");
  auto r = MpiRun(dir, 2,
                  "mc --scenario " + f.string() + " --runs 4 --resume --out " + (dir.path() / "o").string());
  CHECK(r.status == 2);
  CHECK(r.err.find("checkpoint belongs to another batch") != std::string::npos);

  // Bad input that every rank meets: said once, by rank 0.
  r = MpiRun(dir, 2,
             "mc --scenario " + (dir.path() / "missing.toml").string() + " --runs 4 --out " +
                 (dir.path() / "o2").string());
  CHECK(r.status == 2);
  CHECK(r.err.find("missing.toml") != std::string::npos);
  CHECK(r.err.find("missing.toml") == r.err.rfind("missing.toml"));

  // Commands that do not distribute.
  r = MpiRun(dir, 2, "merge " + (dir.path() / "o").string() + " --out " + (dir.path() / "o3").string());
  CHECK(r.status == 2);
  CHECK(r.err.find("fasp merge does not distribute over MPI ranks") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir.path() / "o3"));
}

TEST_CASE("mpirun -n 2 fasp calibrate writes the same calibration table as one process") {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "suite");
  dir.Write("suite/road.toml", kTinyRiskSweep);
  const std::string common = "calibrate --suite " + (dir.path() / "suite").string() + " --runs 6 --seed 3";
  REQUIRE(RunFasp(common + " --jobs 1 --out " + (dir.path() / "ref").string()).status == 0);
  auto r = MpiRun(dir, 2, common + " --jobs 1 --out " + (dir.path() / "n2").string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  for (const char* file :
       {"calibration.csv", "calibration.json", "road/table.json", "road/risk-10/runs.csv"}) {
    INFO(file);
    const std::string want = ReadFile(dir.path() / "ref" / file);
    REQUIRE_FALSE(want.empty());
    CHECK(ReadFile(dir.path() / "n2" / file) == want);
  }
}

#ifdef FASP_SHADOWED_RANK_BINARY
TEST_CASE(
    "under mpirun a binary whose MPI_Comm_rank is sequential MUMPS's stand-in ends the job naming the "
    "cause") {
  TempDir dir;
  const std::filesystem::path out = dir.path() / "out", err = dir.path() / "err";
  const std::string cmd = MPIEXEC " --oversubscribe --allow-run-as-root -n 2 " FASP_SHADOWED_RANK_BINARY
                                  " >" +
                          out.string() + " 2>" + err.string();
  const int raw = std::system(cmd.c_str());
  const std::string e = ReadFile(err);
  INFO(ReadFile(out) << e);
  CHECK(!(WIFEXITED(raw) && WEXITSTATUS(raw) == 0));
  CHECK(e.find("rank 1 of 2: MPI_Comm_rank says rank 0 but the launcher started this process as rank 1") !=
        std::string::npos);
  CHECK(ReadFile(out).find("rank 1 of 2") == std::string::npos);
}
#endif

TEST_CASE("mpirun -n 2 fasp rare-event: rare_event.json and runs.csv byte-identical to one process") {
  TempDir dir;
  const std::string common = "rare-event --scenario " + Asset("aeb_damp_asphalt.toml") +
                             " --risk 1e-3 --runs 120 --level-runs 80 --seed 3 --jobs 1";
  auto ref = RunFasp(common + " --out " + (dir.path() / "ref").string());
  INFO(ref.err);
  REQUIRE(ref.status == 0);
  auto r = MpiRun(dir, 2, common + " --out " + (dir.path() / "n2").string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  for (const char* file : {"rare_event.json", "runs.csv"}) {
    INFO(file);
    const std::string want = ReadFile(dir.path() / "ref" / file);
    REQUIRE_FALSE(want.empty());
    CHECK(ReadFile(dir.path() / "n2" / file) == want);
  }
  CHECK(r.out.find("hit probability") == r.out.rfind("hit probability"));  // printed once, by rank 0
}
