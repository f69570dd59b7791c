// Closed-loop check of the abs_tight braking model (controller::BrakingModel::kAbsTight,
// docs/calibration.md): on a road whose friction is high where the stop becomes tight and
// low over its last metres, the abs model — which brakes at g m_lower until the MPC's
// own horizon runs out or ABS fires — wastes the good friction and hits although the
// road's friction work over the braking segment is well above its α-quantile (a
// "controller" hit); abs_tight latches full braking where the chance constraint on the
// remaining distance becomes tight and stops.
#include <string>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "gp/friction_sampler.h"
#include "sim/run/closed_loop.h"
#include "sim/scenario/scenario.h"

namespace {

// The calibration road aeb_04 (Matérn ℓ = 50 m, dry 0.8–1.1, 120 km/h, 60 m to stop) at 10 %.
fasp::sim::Scenario LongScaleDry(const std::string& model) {
  const std::string text = R"([scenario]
name = "abs_tight closed loop"
mode = "aeb"
initial_speed_kph = 100.0
[friction]
lower = 0.8
upper = 1.1
length_scale_m = 50.0
[controller]
ref_speed_kph = 120.0
drag_per_m = 2.46e-4
risk = 0.10
braking_model = ")" + model +
                           R"("
[aeb]
braking_start_m = 150.0
stop_at_m = 210.0
cruise_stopping_distance_m = 60.0
[sim]
max_time_s = 30.0
road_length_m = 280.0
)";
  return fasp::sim::ParseScenario(text, "inline.toml").base;
}

// μ = high before step_m, low from there on (nodes every 0.5 m).
fasp::gp::FrictionProfile Step(double high, double low, double step_m) {
  fasp::gp::FrictionProfile p;
  p.start_m = -10.0;
  p.step_m = 0.5;
  for (double s = p.start_m; s <= 300.0; s += p.step_m) p.mu.push_back(s < step_m ? high : low);
  return p;
}

}  // namespace

TEST_CASE("abs_tight stops where abs wastes the good friction and hits (no friction event)") {
  const auto truth = Step(1.1, 0.78, 195.0);
  for (const char* model : {"abs", "abs_tight"}) {
    INFO(model);
    const fasp::sim::Scenario s = LongScaleDry(model);
    const fasp::gp::FrictionField field(s.friction);
    fasp::sim::ClosedLoop loop(s, field);
    const fasp::sim::RunLog log = loop.RunOn(truth, 1, 0, {true, false, nullptr});
    const auto& m = log.metrics;
    // The road offers more than the planner's α-quantile over the braking segment.
    REQUIRE_FALSE(m.friction_event);
    REQUIRE(m.braking_work_true_J_per_kg > m.braking_work_quantile_J_per_kg + 40.0);
    // The same plan up to the braking point.
    CHECK(m.pre_braking_speed_mps == Approx(104.86 / 3.6).margin(0.05 / 3.6));
    if (std::string(model) == "abs") {
      CHECK(m.hit);
      CHECK(m.impact_speed_mps > 10.0 / 3.6);
    } else {
      CHECK_FALSE(m.hit);
      // With a margin: V_f is reached metres before the stop point, not by luck.
      REQUIRE_FALSE(log.samples.empty());
      CHECK(log.samples.back().position_m < 209.0);
    }
  }
}
