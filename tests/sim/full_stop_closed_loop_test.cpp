// Closed-loop check of the full_stop braking model (controller::BrakingModel::kFullStop,
// docs/calibration.md): where the risk, not V_ref, limits the speed before the stop, the
// model spends the risk on speed — the pre-braking speed is above abs_tight's, the hit rate
// is within [0.3 α, α + 3σ] — and the hits are friction events (the true friction work over
// the stop below the planner's α-quantile) but a few where the stop lost more than planned.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include <catch2/catch.hpp>

#include "sim/batch/monte_carlo.h"
#include "sim/scenario/scenario.h"

namespace {

// The §IX road with Matérn friction (ℓ = 15 m, damp) and V_ref = 100 km/h: 30 m of stop at
// α = 10 % do not allow V_ref.
fasp::sim::Scenario RiskLimited(const std::string& model) {
  const std::string text = R"([scenario]
name = "full_stop closed loop"
mode = "aeb"
initial_speed_kph = 60.0
[friction]
lower = 0.6
upper = 1.0
length_scale_m = 15.0
[controller]
ref_speed_kph = 100.0
drag_per_m = 2.46e-4
risk = 0.10
braking_model = ")" + model +
                           R"("
[aeb]
braking_start_m = 60.0
stop_at_m = 90.0
cruise_stopping_distance_m = 30.0
[sim]
max_time_s = 30.0
road_length_m = 150.0
)";
  return fasp::sim::ParseScenario(text, "inline.toml").base;
}

fasp::results::McSummary Batch(const std::string& model, int runs) {
  fasp::sim::McOptions o;
  o.runs = runs;
  o.seed = 5;
  o.jobs = 2;
  o.progress = false;
  return fasp::sim::RunMonteCarlo(RiskLimited(model), o, {}).summary;
}

}  // namespace

TEST_CASE(
    "full_stop spends the risk on speed: faster than abs_tight, hit rate near alpha, hits are friction "
    "hits") {
  constexpr int kRuns = 400;
  const auto full = Batch("full_stop", kRuns);
  const auto tight = Batch("abs_tight", kRuns);
  REQUIRE(full.pre_braking_speed_kph_mean.has_value());
  REQUIRE(tight.pre_braking_speed_kph_mean.has_value());
  CHECK(*full.pre_braking_speed_kph_mean > *tight.pre_braking_speed_kph_mean + 2.0);
  CHECK(*full.pre_braking_speed_kph_mean < 100.0 - 5.0);  // still the risk that limits
  const double alpha = 0.10;
  const double rate = static_cast<double>(full.hits) / kRuns;
  const double sigma = std::sqrt(alpha * (1.0 - alpha) / kRuns);
  CHECK(rate <= alpha + 3.0 * sigma);
  CHECK(rate >= 0.3 * alpha);
  // A hit without a friction event needs the stop to lose more than the plan charged for
  // (the lag and the late notice are linearised at the α-quantile road): rare.
  CAPTURE(full.hits, full.hits_controller, tight.hits, tight.hits_controller);
  CHECK(full.hits_controller * 10 <= full.hits);
  CHECK(full.fallback_steps <= tight.fallback_steps);
}

// The suite's regression road aeb_19 (road_008), where abs_tight was measured above α, under
// the default braking model at its 30 % row (where abs_tight's excess was largest): the hit
// rate within α + 3σ, and most hits friction hits. A smoke check (few runs); the other
// regression roads are long, and docs/rare_event.md has them all at 10⁻²…10⁻⁶.
TEST_CASE("the regression road aeb_19 holds under the default braking model") {
  for (const char* name : {"aeb_19_regression_road008_matern143_snow_ice_at_stop.toml"}) {
    INFO(name);
    const auto set =
        fasp::sim::LoadScenarioFile(std::string(FASP_SOURCE_DIR) + "/assets/calibration/regression/" + name);
    REQUIRE(set.base.controller.braking_model == fasp::controller::BrakingModel::kFullStop);
    for (const auto& s : set.combinations) {
      const double alpha = s.controller.risk;
      if (alpha != 0.30) continue;
      INFO(s.label);
      fasp::sim::McOptions o;
      o.runs = 300;
      o.seed = 17;
      o.jobs = 2;
      o.progress = false;
      const auto m = fasp::sim::RunMonteCarlo(s, o, {}).summary;
      CAPTURE(m.hits, m.hits_controller, m.friction_events);
      CHECK(static_cast<double>(m.hits) / o.runs <= alpha + 3.0 * std::sqrt(alpha * (1.0 - alpha) / o.runs));
      CHECK(m.hits_controller * 5 <= std::max<std::int64_t>(m.hits, 5));
    }
  }
}
