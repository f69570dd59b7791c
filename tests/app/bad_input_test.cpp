// Bad scenario files: each gives exit 2 and a message naming the key and the line.
#include <catch2/catch.hpp>

#include "tests/support/cli_harness.h"

using fasp::testing::RunFasp;
using fasp::testing::TempDir;

namespace {

const std::string kGood = fasp::testing::TinyAebText("t", "0.1");

struct Case {
  const char* what;
  std::string text;
  std::vector<std::string> expect;  // substrings of stderr
};

// Lines of kGood (the appended text starts on the next one).
int GoodLines() {
  int n = 0;
  for (char c : kGood) n += c == '\n';
  return n;
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  return s.replace(pos, from.size(), to);
}

}  // namespace

TEST_CASE("a good file is accepted") {
  TempDir dir;
  auto f = dir.Write("good.toml", kGood);
  auto r = RunFasp("risk --scenario " + f.string() + " --speed-kph 50 --distance-m 30");
  INFO(r.err);
  CHECK(r.status == 0);
}

TEST_CASE("bad scenario files exit 2 with key and line") {
  std::vector<Case> cases = {
      {"missing [friction]",
       Replace(kGood, "[friction]\nlower = 0.6\nupper = 1.0\nspatially_uniform = true\n", ""),
       {"[friction]", ":1:1"}},
      {"unknown key",
       Replace(kGood, "upper = 1.0", "upper = 1.0\nuper = 2.0"),
       {"friction.uper", ":9:1", "unknown key"}},
      {"string for a number",
       Replace(kGood, "lower = 0.6", "lower = \"low\""),
       {"friction.lower", ":7:9", "expected a number"}},
      {"lower > upper",
       Replace(kGood, "lower = 0.6", "lower = 1.2"),
       {"friction.lower", ":7:", "must be <= upper"}},
      {"risk = 1.5",
       Replace(kGood, "risk = 0.1", "risk = 1.5"),
       {"controller.risk", ":12:8", "1.5", "[1e-12, 1)"}},
      {"negative length scale",
       Replace(kGood, "upper = 1.0", "upper = 1.0\nlength_scale_m = -3"),
       {"friction.length_scale_m", ":9:", "-3", "(0, inf)"}},
      {"transitions out of order",
       std::string(kGood) + "\n[[friction.transitions]]\nat_m = 200\nlower = 0.1\nupper = 0.3\n"
                            "\n[[friction.transitions]]\nat_m = 150\nlower = 0.1\nupper = 0.3\n",
       {"friction.transitions[1].at_m", ":20:", "increasing"}},
      {"garbage bytes", std::string("\x01\x02\xff\xfe garbage = = [", 17), {"not a valid TOML file", ":1:"}},
      {"empty file", "", {"empty"}},
      {"AEB start at the braking point",
       Replace(kGood, "initial_speed_kph = 60", "initial_speed_kph = 60\ninitial_position_m = 50"),
       {"scenario.initial_position_m", ":5:22", "must be less than aeb.braking_start_m 50"}},
      {"missing required key",
       Replace(kGood, "initial_speed_kph = 60\n", ""),
       {"scenario.initial_speed_kph", "missing required key"}},
      // Misclassification alternatives: the line of the offending value, counted from the end
      // of the good file.
      {"alternatives' probabilities sum above 1",
       std::string(kGood) + "\n[[friction.alternatives]]\nlower = 0.1\nupper = 0.3\nprobability = 0.7\n"
                            "\n[[friction.alternatives]]\nlower = 0.3\nupper = 0.5\nprobability = 0.4\n",
       {"friction.alternatives[1].probability", ":" + std::to_string(GoodLines() + 10) + ":15:", "sum to 1.1",
        "at most 1"}},
      {"negative alternative probability",
       std::string(kGood) + "\n[[friction.alternatives]]\nlower = 0.1\nupper = 0.3\nprobability = -0.1\n",
       {"friction.alternatives[0].probability", ":" + std::to_string(GoodLines() + 5) + ":15:", "[0, 1]"}},
      {"alternative envelope out of range",
       std::string(kGood) + "\n[[friction.alternatives]]\nlower = 0.1\nupper = 12\nprobability = 0.1\n",
       {"friction.alternatives[0].upper", ":" + std::to_string(GoodLines() + 4) + ":9:", "(0, 10)"}},
  };
  for (const Case& c : cases) {
    SECTION(c.what) {
      TempDir dir;
      auto f = dir.Write("bad.toml", c.text);
      auto r = RunFasp("risk --scenario " + f.string() + " --speed-kph 50 --distance-m 30");
      INFO(r.err);
      CHECK(r.status == 2);
      CHECK(r.err.find(f.string()) != std::string::npos);
      for (const auto& e : c.expect) CHECK(r.err.find(e) != std::string::npos);
      CHECK(r.out.empty());
    }
  }
}

TEST_CASE("a missing scenario file exits 2") {
  auto r = RunFasp("risk --scenario /nonexistent/scenario.toml --speed-kph 50 --distance-m 30");
  CHECK(r.status == 2);
  CHECK(r.err.find("/nonexistent/scenario.toml") != std::string::npos);
  CHECK(r.err.find("no such file") != std::string::npos);
}

TEST_CASE("out-of-range command-line values exit 2") {
  auto r = RunFasp("risk --scenario x.toml --speed-kph -5 --distance-m 30");
  CHECK(r.status == 2);
  auto r2 = RunFasp("risk --scenario x.toml --speed-kph 50 --distance-m 30 --risk 1.5");
  CHECK(r2.status == 2);
}
