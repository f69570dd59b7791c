// Mutation test of the scenario reader end to end: a few hundred mutated
// copies of the shipped scenario files through `fasp run`; each must exit 0 or 2 (never
// a signal, never exit 1, never past the time limit). Deterministic: a fixed seed.
#include <random>
#include <sys/wait.h>

#include <catch2/catch.hpp>

#include "sim/scenario/scenario.h"
#include "tests/support/cli_harness.h"

using fasp::testing::ReadFile;
using fasp::testing::TempDir;

namespace {

const char* const kEdgeValues[] = {"0",    "-1",    "1e-320", "1e308", "-1e308",  "nan",        "inf",
                                   "-inf", "1e-12", "1e9",    "-0.0",  "0.00015", "2147483648", "\"x\"",
                                   "[]",   "{}",    "true",   "1e-7",  "400",     "3"};

// One mutation of a TOML text: replace a number with an edge value, drop, duplicate or
// swap lines, flip, insert or delete bytes, or truncate.
std::string Mutate(std::string text, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % std::max<std::size_t>(n, 1)); };
  switch (rng() % 7) {
    case 0:
    case 1: {  // a value after '=' replaced by an edge value
      std::vector<std::size_t> eq;
      for (std::size_t i = 0; i < text.size(); ++i) {
        if (text[i] == '=') eq.push_back(i);
      }
      if (eq.empty()) break;
      const std::size_t at = eq[pick(eq.size())] + 1;
      std::size_t end = text.find_first_of("#\n", at);
      if (end == std::string::npos) end = text.size();
      text.replace(at, end - at, std::string(" ") + kEdgeValues[pick(std::size(kEdgeValues))] + " ");
      break;
    }
    case 2: {  // drop a line
      const std::size_t at = text.rfind('\n', pick(text.size()));
      const std::size_t from = at == std::string::npos ? 0 : at + 1;
      const std::size_t to = text.find('\n', from);
      text.erase(from, to == std::string::npos ? std::string::npos : to - from + 1);
      break;
    }
    case 3: {  // duplicate a line
      const std::size_t at = text.rfind('\n', pick(text.size()));
      const std::size_t from = at == std::string::npos ? 0 : at + 1;
      const std::size_t to = text.find('\n', from);
      text.insert(from, text.substr(from, to == std::string::npos ? std::string::npos : to - from + 1));
      break;
    }
    case 4:  // flip a byte
      if (!text.empty()) text[pick(text.size())] ^= static_cast<char>(1 + rng() % 255);
      break;
    case 5:  // insert a structural byte
      text.insert(pick(text.size() + 1), 1, "[]=\"'.,#\n\\0e-"[pick(14)]);
      break;
    default:  // truncate
      text.resize(pick(text.size() + 1));
  }
  return text;
}

}  // namespace

TEST_CASE("mutated scenario files exit 0 or 2 from fasp run, never a signal, never past 60 s") {
  const char* const assets[] = {"aeb_damp_asphalt.toml", "acc_snow_ice.toml", "table1_aeb_risk.toml",
                                "table2_acc_factors.toml", "table4_acc_baseline.toml"};
  std::vector<std::string> originals;
  for (const char* a : assets) {
    // 1 s of simulated time instead of 30-40 s keeps one run at milliseconds; the
    // mutations still reach every key (a mutated max_time_s too).
    // The sweep files extend a base: mutate their resolved text (every key in one file,
    // as `fasp mc` keeps it), which still reads from a temporary folder.
    std::string text = fasp::sim::LoadScenarioFile(fasp::testing::Asset(a)).base.source_text;
    const auto at = text.find("\nmax_time_s = ");
    REQUIRE(at != std::string::npos);
    text.replace(at, text.find('\n', at + 1) - at, "\nmax_time_s = 1.0");
    originals.push_back(text);
  }
  std::mt19937_64 rng(20261216);
  TempDir dir;
  const int mutants = 200;
  int accepted = 0, rejected = 0;
  for (int k = 0; k < mutants; ++k) {
    std::string text = originals[k % originals.size()];
    const int rounds = 1 + static_cast<int>(rng() % 3);
    for (int r = 0; r < rounds; ++r) text = Mutate(text, rng);
    // Sweep files are rejected by `fasp run`; strip their [[sweep]] part so the mutation
    // reaches the run (the sweep reader is fuzzed in-process by the fuzz target).
    if (const auto sweep = text.find("[[sweep]]"); sweep != std::string::npos && k % 2 == 0)
      text.resize(sweep);
    const auto file = dir.Write("m" + std::to_string(k) + ".toml", text);
    const auto err = dir.path() / ("m" + std::to_string(k) + ".err");
    const std::string cmd = "timeout -s KILL 60 " + std::string(FASP_BINARY) + " run --scenario " +
                            file.string() + " >/dev/null 2>" + err.string();
    const int raw = std::system(cmd.c_str());
    INFO("mutant " << k << " (" << file.string() << "):\n"
                   << text.substr(0, 3000) << "\nstderr: " << ReadFile(err));
    REQUIRE(WIFEXITED(raw));
    const int status = WEXITSTATUS(raw);
    CHECK(status != 137);  // killed by the time limit
    CHECK((status == 0 || status == 2));
    if (status == 2) {
      ++rejected;
      CHECK(ReadFile(err).find("fasp: error: ") != std::string::npos);
    }
    accepted += status == 0;
  }
  // The mutations must exercise both paths.
  CHECK(accepted > 20);
  CHECK(rejected > 20);
}
