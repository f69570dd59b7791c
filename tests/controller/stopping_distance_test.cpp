// Available stopping distance (27)-(30) and the tail bound (32) helpers.
#include "controller/stopping_distance.h"

#include <cmath>

#include <catch2/catch.hpp>

#include "controller/tail_constraint.h"
#include "gp/friction_field.h"
#include "gp/normal.h"

namespace fc = fasp::controller;
namespace fg = fasp::gp;

namespace {
constexpr double kG = 9.81;
constexpr double kVf = 5.0 / 3.6;

fg::FrictionField ConstantRoad(double mu) {
  fg::FrictionModelOptions o;
  o.envelope.lower = mu;
  o.envelope.upper = mu;
  return fg::FrictionField(o);
}
}  // namespace

TEST_CASE("AEB (27), ACC (29) and the actuator buffer (30)") {
  CHECK(fc::AebAvailableDistance(50.0, 80.0, 2.0) == 28.0);
  CHECK(fc::AccAvailableDistance(10.0, 60.0, 40.0, 3.0) == 87.0);
  fc::SupervisorOptions o;
  o.lag_s = 0.3;
  CHECK(fc::ActuatorBuffer(o, 20.0) == 0.0);
  o.actuator_buffer = true;
  CHECK(fc::ActuatorBuffer(o, 20.0) == Approx(6.0));
  fc::StoppingRequirement r;
  r.kind = fc::StoppingRequirement::Kind::kObstacle;
  r.obstacle_m = 80.0;
  o.standstill_gap_m = 2.0;
  const auto d = fc::ComputeAvailableDistance(o, ConstantRoad(0.5), {50.0, 20.0, 0.0}, r);
  CHECK(d.required_m == 28.0);
  CHECK(d.buffer_m == Approx(6.0));
  CHECK(d.effective_m == Approx(22.0));
}

TEST_CASE("lead stopping distance on constant friction is (V_L^2 - V_f^2) / (2 g mu)") {
  for (double mu : {0.2, 0.45, 0.9}) {
    const auto field = ConstantRoad(mu);
    for (auto lf : {fc::LeadFriction::kUpper, fc::LeadFriction::kMean}) {
      fc::SupervisorOptions o;
      o.lead_friction = lf;
      for (double vl : {8.0, 60.0 / 3.6, 30.0}) {
        const double expect = (vl * vl - kVf * kVf) / (2.0 * kG * mu);
        CHECK(fc::LeadStoppingDistance(o, field, 0.0, 40.0, vl, fg::kNoHold) == Approx(expect).epsilon(1e-9));
      }
      CHECK(fc::LeadStoppingDistance(o, field, 0.0, 40.0, kVf * 0.5, fg::kNoHold) == 0.0);
    }
  }
}

TEST_CASE("lead stopping distance inverts the cumulative work on varying friction") {
  // Envelope step 0.5 → 0.2 (mean) at 60 m, width 4 m; compare against a fine reference
  // inversion of g ∫ m_lead using the field's own work mean (no hold, mean friction).
  fg::FrictionModelOptions road;
  road.envelope.lower = 0.4;
  road.envelope.upper = 0.6;
  road.envelope.steps.push_back(fg::EnvelopeStep{60.0, 4.0, 0.1, 0.3});
  const fg::FrictionField field(road);
  fc::SupervisorOptions o;
  o.lead_friction = fc::LeadFriction::kMean;
  const double vl = 60.0 / 3.6, lead = 40.0;
  const double d = fc::LeadStoppingDistance(o, field, 0.0, lead, vl, fg::kNoHold);
  // Work over [lead, lead + d] from the GP's closed-form mean integral equals K_req.
  const double w = field.Work(lead, lead + d, 0.0).mean_J_per_kg;
  CHECK(w == Approx(0.5 * (vl * vl - kVf * kVf)).epsilon(1e-4));
  CHECK(d > (vl * vl - kVf * kVf) / (2 * kG * 0.5));
}

TEST_CASE("upper lead friction gives a shorter lead stopping distance than the mean") {
  fg::FrictionModelOptions road;
  road.envelope.lower = 0.3;
  road.envelope.upper = 0.5;
  const fg::FrictionField field(road);
  fc::SupervisorOptions up, mean;
  up.lead_friction = fc::LeadFriction::kUpper;
  mean.lead_friction = fc::LeadFriction::kMean;
  const double vl = 60.0 / 3.6;
  const double du = fc::LeadStoppingDistance(up, field, 0.0, 50.0, vl, fg::kNoHold);
  const double dm = fc::LeadStoppingDistance(mean, field, 0.0, 50.0, vl, fg::kNoHold);
  CHECK(du < dm);
  CHECK(fc::LeadFrictionAt(up, field, 70.0, 0.0, fg::kNoHold) >
        fc::LeadFrictionAt(mean, field, 70.0, 0.0, fg::kNoHold));
}

TEST_CASE("the lead's mean friction uses a filtered state without explicit observations") {
  // Uniform road, prior 0.4-0.6 at 95 %: one filtered observation mu = 0.3 +- 0.01 behind the
  // ego is all that conditions the field (closed-loop estimation once everything is folded).
  fg::FrictionModelOptions road;
  road.envelope.lower = 0.4;
  road.envelope.upper = 0.6;
  road.spatially_uniform = true;
  fg::FrictionField field(road);
  fg::ObservationFilter filter(field);
  filter.Add({10.0, 0.3, 0.01});
  field.ReplaceObservations({}, filter.state());
  const double a0 = 0.1 / 1.959963984540054, var = a0 * a0;
  const double mean = 0.5 + var / (var + 1e-4) * (0.3 - 0.5);  // scalar Gaussian update
  fc::SupervisorOptions o;
  o.lead_friction = fc::LeadFriction::kMean;
  CHECK(fc::LeadFrictionAt(o, field, 70.0, 20.0, fg::kNoHold) == Approx(mean).epsilon(1e-9));
  const double vl = 60.0 / 3.6;
  const double d = fc::LeadStoppingDistance(o, field, 20.0, 40.0, vl, fg::kNoHold);
  CHECK(d == Approx((vl * vl - kVf * kVf) / (2 * kG * mean)).epsilon(1e-3));
}

TEST_CASE("occlusion holds the lead's friction at its value at the lead") {
  fg::FrictionModelOptions road;
  road.envelope.lower = 0.3;
  road.envelope.upper = 0.5;
  road.envelope.steps.push_back(fg::EnvelopeStep{70.0, 3.0, 0.1, 0.3});
  const fg::FrictionField field(road);
  fc::SupervisorOptions o;
  const double lead = 60.0, vl = 60.0 / 3.6;
  const double held = fc::LeadStoppingDistance(o, field, 40.0, lead, vl, lead);
  const double mu = field.Upper(lead, 40.0, o.risk, lead);
  CHECK(held == Approx((vl * vl - kVf * kVf) / (2 * kG * mu)).epsilon(1e-9));
  const double open = fc::LeadStoppingDistance(o, field, 40.0, lead, vl, fg::kNoHold);
  CHECK(open > held + 5.0);
  fc::StoppingRequirement r;
  r.kind = fc::StoppingRequirement::Kind::kLead;
  r.lead_position_m = lead;
  CHECK(fc::OcclusionHold(o, r) == fg::kNoHold);
  o.occlusion = true;
  CHECK(fc::OcclusionHold(o, r) == lead);
  r.kind = fc::StoppingRequirement::Kind::kObstacle;
  CHECK(fc::OcclusionHold(o, r) == fg::kNoHold);
}

TEST_CASE("lead stopping distance equals the grid integration of LeadFrictionAt, bit for bit") {
  // The integration evaluates m_lead once per grid point, and once for all points at or
  // beyond the hold (the held prior is constant there); compare against the plain loop
  // over the per-point LeadFrictionAt, with a step and a camera ramp so m_lead varies.
  fg::FrictionModelOptions road;
  road.envelope.lower = 0.3;
  road.envelope.upper = 0.5;
  road.envelope.steps.push_back(fg::EnvelopeStep{70.0, 3.0, 0.1, 0.3});
  road.camera.confidence_at_view = 0.6;
  road.camera.view_distance_m = 50.0;
  const fg::FrictionField field(road);
  const double ego = 40.0, vl = 60.0 / 3.6;
  for (auto lf : {fc::LeadFriction::kUpper, fc::LeadFriction::kMean}) {
    fc::SupervisorOptions o;
    o.lead_friction = lf;
    for (double lead : {45.0, 60.0, 68.5}) {
      for (double hold : {fg::kNoHold, lead, lead + 7.3, lead + 1000.0}) {
        const double h = o.lead_grid_step_m, g = fg::kGravity_mps2;
        const double required = 0.5 * (vl * vl - kVf * kVf);
        double work = 0.0, expect = -1.0;
        double mu_prev = fc::LeadFrictionAt(o, field, lead, ego, hold);
        for (int k = 1;; ++k) {
          const double x = k * h;
          REQUIRE(x < 1e4);
          const double mu = fc::LeadFrictionAt(o, field, lead + x, ego, hold);
          const double dw = 0.5 * g * (mu_prev + mu) * h;
          if (work + dw >= required && dw > 0.0) {
            expect = (x - h) + h * (required - work) / dw;
            break;
          }
          work += dw;
          mu_prev = mu;
        }
        CHECK(fc::LeadStoppingDistance(o, field, ego, lead, vl, hold) == expect);
      }
    }
  }
}

TEST_CASE("tail (31)-(34) and bound (32) on uniform friction match the closed form") {
  fg::FrictionModelOptions road;
  road.envelope.lower = 0.6;
  road.envelope.upper = 1.0;
  road.spatially_uniform = true;
  const fg::FrictionField field(road);
  const double a0 = 0.2 / fg::NormalQuantile(0.975), z = fg::NormalQuantile(0.9);
  const auto t = fc::ComputeTail(field, 50.0, 10.0, 30.0, kVf, 0.1, fg::kNoHold);
  REQUIRE(t.active);
  CHECK(t.from_m == 60.0);
  CHECK(t.to_m == 80.0);
  CHECK(t.terminal_speed_sq_bound == Approx(kVf * kVf + 2 * kG * 20 * (0.8 - z * a0)).epsilon(1e-9));
  CHECK(t.terminal_speed_bound_mps == Approx(std::sqrt(t.terminal_speed_sq_bound)));
  CHECK_FALSE(fc::ComputeTail(field, 50.0, 10.0, 10.0, kVf, 0.1, fg::kNoHold).active);
}
