// Robustness of `fasp` end to end: a risk too small for double precision is
// bad input (exit 2, naming the key), `kill -9` of a batch loses at most the last
// checkpoint interval and --resume completes it byte-identically, a full disk names
// its cause and leaves nothing half-written.
#include <chrono>
#include <sys/wait.h>
#include <thread>

#include <catch2/catch.hpp>
#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <unistd.h>

#include "tests/support/cli_harness.h"

using fasp::testing::Asset;
using fasp::testing::ReadFile;
using fasp::testing::RunFasp;
using fasp::testing::TempDir;

namespace {

std::string WithRisk(const std::string& risk) {
  return fasp::testing::TinyAebText("tiny aeb", risk, "\n[monte_carlo]\nruns = 2\nseed = 9\n");
}

int CountLines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

std::vector<std::string> Listing(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

TEST_CASE("controller.risk = 1e-320 exits 2 naming the key and the range, 1e-12 still runs") {
  TempDir dir;
  auto bad = dir.Write("tiny_risk.toml", WithRisk("1e-320"));
  for (const std::string& cmd : {"run --scenario " + bad.string(),
                                 "risk --scenario " + bad.string() + " --speed-kph 50 --distance-m 30",
                                 "mc --scenario " + bad.string() + " --out " + (dir.path() / "o").string()}) {
    auto r = RunFasp(cmd);
    INFO(cmd << "\n" << r.err);
    CHECK(r.status == 2);
    CHECK(r.err.find(bad.string() + ":12:8") != std::string::npos);
    CHECK(r.err.find("controller.risk") != std::string::npos);
    CHECK(r.err.find("[1e-12, 1)") != std::string::npos);
  }
  auto ok = dir.Write("small_risk.toml", WithRisk("1e-12"));
  auto r = RunFasp("run --scenario " + ok.string());
  INFO(r.err);
  CHECK(r.status == 0);
}

TEST_CASE("values that used to hang or exhaust memory exit 2 naming the key (fuzz/regressions/)") {
  const std::string dir = std::string(FASP_SOURCE_DIR) + "/fuzz/regressions/";
  const std::pair<const char*, const char*> cases[] = {
      {"max_time_1e300_reserve_length_error.toml", "sim.max_time_s"},
      {"plant_step_1e-300_reserve_length_error.toml", "plant steps exceeds the budget of 1e7"},
      {"road_length_1e12_bad_alloc.toml", "sim.road_length_m"},
      {"stop_at_1e300_hang.toml", "aeb.stop_at_m"},
      {"initial_position_1e300_hang.toml", "scenario.initial_position_m"},
      {"acc_initial_gap_1e6_hang.toml", "acc.initial_gap_m"},
      {"risk_1e-320_quantile_p_1.toml", "controller.risk"},
      {"confidence_1e-320_z_0.toml", "friction.confidence_level"},
  };
  for (const auto& [file, key] : cases) {
    auto r = RunFasp("run --scenario " + dir + file);
    INFO(file << "\n" << r.err);
    CHECK(r.status == 2);
    CHECK(r.err.find(key) != std::string::npos);
  }
}

TEST_CASE("a risk of 1e-320 on the command line (--risk) exits 2 naming the option") {
  TempDir dir;
  const std::string f = Asset("aeb_damp_asphalt.toml");
  for (const std::string& cmd :
       {"risk --scenario " + f + " --speed-kph 50 --distance-m 30 --risk 1e-320",
        "gp --scenario " + f + " --risk 1e-320 --csv " + (dir.path() / "gp.csv").string(),
        "mpc --scenario " + f + " --ego-m 0 --speed-kph 50 --risk 1e-320"}) {
    auto r = RunFasp(cmd);
    INFO(cmd << "\n" << r.err);
    CHECK(r.status == 2);
    CHECK(r.err.find("--risk") != std::string::npos);
    CHECK(r.err.find("[1e-12, 1)") != std::string::npos);
  }
}

TEST_CASE("kill -9 of fasp mc keeps a whole checkpoint and --resume finishes byte-identically") {
  TempDir dir;
  const std::string scenario = Asset("aeb_damp_asphalt.toml");
  const int runs = 1000;  // ~8 s on one core: the kill (after ~1 s) lands mid-batch
  auto ref = dir.path() / "ref", killed = dir.path() / "killed";
  const std::string common = "mc --scenario " + scenario + " --runs " + std::to_string(runs) + " --seed 77";
  auto r = RunFasp(common + " --jobs 2 --out " + ref.string());
  INFO(r.err);
  REQUIRE(r.status == 0);

  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    const std::string runs_text = std::to_string(runs);
    ::execl(FASP_BINARY, FASP_BINARY, "mc", "--scenario", scenario.c_str(), "--runs", runs_text.c_str(),
            "--seed", "77", "--jobs", "1", "--out", killed.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Kill as soon as a checkpoint with some rows exists.
  const auto partial = killed / "runs.partial.csv";
  int rows_at_kill = 0;
  for (int k = 0; k < 600 && rows_at_kill < 2; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (std::filesystem::exists(partial)) rows_at_kill = CountLines(ReadFile(partial)) - 1;
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  REQUIRE(WIFSIGNALED(status));  // it was still running: the kill landed mid-batch
  REQUIRE(rows_at_kill >= 2);
  CHECK_FALSE(std::filesystem::exists(killed / "runs.csv"));
  // The checkpoint is whole: a header and complete lines only.
  const std::string text = ReadFile(partial);
  REQUIRE(!text.empty());
  CHECK(text.back() == '\n');
  CHECK(text.rfind("checkpoint v4,", 0) == 0);
  const int checkpointed = CountLines(text) - 1;
  CHECK(checkpointed < runs);

  r = RunFasp(common + " --jobs 2 --resume --out " + killed.string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(ReadFile(killed / "runs.csv") == ReadFile(ref / "runs.csv"));
  CHECK(ReadFile(killed / "summary.json") == ReadFile(ref / "summary.json"));
  auto timing = nlohmann::json::parse(ReadFile(killed / "timing.json"));
  CHECK(timing["runs_resumed"] == checkpointed);
  CHECK(Listing(killed) == std::vector<std::string>{"runs.csv", "summary.json", "timing.json"});
}

TEST_CASE("a full disk names its cause (No space left on device) and leaves nothing half-written") {
  // A 64 kB tmpfs filled to the last byte, in a private mount namespace (no root needed
  // where user namespaces are enabled).
  if (std::system("unshare --user --map-root-user --mount true >/dev/null 2>&1") != 0) {
    WARN("unshare of a user+mount namespace is not permitted here; disk-full test skipped");
    return;
  }
  TempDir dir;
  auto mnt = dir.path() / "small";
  std::filesystem::create_directories(mnt);
  auto f = dir.Write("aeb.toml", WithRisk("0.2"));
  auto err = dir.path() / "err.txt";
  auto listing = dir.path() / "listing.txt";
  const std::string script = "mount -t tmpfs -o size=64k tmpfs " + mnt.string() + " && mkdir " +
                             mnt.string() + "/out && (dd if=/dev/zero of=" + mnt.string() +
                             "/fill bs=4k 2>/dev/null; true) && " + FASP_BINARY + " mc --scenario " +
                             f.string() + " --runs 40 --out " + mnt.string() + "/out 2>" + err.string() +
                             "; rc=$?; ls -A " + mnt.string() + "/out >" + listing.string() + "; exit $rc";
  const int raw = std::system(("unshare --user --map-root-user --mount sh -c '" + script + "'").c_str());
  REQUIRE(WIFEXITED(raw));
  const std::string message = ReadFile(err);
  INFO(message);
  CHECK(WEXITSTATUS(raw) == 1);
  CHECK(message.find("No space left on device") != std::string::npos);
  CHECK(message.find("/out/") != std::string::npos);  // names the file
  CHECK(ReadFile(listing).empty());                   // no partial outputs, no temporaries
}
