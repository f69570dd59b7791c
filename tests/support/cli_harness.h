// Runs the fasp binary in a shell for end-to-end tests: exit status, stdout, stderr. The
// including target defines FASP_BINARY (the fasp executable) and FASP_SOURCE_DIR.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>
#include <sys/wait.h>

#include "tests/support/files.h"
#include "tests/support/scenario_texts.h"

namespace fasp::testing {

struct CommandResult {
  int status = -1;
  std::string out;
  std::string err;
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
  r.out = ReadFile(out);
  r.err = ReadFile(err);
  return r;
}

inline std::string Asset(const std::string& rel) {
  return std::string(FASP_SOURCE_DIR) + "/assets/scenarios/" + rel;
}

}  // namespace fasp::testing
