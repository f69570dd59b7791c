// Misclassification in scenario files and the Monte Carlo truth (docs/misclassification.md):
// [[friction.alternatives]] validation (exit-2 errors at file:line:column with the key), the
// run's true class on its own stream, and alternatives of probability 0 changing nothing.
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/misclass_study.h"
#include "sim/studies/rare_event.h"

namespace sim = fasp::sim;

namespace {

const std::string kBase = R"(
[scenario]
name = "aeb"
mode = "aeb"
initial_speed_kph = 40.0
[friction]
lower = 0.6
upper = 1.0
spatially_uniform = false
[sim]
max_time_s = 20.0
road_length_m = 150.0
)";

std::string WithAlternatives(const std::string& alternatives) {
  return kBase + alternatives;
}

std::string ErrorOf(const std::string& text) {
  try {
    sim::ParseScenario(text, "t.toml");
  } catch (const sim::ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE(
    "friction alternatives: probabilities above 1 in sum, negative values and bad envelopes are errors at "
    "the key") {
  const std::string two =
      "\n[[friction.alternatives]]\nlower = 0.1\nupper = 0.3\nprobability = 0.6\n"
      "\n[[friction.alternatives]]\nlower = 0.3\nupper = 0.5\nprobability = 0.5\n";
  const std::string sum = ErrorOf(WithAlternatives(two));
  CHECK_THAT(sum, Catch::Contains("t.toml:22:15: key 'friction.alternatives[1].probability'"));
  CHECK_THAT(sum, Catch::Contains("sum to 1.1"));
  CHECK_THAT(ErrorOf(WithAlternatives(
                 "\n[[friction.alternatives]]\nlower = 0.1\nupper = 0.3\nprobability = -0.05\n")),
             Catch::Contains(
                 "key 'friction.alternatives[0].probability': value -0.05 is out of range; allowed [0, 1]"));
  CHECK_THAT(
      ErrorOf(WithAlternatives("\n[[friction.alternatives]]\nlower = 0.4\nupper = 0.3\nprobability = 0.1\n")),
      Catch::Contains("key 'friction.alternatives[0].lower': lower 0.4 must be <= upper 0.3"));
  CHECK_THAT(
      ErrorOf(WithAlternatives("\n[[friction.alternatives]]\nlower = 0.0\nupper = 0.3\nprobability = 0.1\n")),
      Catch::Contains("key 'friction.alternatives[0].lower'"));
  CHECK_THAT(ErrorOf(WithAlternatives(
                 "\n[[friction.alternatives]]\nlower = 0.1\nupper = 0.3\nprobability = 0.1\nwidth = 2\n")),
             Catch::Contains("width"));
  // At most 1 is allowed, and the default planner is then the mixture.
  const sim::Scenario ok =
      sim::ParseScenario(
          WithAlternatives("\n[[friction.alternatives]]\nlower = 0.1\nupper = 0.3\nprobability = 1.0\n"),
          "t.toml")
          .base;
  CHECK(ok.StatedProbability() == 0.0);
  CHECK(ok.controller.prior_model == fasp::controller::PriorModel::kMixture);
  CHECK(sim::ParseScenario(kBase, "t.toml").base.controller.prior_model ==
        fasp::controller::PriorModel::kStated);
}

TEST_CASE("true class: drawn with the alternatives' probabilities, on its own stream") {
  const sim::Scenario s =
      sim::ParseScenario(
          WithAlternatives("\n[[friction.alternatives]]\nlower = 0.1\nupper = 0.3\nprobability = 0.2\n"
                           "\n[[friction.alternatives]]\nlower = 0.3\nupper = 0.5\nprobability = 0.05\n"),
          "t.toml")
          .base;
  const int n = 20000;
  int counts[3] = {0, 0, 0};
  for (int k = 0; k < n; ++k) ++counts[sim::TrueClassOf(s, sim::MixSeed(1, static_cast<std::uint64_t>(k)))];
  const double p[3] = {0.75, 0.2, 0.05};
  for (int c = 0; c < 3; ++c) {
    INFO("class " << c);
    CHECK(std::abs(counts[c] / double(n) - p[c]) < 3.0 * std::sqrt(p[c] * (1 - p[c]) / n));
  }
  // The road of an ice run lies in the ice class; a stated run's road is the one a file without
  // alternatives samples from the same seed.
  const sim::Scenario plain = sim::ParseScenario(kBase, "t.toml").base;
  const fasp::gp::FrictionField field(s.friction), plain_field(plain.friction);
  const sim::ClosedLoop loop(s, field), plain_loop(plain, plain_field);
  int seen_ice = 0, seen_stated = 0;
  for (int k = 0; k < 40; ++k) {
    const std::uint64_t seed = sim::MixSeed(1, static_cast<std::uint64_t>(k));
    const int c = sim::TrueClassOf(s, seed);
    const fasp::gp::FrictionProfile truth = loop.SampleTruth(seed);
    if (c == 1) {
      ++seen_ice;
      CHECK(truth.mean() < 0.35);
    } else if (c == 0) {
      ++seen_stated;
      CHECK(truth.mu == plain_loop.SampleTruth(seed).mu);
    }
  }
  REQUIRE(seen_ice > 0);
  REQUIRE(seen_stated > 0);
}

TEST_CASE("alternatives of probability 0 run exactly as a file without them") {
  const sim::Scenario plain = sim::ParseScenario(kBase, "t.toml").base;
  for (const char* est : {"", "\n[estimation]\nenabled = true\n"}) {
    INFO("estimation: " << (*est ? "on" : "off"));
    const sim::Scenario zero =
        sim::ParseScenario(
            kBase + est + "\n[[friction.alternatives]]\nlower = 0.1\nupper = 0.3\nprobability = 0.0\n",
            "t.toml")
            .base;
    const sim::Scenario base = sim::ParseScenario(kBase + est, "t.toml").base;
    REQUIRE(zero.controller.prior_model == fasp::controller::PriorModel::kMixture);
    const fasp::gp::FrictionField fa(base.friction), fb(zero.friction);
    sim::ClosedLoop a(base, fa), b(zero, fb);
    for (int k = 0; k < 2; ++k) {
      const std::uint64_t seed = sim::MixSeed(3, static_cast<std::uint64_t>(k));
      const sim::RunLog la = a.Run(seed, k, sim::RunOptions{}), lb = b.Run(seed, k, sim::RunOptions{});
      REQUIRE(la.samples.size() == lb.samples.size());
      for (std::size_t i = 0; i < la.samples.size(); ++i) {
        CHECK(la.samples[i].speed_mps == lb.samples[i].speed_mps);
        CHECK(la.samples[i].command_mps2 == lb.samples[i].command_mps2);
      }
      CHECK(la.metrics.pre_braking_speed_mps == lb.metrics.pre_braking_speed_mps);
      CHECK(la.metrics.hit == lb.metrics.hit);
      CHECK(lb.class_probabilities.empty());
    }
  }
  (void)plain;
}

TEST_CASE(
    "class posterior in the closed loop: with estimation the true class is learnt from the car's "
    "observations") {
  // 5 % ice behind the damp label, entering at 40 km/h: the mixture planner accelerates on
  // damp (slip-slope observations), and any braking on ice gives ABS observations.
  const sim::Scenario s =
      sim::ParseScenario(kBase +
                             "\n[estimation]\nenabled = true\n"
                             "\n[[friction.alternatives]]\nlower = 0.1\nupper = 0.3\nprobability = 0.05\n",
                         "t.toml")
          .base;
  const fasp::gp::FrictionField field(s.friction);
  sim::ClosedLoop loop(s, field);
  bool saw[2] = {false, false};
  for (int k = 0; k < 200 && !(saw[0] && saw[1]); ++k) {
    const std::uint64_t seed = sim::MixSeed(1, static_cast<std::uint64_t>(k));
    const int c = sim::TrueClassOf(s, seed);
    if (saw[c]) continue;
    saw[c] = true;
    sim::RunOptions ro;
    ro.keep_plans = false;
    const sim::RunLog log = loop.Run(seed, k, ro);
    REQUIRE(log.true_class == c);
    REQUIRE(log.class_probabilities.size() > 10);
    INFO("true class " << c);
    CHECK(log.class_probabilities.front().second[static_cast<std::size_t>(c)] ==
          Approx(c == 0 ? 0.95 : 0.05));
    CHECK(log.class_probabilities.back().second[static_cast<std::size_t>(c)] > 0.99);
  }
  CHECK(saw[0]);
  CHECK(saw[1]);
}

TEST_CASE("misclassification study: the same arm for any number of threads, split by true class") {
  const sim::Scenario s =
      sim::ParseScenario(
          WithAlternatives("\n[[friction.alternatives]]\nlower = 0.1\nupper = 0.3\nprobability = 0.3\n"),
          "t.toml")
          .base;
  const sim::MisclassArm a = sim::RunMisclassArm(s, 16, 5, 1), b = sim::RunMisclassArm(s, 16, 5, 2);
  CHECK(a.hits == b.hits);
  CHECK(a.misclassified_runs == b.misclassified_runs);
  CHECK(a.pre_braking_speed_correct_mps == b.pre_braking_speed_correct_mps);
  CHECK(a.pre_braking_speed_misclassified_mps == b.pre_braking_speed_misclassified_mps);
  int ice = 0;
  for (int k = 0; k < 16; ++k)
    ice += sim::TrueClassOf(s, sim::MixSeed(5, static_cast<std::uint64_t>(k))) != 0;
  CHECK(a.misclassified_runs == ice);
  REQUIRE(ice > 0);
  REQUIRE(ice < 16);
  CHECK(a.hit_rate == Approx(a.hits / 16.0));
  CHECK(a.ci95_low <= a.hit_rate);
  CHECK(a.ci95_high >= a.hit_rate);
}
