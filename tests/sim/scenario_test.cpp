// Scenario loading: defaults, the paper's files, sweep expansion and bad sweeps.
#include "sim/scenario/scenario.h"

#include <set>

#include <catch2/catch.hpp>

using fasp::sim::ParseScenario;
using fasp::sim::ScenarioError;

namespace {

const std::string kBase = R"([scenario]
name = "t"
mode = "acc"
initial_speed_kph = 70

[friction]
lower = 0.3
upper = 0.5
)";

std::string ErrorOf(const std::string& text) {
  try {
    ParseScenario(text, "x.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("defaults follow the paper where it gives them") {
  auto set = ParseScenario(kBase, "x.toml");
  const auto& s = set.base;
  CHECK(set.combinations.size() == 1);
  CHECK(s.controller.horizon_m == 10.0);
  CHECK(s.controller.intervals == 20);
  CHECK(s.controller.weights.jerk == Approx(10.0 * 0.25));
  CHECK(s.controller.target_speed_mps == Approx(5.0 / 3.6));
  CHECK(s.friction.length_scale_m == 15.0);
  CHECK(s.friction.confidence_level == 0.95);
  CHECK(s.initial_speed_mps == Approx(70.0 / 3.6));
  CHECK_FALSE(s.friction.spatially_uniform);
}

TEST_CASE("the Table II sweep expands into exactly the 8 labelled scenarios") {
  auto set =
      fasp::sim::LoadScenarioFile(std::string(FASP_SOURCE_DIR) + "/assets/scenarios/table2_acc_factors.toml");
  REQUIRE(set.combinations.size() == 8);
  CHECK(set.combinations[0].label == "camera 100 % · not occluded · lead upper");
  CHECK(set.combinations[7].label == "camera 60 % · occluded · lead mean");
  CHECK(set.combinations[5].friction.camera.confidence_at_view == 0.6);
  CHECK_FALSE(set.combinations[5].controller.occlusion);
  CHECK(set.combinations[5].controller.lead_friction == fasp::controller::LeadFriction::kMean);
  std::set<std::string> slugs;
  for (const auto& c : set.combinations) slugs.insert(fasp::sim::Slug(c.label));
  CHECK(slugs.size() == 8);
}

TEST_CASE("the paper's scenario files load") {
  for (const char* f : {"aeb_damp_asphalt.toml", "table1_aeb_risk.toml", "acc_snow_ice.toml",
                        "table2_acc_factors.toml", "table4_acc_baseline.toml"}) {
    INFO(f);
    auto set = fasp::sim::LoadScenarioFile(std::string(FASP_SOURCE_DIR) + "/assets/scenarios/" + f);
    CHECK_FALSE(set.combinations.empty());
  }
  auto t1 =
      fasp::sim::LoadScenarioFile(std::string(FASP_SOURCE_DIR) + "/assets/scenarios/table1_aeb_risk.toml");
  REQUIRE(t1.combinations.size() == 5);
  CHECK(t1.combinations[0].controller.risk == 0.01);
  CHECK(t1.combinations[4].controller.risk == 0.99);
}

TEST_CASE("bad sweeps are errors naming the key and the line") {
  CHECK_THAT(
      ErrorOf(kBase + "\n[[sweep]]\nkey = \"controller.riskk\"\nvalues = [0.1]\n"),
      Catch::Contains("controller.riskk") && Catch::Contains("unknown key") && Catch::Contains("x.toml:12:"));
  CHECK_THAT(ErrorOf(kBase + "\n[[sweep]]\nkey = \"controller.risk\"\nvalues = []\n"),
             Catch::Contains("empty list") && Catch::Contains("x.toml:12:"));
  CHECK_THAT(ErrorOf(kBase + "\n[[sweep]]\nkey = \"controller.risk\"\nvalues = [\"high\"]\n"),
             Catch::Contains("controller.risk") && Catch::Contains("expected a number") &&
                 Catch::Contains("x.toml:12:"));
  CHECK_THAT(ErrorOf(kBase + "\n[[sweep]]\nkey = \"controller.risk\"\nvalues = [0.1, 1.5]\n"),
             Catch::Contains("1.5") && Catch::Contains("[1e-12, 1)"));
  CHECK_THAT(ErrorOf(kBase + "\n[[sweep]]\nkey = \"controller.risk\"\nvalues = 0.1\n"),
             Catch::Contains("sweep[0].values"));
  CHECK_THAT(ErrorOf(kBase + "\n[[sweep]]\nkey = \"nosuch.key\"\nvalues = [1]\n"),
             Catch::Contains("nosuch") && Catch::Contains("x.toml:12:"));
}

TEST_CASE("effective parameters list every key with its value") {
  auto set =
      fasp::sim::LoadScenarioFile(std::string(FASP_SOURCE_DIR) + "/assets/scenarios/table1_aeb_risk.toml");
  auto params = fasp::sim::EffectiveParameters(set.combinations[1]);
  bool found = false;
  for (auto& [k, v] : params) {
    if (k == "controller.risk") {
      CHECK(v == "0.05");
      found = true;
    }
  }
  CHECK(found);
  CHECK(params.size() > 40);
}
