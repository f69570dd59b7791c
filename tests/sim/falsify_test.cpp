// Tests of the worst-road search (sim/studies/falsify.h, sim/studies/falsify_space.h): space files and their
// errors, the map from the box to feasible roads, the objective against a sorted reference,
// determinism, and the cross-entropy search against random search on a planted bad road of
// the closed loop.
#include "sim/studies/falsify.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/falsify_space.h"
#include "tests/support/files.h"

namespace sim = fasp::sim;

using fasp::testing::ReadFile;

namespace {

constexpr double kG = 9.81;

sim::ReadOptions ShippedVehicles() {
  sim::ReadOptions r;
  r.vehicle_dirs.push_back(std::string(FASP_SOURCE_DIR) + "/assets/vehicles");
  return r;
}

// u uniform in the box (choices: their index), from a SplitMix stream.
sim::SpacePoint RandomPoint(const sim::FalsifySpace& space, std::uint64_t seed) {
  sim::SpacePoint p;
  std::uint64_t state = seed;
  for (const sim::SpaceDimension& d : space.dimensions) {
    state += 0x9E3779B97F4A7C15ull;
    const double u = static_cast<double>(sim::SplitMix64(state) >> 11) * 0x1.0p-53;
    p.u.push_back(d.choice ? std::floor(u * static_cast<double>(d.choices.size())) : u);
  }
  return p;
}

std::string FalsifyErrorOf(const std::string& text) {
  try {
    sim::ParseFalsifySpace(text, "bad.toml", ShippedVehicles());
  } catch (const sim::ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kSmallSpace = R"([space]
mode = "aeb"

[parameters]
risk = 0.3
initial_speed_kph = [40, 80]
length_scale_m = { range = [3, 100], scale = "log" }
)";

}  // namespace

TEST_CASE("the shipped space files give feasible scenarios everywhere in their boxes", "[sim][falsify]") {
  for (const char* name : {"aeb_space.toml", "acc_space.toml"}) {
    const std::string path = std::string(FASP_SOURCE_DIR) + "/assets/falsify/" + name;
    const sim::FalsifySpace space = sim::LoadFalsifySpace(path, ShippedVehicles());
    INFO(name);
    CHECK(space.Free().size() >= 15);
    sim::FalsifyRunOptions run;
    run.read = ShippedVehicles();
    run.road_folder = "/nonexistent-falsify-test";
    for (std::uint64_t k = 0; k < 150; ++k) {
      const sim::FalsifyRoad road = sim::DecodePoint(space, RandomPoint(space, sim::MixSeed(7, k)));
      const sim::RandomRoad r = sim::BuildFalsifyRoad(road, "road");
      INFO(r.description);
      sim::Scenario sc;
      REQUIRE_NOTHROW(sc = sim::FalsifyScenario(road, "road", run));
      CHECK(sc.controller.risk == road.risk);
      CHECK(road.risk >= 0.01);
      CHECK(road.risk <= 0.3);
      CHECK(sc.friction.envelope.lower == Approx(road.lower));
      CHECK(sc.friction.envelope.upper == Approx(road.lower + road.friction_width).epsilon(1e-3));
      double mu_min = r.lower;
      for (const auto& t : r.transitions) mu_min = std::min(mu_min, t.lower);
      CHECK(r.transitions.size() == (road.spatially_uniform        ? 0u
                                     : road.transitions == "step"  ? 1u
                                     : road.transitions == "patch" ? 2u
                                                                   : 0u));
      if (space.mode == sim::Mode::kAeb) {
        // Room to shed the reference speed at half the lowest lower bound before the stop.
        const double v_ref = r.ref_speed_kph / 3.6;
        CHECK(r.braking_start_m >= 30.0 + v_ref * v_ref / (kG * mu_min) - 1.0);
        CHECK(sc.aeb.stop_at_m - sc.aeb.braking_start_m == Approx(road.stop_distance_m).epsilon(1e-3));
        CHECK(r.initial_speed_kph <= r.ref_speed_kph);
        CHECK(sc.sim.road_length_m > sc.aeb.stop_at_m + 50.0);
      } else {
        // The ego speed cap: the gap the constraint needs at the lower bound within 120 m.
        const double v0 = r.initial_speed_kph / 3.6;
        CHECK(v0 <= std::max(std::sqrt(2.0 * kG * mu_min * 120.0), 20.0 / 3.6) + 0.01);
        CHECK(r.lead_speed_kph < r.initial_speed_kph + 1e-9);
        CHECK(sc.sim.road_length_m > sc.acc.lead_brake_at_m + sc.acc.initial_gap_m);
      }
    }
  }
}

TEST_CASE("space files name the file, line, column and key of bad input", "[sim][falsify]") {
  struct Case {
    const char* what;
    std::string text;
    std::vector<std::string> expect;
  };
  const std::string head = "[space]\nmode = \"aeb\"\n\n[parameters]\n";
  const std::vector<Case> cases = {
      {"empty range",
       head + "length_scale_m = [150, 3]\n",
       {"bad.toml:5:18", "parameters.length_scale_m", "empty range [150, 3]"}},
      {"lo == hi",
       head + "risk = { range = [0.1, 0.1], scale = \"log\" }\n",
       {"bad.toml:5:", "parameters.risk", "empty range"}},
      {"unknown key",
       head + "speed_kph = [40, 130]\n",
       {"bad.toml:5:1", "parameters.speed_kph", "unknown key"}},
      {"bad type",
       head + "initial_speed_kph = \"fast\"\n",
       {"bad.toml:5:21", "parameters.initial_speed_kph", "expected a number", "got a string"}},
      {"range of three",
       head + "lower = [0.1, 0.2, 0.3]\n",
       {"bad.toml:5:9", "parameters.lower", "two numbers"}},
      {"outside the allowed range",
       head + "risk = [0.01, 0.9]\n",
       {"bad.toml:5:15", "parameters.risk", "0.9", "[1e-6, 0.5]"}},
      {"log scale through 0",
       head + "transition_at_m = { range = [-10, 10], scale = \"log\" }\n",
       {"bad.toml:5:", "parameters.transition_at_m", "log scale needs a positive range"}},
      {"unknown scale",
       head + "lower = { range = [0.1, 0.5], scale = \"cubic\" }\n",
       {"bad.toml:5:", "parameters.lower.scale", "\"cubic\""}},
      {"unknown choice",
       head + "transitions = [\"none\", \"ramp\"]\n",
       {"bad.toml:5:24", "parameters.transitions", "\"ramp\" is not allowed"}},
      {"empty choices", head + "camera = []\n", {"bad.toml:5:10", "parameters.camera", "empty list"}},
      {"repeated choice",
       head + "camera = [true, true]\n",
       {"bad.toml:5:17", "parameters.camera", "listed twice"}},
      {"unknown vehicle",
       head + "vehicle = [\"sedan\", \"tractor\"]\n",
       {"bad.toml:5:21", "parameters.vehicle", "no vehicle \"tractor\""}},
      {"a parameter of the other mode",
       head + "initial_gap_m = [20, 60]\n",
       {"bad.toml:5:1", "parameters.initial_gap_m", "not a parameter of mode \"aeb\""}},
      {"unknown mode",
       "[space]\nmode = \"lka\"\n[parameters]\nrisk = [0.01, 0.1]\n",
       {"bad.toml:2:8", "space.mode", "\"lka\""}},
      {"missing mode",
       "[space]\nname = \"x\"\n[parameters]\nrisk = [0.01, 0.1]\n",
       {"space.mode", "missing"}},
      {"missing [space]", "[parameters]\nrisk = [0.01, 0.1]\n", {"bad.toml:1:1", "[space]"}},
      {"nothing varies", head + "risk = 0.1\n", {"bad.toml", "varies nothing"}},
      {"not TOML", "[space\nmode = 1", {"bad.toml:1:", "not a valid TOML file"}},
  };
  for (const Case& c : cases) {
    SECTION(c.what) {
      const std::string message = FalsifyErrorOf(c.text);
      INFO(message);
      for (const std::string& e : c.expect) CHECK(message.find(e) != std::string::npos);
    }
  }
}

TEST_CASE("a point maps the unit box onto the ranges, on a log scale when asked", "[sim][falsify]") {
  const sim::FalsifySpace space = sim::ParseFalsifySpace(kSmallSpace, "small.toml");
  REQUIRE(space.Free().size() == 2);
  const sim::SpaceDimension& v = space.Dimension("initial_speed_kph");
  const sim::SpaceDimension& l = space.Dimension("length_scale_m");
  CHECK(sim::DimensionValue(v, 0.0) == 40.0);
  CHECK(sim::DimensionValue(v, 1.0) == 80.0);
  CHECK(sim::DimensionValue(v, 0.25) == 50.0);
  CHECK(sim::DimensionValue(l, 0.0) == 3.0);
  CHECK(sim::DimensionValue(l, 1.0) == 100.0);
  CHECK(sim::DimensionValue(l, 0.5) == Approx(std::sqrt(300.0)).epsilon(1e-3));  // the geometric midpoint
  // Unlisted parameters keep their defaults.
  const sim::FalsifyRoad road = sim::DecodePoint(space, RandomPoint(space, 3));
  CHECK(road.risk == 0.3);
  CHECK(road.lower == 0.6);
  CHECK(road.transitions == "none");
  CHECK(road.vehicle.empty());
  const std::vector<std::string> names = sim::FalsifyParameterNames(sim::Mode::kAeb);
  CHECK(sim::ParameterValueTexts(space, road).size() == names.size());
}

TEST_CASE("the objective is the shrunk hit ratio, the robustness the ceil(alpha n)-th smallest margin",
          "[sim][falsify]") {
  std::uint64_t state = 11;
  auto uniform = [&] {
    state += 0x9E3779B97F4A7C15ull;
    return static_cast<double>(sim::SplitMix64(state) >> 11) * 0x1.0p-53;
  };
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 10 + static_cast<int>(uniform() * 190);
    const double risk = 0.005 + 0.4 * uniform();
    const double shift = 2.0 * uniform() - 0.5;  // some batches mostly safe, some mostly hits
    std::vector<double> margins(static_cast<std::size_t>(n));
    for (double& m : margins) m = uniform() * 10.0 - 10.0 * shift * uniform();
    const double v0 = 10.0 + 20.0 * uniform();
    const sim::CandidateOutcome o = sim::ScoreCandidate(margins, 2, risk, v0);
    std::vector<double> sorted = margins;
    std::sort(sorted.begin(), sorted.end());
    int hits = 0;
    for (double m : margins) hits += m <= 0.0 ? 1 : 0;
    int k = 1;
    while (k < n && k < risk * n - 1e-12) ++k;  // the least k with k >= α n
    CHECK(o.runs == n);
    CHECK(o.failed == 2);
    CHECK(o.hits == hits);
    CHECK(o.objective == Approx((hits + risk) / ((n + 1.0) * risk)));
    CHECK(o.robustness == Approx(sorted[static_cast<std::size_t>(k - 1)] / (0.5 * v0 * v0)));
    CHECK((o.robustness <= 0.0) == (hits >= k));
  }
  // α n exactly an integer: k = α n, not one more.
  const std::vector<double> margins = {-3.0, -1.0, 2.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0};
  CHECK(sim::ScoreCandidate(margins, 0, 0.2, 2.0).robustness == Approx(-1.0 / 2.0));
  CHECK(sim::ScoreCandidate(margins, 0, 0.3, 2.0).robustness == Approx(2.0 / 2.0));
  CHECK(std::isnan(sim::ScoreCandidate({}, 3, 0.1, 2.0).robustness));
  // 1 exactly at h = α n; 1/(n + 1) without a hit, whatever α.
  CHECK(sim::ScoreCandidate(margins, 0, 0.2, 2.0).objective == Approx(1.0));
  const std::vector<double> safe(10, 1.0);
  CHECK(sim::ScoreCandidate(safe, 0, 0.01, 2.0).objective == Approx(1.0 / 11.0));
  CHECK(sim::ScoreCandidate(safe, 0, 0.3, 2.0).objective == Approx(1.0 / 11.0));
  CHECK_THROWS_AS(sim::ScoreCandidate(margins, 0, 0.0, 2.0), std::invalid_argument);
}

TEST_CASE("the search is deterministic, spends its budget, and random search ignores the outcomes",
          "[sim][falsify]") {
  const sim::FalsifySpace space = sim::ParseFalsifySpace(kSmallSpace, "small.toml");
  sim::FalsifyOptions o;
  o.budget_runs = 1000;
  o.runs_per_candidate = 10;
  o.population = 12;
  o.seed = 5;
  // An analytic stand-in for a batch: hits grow towards the fast, rough corner.
  auto analytic = [](const sim::FalsifyRoad& r, std::uint64_t, int runs) {
    const double w =
        (r.initial_speed_kph - 40.0) / 40.0 + std::log(100.0 / r.length_scale_m) / std::log(100.0 / 3.0);
    std::vector<double> margins(static_cast<std::size_t>(runs));
    for (int i = 0; i < runs; ++i) margins[static_cast<std::size_t>(i)] = (i + 1.0) / runs - 0.5 * w;
    return sim::ScoreCandidate(margins, 0, r.risk, r.initial_speed_kph / 3.6);
  };
  auto constant = [](const sim::FalsifyRoad& r, std::uint64_t, int runs) {
    return sim::ScoreCandidate(std::vector<double>(static_cast<std::size_t>(runs), 1.0), 0, r.risk, 10.0);
  };
  const sim::FalsifySearch ce = sim::RunFalsifySearch(space, sim::FalsifyMethod::kCrossEntropy, o, analytic);
  const sim::FalsifySearch again =
      sim::RunFalsifySearch(space, sim::FalsifyMethod::kCrossEntropy, o, analytic);
  REQUIRE(ce.candidates.size() == 100);
  CHECK(ce.iterations == 9);
  CHECK(ce.candidates.back().runs_spent == 1000);
  for (std::size_t i = 0; i < ce.candidates.size(); ++i) {
    CHECK(ce.candidates[i].point.u == again.candidates[i].point.u);
    CHECK(ce.candidates[i].batch_seed == again.candidates[i].batch_seed);
  }
  // The cross-entropy search moves to the corner: its last iteration lies well inside it.
  double last_speed = 0.0;
  for (std::size_t i = 88; i < 100; ++i) last_speed += ce.candidates[i].road.initial_speed_kph / 12.0;
  CHECK(last_speed > 72.0);
  CHECK(ce.Summary().best_objective >= 2.7);  // 9 or 10 hits of 10 at α = 0.3
  // Random search draws the same candidates whatever the evaluator returns (the planted test
  // below relies on it), and other ones from another seed.
  const sim::FalsifySearch r1 = sim::RunFalsifySearch(space, sim::FalsifyMethod::kRandom, o, analytic);
  const sim::FalsifySearch r2 = sim::RunFalsifySearch(space, sim::FalsifyMethod::kRandom, o, constant);
  o.seed = 6;
  const sim::FalsifySearch r3 = sim::RunFalsifySearch(space, sim::FalsifyMethod::kRandom, o, constant);
  int differ = 0;
  for (std::size_t i = 0; i < r1.candidates.size(); ++i) {
    CHECK(r1.candidates[i].point.u == r2.candidates[i].point.u);
    differ += r1.candidates[i].point.u != r3.candidates[i].point.u ? 1 : 0;
  }
  CHECK(differ == 100);
  o.runs_per_candidate = 5;
  CHECK_THROWS_AS(sim::RunFalsifySearch(space, sim::FalsifyMethod::kRandom, o, constant),
                  std::invalid_argument);
}

TEST_CASE("closed-loop candidates and verifications are the same for any job count", "[sim][falsify]") {
  const sim::FalsifySpace space = sim::ParseFalsifySpace(kSmallSpace, "small.toml");
  sim::FalsifyOptions o;
  o.budget_runs = 40;
  o.runs_per_candidate = 10;
  o.population = 4;
  std::vector<sim::FalsifySearch> searches;
  std::vector<fasp::results::FalsifyVerification> checks;
  for (int jobs : {1, 2}) {
    sim::FalsifyRunOptions run;
    run.batch.jobs = jobs;
    run.batch.progress = false;
    run.road_folder = "/nonexistent-falsify-test";
    searches.push_back(
        sim::RunFalsifySearch(space, sim::FalsifyMethod::kCrossEntropy, o, sim::ClosedLoopEvaluator(run)));
    checks.push_back(sim::VerifyHitRate(searches.back().candidates[0].road, "check", 40, 99, run));
  }
  for (std::size_t i = 0; i < 4; ++i) {
    const sim::CandidateOutcome& a = searches[0].candidates[i].outcome;
    const sim::CandidateOutcome& b = searches[1].candidates[i].outcome;
    CHECK(a.hits == b.hits);
    CHECK(a.robustness == b.robustness);
    CHECK(a.objective == b.objective);
  }
  CHECK(checks[0].method == "mc");  // α runs = 12 >= 10
  CHECK(checks[0].hit.hits == checks[1].hit.hits);
  CHECK(checks[0].hit.p == checks[1].hit.p);
}

namespace {

// The planted bad road: the controller's prior envelope raised by up to 60 % (the truth
// unchanged), rising with w, the mean of four ramps towards the fast (80 km/h), rough
// (ℓ = 3 m), slippery (lower bound 0.4), short-stop (20 m) corner of the box. The flaw has a
// slope over half of the box (w > 0.5), as a real one's margins have; its core, where the
// planner is at least 40 % optimistic (w >= 5/6), is 0.8 % of the box.
const char* kPlantedSpace = R"([space]
name = "planted"
mode = "aeb"

[parameters]
risk = 0.01
initial_speed_kph = [30, 80]
length_scale_m = { range = [3, 100], scale = "log" }
lower = [0.4, 0.8]
stop_distance_m = [20, 50]
ref_speed_ratio = 1.0
friction_width = 0.3
)";

double PlantedOptimism(const sim::FalsifyRoad& r) {
  const double rv = std::clamp((r.initial_speed_kph - 30.0) / 50.0, 0.0, 1.0);
  const double rl = std::clamp(std::log(100.0 / r.length_scale_m) / std::log(100.0 / 3.0), 0.0, 1.0);
  const double rm = std::clamp((0.8 - r.lower) / 0.4, 0.0, 1.0);
  const double rd = std::clamp((50.0 - r.stop_distance_m) / 30.0, 0.0, 1.0);
  const double w = (rv + rl + rm + rd) / 4.0;
  return 1.0 + 0.6 * std::max(0.0, (w - 0.5) / 0.5);
}

bool InCore(const sim::FalsifyRoad& r) {
  return PlantedOptimism(r) >= 1.4;
}

// Runs spent by the search until it evaluates a candidate in the core whose objective says it
// hits at least half of its runs (5 of 10: 50 times α), or -1 when the budget runs out.
// Found, the search's remaining candidates are not run. Random search does not adapt (the
// test above), so its candidates outside the core, which cannot be the find, are not run
// either: the result is the same, at a fraction of the cost.
long long RunsToFind(sim::FalsifyMethod method, std::uint64_t seed, int candidates) {
  const sim::FalsifySpace space = sim::ParseFalsifySpace(kPlantedSpace, "planted.toml");
  sim::FalsifyRunOptions run;
  run.batch.jobs = 2;
  run.batch.progress = false;
  run.road_folder = "/nonexistent-falsify-test";
  run.test_optimism = PlantedOptimism;
  // The flaw was planted for the plan that brakes the stop as planned (full_stop's full
  // braking from the stop's start recovers part of an optimistic plan's shortfall).
  run.test_braking_model = fasp::controller::BrakingModel::kAbsTight;
  const sim::CandidateEvaluator closed_loop = sim::ClosedLoopEvaluator(run);
  sim::FalsifyOptions o;  // the command's defaults, apart from the budget
  o.runs_per_candidate = 10;
  o.budget_runs = 10LL * candidates;
  o.seed = seed;
  long long found = -1, spent = 0;
  auto evaluate = [&](const sim::FalsifyRoad& road, std::uint64_t batch_seed, int runs) {
    spent += runs;
    if (found >= 0 || (method == sim::FalsifyMethod::kRandom && !InCore(road)))
      return sim::CandidateOutcome{};
    const sim::CandidateOutcome out = closed_loop(road, batch_seed, runs);
    if (InCore(road) && out.hits >= 5) found = spent;
    return out;
  };
  sim::RunFalsifySearch(space, method, o, evaluate);
  return found;
}

}  // namespace

TEST_CASE("the cross-entropy search finds a planted bad road in fewer runs than random search",
          "[sim][falsify]") {
  // Cross-entropy: three seeds, each must find it within 150 candidates (1,500 runs).
  double ce_mean = 0.0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const long long runs = RunsToFind(sim::FalsifyMethod::kCrossEntropy, seed, 150);
    INFO("cross-entropy, seed " << seed << ": " << runs << " runs");
    CHECK(runs > 0);
    ce_mean += (runs > 0 ? runs : 1500) / 3.0;
  }
  // Random search: twenty seeds (cheap: only candidates in the core run), a miss counted as
  // its whole budget of 1,000 candidates.
  double random_mean = 0.0;
  int random_found = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const long long runs = RunsToFind(sim::FalsifyMethod::kRandom, seed, 1000);
    random_found += runs > 0 ? 1 : 0;
    random_mean += (runs > 0 ? runs : 10000) / 20.0;
  }
  INFO("mean runs to find it: cross-entropy " << ce_mean << ", random search " << random_mean << " (found by "
                                              << random_found << " of 20 seeds)");
  CHECK(random_found >= 15);  // the core is reachable by random search: the comparison is fair
  CHECK(ce_mean < 0.6 * random_mean);
}

TEST_CASE("docs/falsify.md lists every space parameter as the table does", "[sim][falsify]") {
  const std::string doc = ReadFile(std::string(FASP_SOURCE_DIR) + "/docs/falsify.md");
  for (const std::string& row : sim::FalsifyParameterDocRows()) {
    INFO(row);
    CHECK(doc.find(row) != std::string::npos);
  }
}
