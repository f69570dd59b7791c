// Runs the fasp binary in a shell for end-to-end tests: exit status, stdout, stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

namespace fasp::testing {

struct CommandResult {
  int status = -1;
  std::string out;
  std::string err;
};

inline std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A fresh temporary directory, removed at scope exit.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("fasp-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path Write(const std::string& name, const std::string& content) const {
    std::filesystem::path p = path_ / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }

 private:
  std::filesystem::path path_;
};

/// Runs `FASP_BINARY <args>` (args are passed to /bin/sh verbatim).
inline CommandResult RunFasp(const std::string& args) {
  static TempDir scratch;
  static int n = 0;
  std::filesystem::path out = scratch.path() / ("out" + std::to_string(n));
  std::filesystem::path err = scratch.path() / ("err" + std::to_string(n++));
  std::string cmd = std::string(FASP_BINARY) + " " + args + " >" + out.string() + " 2>" + err.string();
  int raw = std::system(cmd.c_str());
  CommandResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = ReadAll(out);
  r.err = ReadAll(err);
  return r;
}

inline std::string Asset(const std::string& rel) {
  return std::string(FASP_SOURCE_DIR) + "/assets/scenarios/" + rel;
}

/// A small AEB sweep (two risks, spatially uniform friction) for end-to-end tests of how
/// batches are split and put back together (shards, MPI ranks).
inline const std::string kTinyRiskSweep = R"([scenario]
name = "tiny risk sweep"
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

/// kTinyRiskSweep without its sweep: one batch.
inline std::string TinyRiskBatch() { return kTinyRiskSweep.substr(0, kTinyRiskSweep.find("[[sweep]]")); }

/// The results files (timing apart) that `fasp mc` writes for kTinyRiskSweep.
inline const char* const kTinyRiskSweepFiles[] = {"table.json",       "table.csv",           "scenario.toml",
                                                  "risk-10/runs.csv", "risk-10/summary.json", "risk-50/runs.csv",
                                                  "risk-50/summary.json"};

}  // namespace fasp::testing
