// acc.lead_friction in scenario files: "shared_road" is the default where the braking model
// brakes at the friction limit, "upper" under the paper's scheme, and "shared_road" with a
// braking model that does not is refused with the key named.
#include <string>

#include <catch2/catch.hpp>

#include "sim/scenario/scenario.h"

namespace {
const std::string kAcc = R"([scenario]
name = "t"
mode = "acc"
initial_speed_kph = 70
[friction]
lower = 0.3
upper = 0.5
)";
}  // namespace

TEST_CASE("acc.lead_friction defaults to shared_road with friction-limit braking, upper with the paper's") {
  using fasp::controller::LeadFriction;
  using fasp::sim::ParseScenario;
  CHECK(ParseScenario(kAcc, "x.toml").base.controller.lead_friction == LeadFriction::kSharedRoad);
  for (const char* model : {"abs", "pointwise_tail_abs", "whole_stop", "abs_tight", "abs_full"}) {
    INFO(model);
    CHECK(ParseScenario(kAcc + "[controller]\nbraking_model = \"" + model + "\"\n", "x.toml")
              .base.controller.lead_friction == LeadFriction::kSharedRoad);
  }
  for (const char* model : {"paper", "pointwise_tail"}) {
    INFO(model);
    CHECK(ParseScenario(kAcc + "[controller]\nbraking_model = \"" + model + "\"\n", "x.toml")
              .base.controller.lead_friction == LeadFriction::kUpper);
  }
  // AEB files keep "upper" (unused there, but listed in every summary's parameters).
  std::string aeb = kAcc;
  aeb.replace(aeb.find("\"acc\""), 5, "\"aeb\"");
  CHECK(ParseScenario(aeb, "x.toml").base.controller.lead_friction == LeadFriction::kUpper);
  // Explicit values win; a sweep over the braking model takes each row's default.
  CHECK(ParseScenario(kAcc + "[acc]\nlead_friction = \"upper\"\n", "x.toml").base.controller.lead_friction ==
        LeadFriction::kUpper);
  const auto set = ParseScenario(
      kAcc + "[[sweep]]\nkey = \"controller.braking_model\"\nvalues = [\"paper\", \"abs\"]\n", "x.toml");
  REQUIRE(set.combinations.size() == 2);
  CHECK(set.combinations[0].controller.lead_friction == LeadFriction::kUpper);
  CHECK(set.combinations[1].controller.lead_friction == LeadFriction::kSharedRoad);
}

TEST_CASE("shared_road with the paper's braking scheme is refused, naming the key") {
  try {
    fasp::sim::ParseScenario(
        kAcc + "[controller]\nbraking_model = \"paper\"\n[acc]\nlead_friction = \"shared_road\"\n", "x.toml");
    FAIL("no error");
  } catch (const fasp::sim::ScenarioError& e) {
    const std::string what = e.what();
    CHECK(what.find("x.toml:") != std::string::npos);
    CHECK(what.find("acc.lead_friction") != std::string::npos);
    CHECK(what.find("\"paper\"") != std::string::npos);
  }
}
