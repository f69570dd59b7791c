// Closed loop of acc.lead_friction = "shared_road" (docs/acc_shared_road.md) on a short ACC
// road with one friction value per road (uniform wet asphalt): the ego closes in on a slower
// lead that brakes at the friction limit. The gap functional's quantile, computed from the ego
// when the lead starts braking, is exceeded in a fraction α of the roads (the truth is drawn
// from the planner's prior), the hit rate stays within α + 3σ, and the ego follows closer than
// under the upper bound (38).
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "sim/batch/monte_carlo.h"
#include "sim/scenario/scenario.h"

namespace {

fasp::sim::Scenario WetApproach(const std::string& lead_friction, double lead_brake_at_m = 110.0) {
  const std::string text = R"([scenario]
name = "shared road closed loop"
mode = "acc"
initial_speed_kph = 90.0
[friction]
lower = 0.4
upper = 0.7
spatially_uniform = true
[controller]
ref_speed_kph = 90.0
drag_per_m = 2.46e-4
risk = 0.30
[acc]
initial_gap_m = 45.0
lead_speed_kph = 75.0
lead_brake_at_m = )" + std::to_string(lead_brake_at_m) +
                           R"(
lead_friction = ")" + lead_friction +
                           R"("
[sim]
max_time_s = 30.0
road_length_m = )" + std::to_string(lead_brake_at_m + 150.0) +
                           R"(
)";
  return fasp::sim::ParseScenario(text, "inline.toml").base;
}

double MeanTimeGap(const fasp::sim::McResult& r) {
  double sum = 0.0;
  int n = 0;
  for (const auto& row : r.rows) {
    if (!std::isfinite(row.metrics.cruise_time_gap_s)) continue;
    sum += row.metrics.cruise_time_gap_s;
    ++n;
  }
  return n > 0 ? sum / n : NAN;
}

}  // namespace

TEST_CASE("shared_road in closed loop: friction events at α, hits within α + 3σ and above upper's") {
  fasp::sim::McOptions mc;
  mc.runs = 200;
  mc.seed = 3;
  mc.jobs = 1;
  mc.progress = false;
  const fasp::sim::McResult shared = fasp::sim::RunMonteCarlo(WetApproach("shared_road"), mc, {});
  const fasp::sim::McResult upper = fasp::sim::RunMonteCarlo(WetApproach("upper"), mc, {});
  const double alpha = 0.30, n = mc.runs;
  const double sigma = std::sqrt(alpha * (1.0 - alpha) / n);
  REQUIRE(shared.summary.runs == mc.runs);
  // (S1) from the ego at the lead's braking: the planner's α-quantile of F is undershot by
  // the true F in a fraction α of the roads.
  const double events = static_cast<double>(shared.summary.friction_events) / n;
  CHECK(events > alpha - 3.0 * sigma);
  CHECK(events < alpha + 3.0 * sigma);
  CHECK(shared.summary.hit_rate <= alpha + 3.0 * sigma);
  // Every hit comes from a road whose gap functional fell below its quantile.
  CHECK(shared.summary.hits_controller == 0);
  // On the same roads the upper bound's double conservatism (the lead at its bound, the ego at
  // its quantile) hits far less often than α.
  CHECK(shared.summary.hits > 2 * upper.summary.hits);
}

TEST_CASE("shared_road follows a cruising lead closer than the upper bound (38)") {
  // The lead brakes late: the ego has settled behind it.
  fasp::sim::McOptions mc;
  mc.runs = 30;
  mc.seed = 3;
  mc.jobs = 1;
  mc.progress = false;
  const fasp::sim::McResult shared = fasp::sim::RunMonteCarlo(WetApproach("shared_road", 320.0), mc, {});
  const fasp::sim::McResult upper = fasp::sim::RunMonteCarlo(WetApproach("upper", 320.0), mc, {});
  REQUIRE(shared.summary.pre_braking_gap_m_mean.has_value());
  REQUIRE(upper.summary.pre_braking_gap_m_mean.has_value());
  CHECK(*shared.summary.pre_braking_gap_m_mean < *upper.summary.pre_braking_gap_m_mean - 3.0);
  CHECK(MeanTimeGap(shared) < MeanTimeGap(upper) - 0.1);
  CHECK(MeanTimeGap(shared) > 0.0);
  CHECK(shared.summary.hit_rate <= 0.30 + 3.0 * std::sqrt(0.30 * 0.70 / mc.runs));
}
