// Tests of the lead vehicle (paper §X, particle model (3)): braking distance against the
// closed form of (3) with k_d = 0, against an independent fine-step integration with drag
// and spatially varying friction, cruise, braking trigger and the hold at V_f.
#include "sim/plant/lead_vehicle.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>

#include "controller/particle_model.h"

namespace {

using fasp::gp::FrictionProfile;
using fasp::sim::LeadVehicle;
using fasp::sim::LeadVehicleParams;

constexpr double kDt = 1e-3;

FrictionProfile LeadVehicleConstant(double mu) {
  FrictionProfile p;
  p.start_m = -1000.0;
  p.step_m = 5000.0;
  p.mu = {mu, mu};
  return p;
}

// Runs the lead from `start_m` until braking has ended; returns false on a time-out.
bool RunUntilFinalSpeed(LeadVehicle& lead, const FrictionProfile& mu) {
  while (!lead.final_speed_reached()) {
    lead.Step(kDt, mu);
    if (lead.time_s() > 200.0) return false;
  }
  return true;
}

// Closed form of (3) with k_d = 0, a_v(0) = 0 and constant a_d < 0:
//   V(t) = V0 + a_d t − a_d τ (1 − e^{−t/τ}),
//   s(t) = V0 t + a_d t²/2 − a_d τ t + a_d τ² (1 − e^{−t/τ}).
// Returns the distance travelled until V(t) = v_f (bisection on the monotone V).
double ClosedFormBrakingDistance(double v0, double v_f, double a_d, double tau) {
  auto speed = [&](double t) { return v0 + a_d * t - a_d * tau * (1.0 - std::exp(-t / tau)); };
  double lo = 0.0, hi = 1.0;
  while (speed(hi) > v_f) hi *= 2.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (speed(mid) > v_f ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  return v0 * t + 0.5 * a_d * t * t - a_d * tau * t + a_d * tau * tau * (1.0 - std::exp(-t / tau));
}

}  // namespace

TEST_CASE("default lead parameters are valid and bad ones are named") {
  LeadVehicleParams p;
  REQUIRE_NOTHROW(p.Validate());
  p.tau_av_s = 0.0;
  try {
    p.Validate();
    FAIL("no throw");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("tau_av_s") != std::string::npos);
  }
  p = LeadVehicleParams{};
  p.final_speed_mps = -1.0;
  CHECK_THROWS_AS(LeadVehicle(p), std::invalid_argument);
  LeadVehicle lead{LeadVehicleParams{}};
  CHECK_THROWS_AS(lead.Step(0.0, LeadVehicleConstant(0.4)), std::invalid_argument);
  CHECK_THROWS_AS(lead.Reset(0.0, -2.0), std::invalid_argument);
}

TEST_CASE("lead braking distance without drag equals the closed form of the particle model") {
  for (double mu_value : {0.8, 0.4, 0.2}) {
    CAPTURE(mu_value);
    LeadVehicleParams p;
    p.drag_per_m = 0.0;
    LeadVehicle lead{p};
    const double v0 = 60.0 / 3.6;
    lead.Reset(100.0, v0);
    REQUIRE(RunUntilFinalSpeed(lead, LeadVehicleConstant(mu_value)));
    REQUIRE(lead.braking_started());
    const double distance = lead.final_speed_position_m() - lead.braking_start_position_m();
    const double a_d = -p.gravity_mps2 * mu_value;
    const double expected = ClosedFormBrakingDistance(v0, p.final_speed_mps, a_d, p.tau_av_s);
    CHECK(distance == Approx(expected).margin(0.005));
    // The same to first order: (V0² − V_f²)/(2 g μ) + V0 τ − g μ τ²/2; the lag part
    // V0 τ ≈ 2.5 m is what a lag-free model would miss.
    const double approx = (v0 * v0 - p.final_speed_mps * p.final_speed_mps) / (2.0 * -a_d) + v0 * p.tau_av_s +
                          0.5 * a_d * p.tau_av_s * p.tau_av_s;
    CHECK(distance == Approx(approx).margin(0.01));
    CHECK(std::abs(distance - (approx - v0 * p.tau_av_s)) > 2.0);
  }
}

TEST_CASE("lead braking with drag on varying friction matches a fine independent integration") {
  LeadVehicleParams p;  // default k_d > 0
  REQUIRE(p.drag_per_m > 0.0);
  // Snow-to-ice-like ramp under the braking lead: 0.4 at 170 m down to 0.2 at 200 m.
  FrictionProfile mu;
  mu.start_m = 170.0;
  mu.step_m = 30.0;
  mu.mu = {0.4, 0.2};
  LeadVehicle lead{p};
  const double v0 = 60.0 / 3.6;
  lead.Reset(125.0, v0);
  REQUIRE(RunUntilFinalSpeed(lead, mu));
  CHECK(lead.braking_start_position_m() >= p.brake_at_m);
  CHECK(lead.braking_start_position_m() < p.brake_at_m + v0 * kDt + 1e-9);
  CHECK(lead.braking_start_speed_mps() == Approx(v0).epsilon(1e-9));  // cruise held exactly
  // Reference: explicit midpoint rule at h = 10 µs from the recorded braking start, with
  // the friction read continuously under the lead.
  double s = lead.braking_start_position_m(), v = lead.braking_start_speed_mps();
  double a = p.drag_per_m * v * v, t = lead.braking_start_time_s();
  const double h = 1e-5;
  auto dv = [&](double vv, double aa) { return aa - p.drag_per_m * vv * vv; };
  auto da = [&](double ss, double aa) { return (-p.gravity_mps2 * mu.At(ss) - aa) / p.tau_av_s; };
  while (v > p.final_speed_mps) {
    const double sm = s + 0.5 * h * v, vm = v + 0.5 * h * dv(v, a), am = a + 0.5 * h * da(s, a);
    s += h * vm;
    v += h * dv(vm, am);
    a += h * da(sm, am);
    t += h;
  }
  CHECK(lead.final_speed_position_m() == Approx(s).margin(0.005));
  CHECK(lead.final_speed_time_s() == Approx(t).margin(2.5e-3));
}

TEST_CASE("lead cruises at constant speed before the braking point") {
  LeadVehicle lead{LeadVehicleParams{}};
  const double v0 = 60.0 / 3.6;
  lead.Reset(0.0, v0);
  const FrictionProfile mu = LeadVehicleConstant(0.4);
  for (int i = 0; i < 5000; ++i) lead.Step(kDt, mu);
  CHECK_FALSE(lead.braking_started());
  CHECK(std::isnan(lead.braking_start_time_s()));
  CHECK(lead.speed_mps() == Approx(v0).epsilon(1e-12));
  CHECK(lead.position_m() == Approx(v0 * 5.0).epsilon(1e-9));
  CHECK(lead.accel_mps2() == Approx(0.0).margin(1e-12));
  CHECK(lead.demand_mps2() == Approx(lead.params().drag_per_m * v0 * v0));
}

TEST_CASE("lead steps equal the plain RK4 of (3) bit for bit, at and away from equilibrium") {
  // The lead skips the RK4 stages at a held-demand equilibrium (cruise, and the hold at V_f
  // once it has settled); every step of a whole run (cruise, braking, hold) must still
  // equal controller::ParticleRk4Step on the same state and demand.
  for (double v0 : {60.0 / 3.6, 21.3, 8.0}) {
    for (double mu_road : {0.35, 0.9}) {
      LeadVehicleParams p;
      p.brake_at_m = 80.0;
      LeadVehicle lead{p};
      lead.Reset(0.0, v0);
      const FrictionProfile mu = LeadVehicleConstant(mu_road);
      int mismatches = 0;
      for (int i = 0; i < 30000; ++i) {
        const LeadVehicle before = lead;
        lead.Step(kDt, mu);
        const bool braking = lead.phase() == LeadVehicle::Phase::kBraking;
        const double d = lead.demand_mps2();
        auto demand = [&](double s) { return braking ? -p.gravity_mps2 * std::max(0.0, mu.At(s)) : d; };
        fasp::controller::ParticleState ref = fasp::controller::ParticleRk4Step(
            p.drag_per_m, p.tau_av_s, kDt,
            {before.position_m(), before.speed_mps(), before.tangential_accel_mps2()}, d, demand);
        if (ref.speed_mps < 0.0) {
          ref.speed_mps = 0.0;
          if (ref.accel_mps2 < 0.0) ref.accel_mps2 = 0.0;
        }
        if (!(ref.position_m == lead.position_m() && ref.speed_mps == lead.speed_mps() &&
              ref.accel_mps2 == lead.tangential_accel_mps2()))
          ++mismatches;
      }
      INFO("v0 " << v0 << " mu " << mu_road);
      CHECK(lead.final_speed_reached());
      CHECK(mismatches == 0);
    }
  }
}

TEST_CASE("lead brakes at its true friction limit and then holds V_f") {
  LeadVehicleParams p;
  LeadVehicle lead{p};
  lead.Reset(150.0, 60.0 / 3.6);
  const FrictionProfile mu = LeadVehicleConstant(0.3);
  double min_speed = 1e9, min_demand = 0.0;
  while (lead.time_s() < 20.0) {
    lead.Step(kDt, mu);
    min_speed = std::min(min_speed, lead.speed_mps());
    min_demand = std::min(min_demand, lead.demand_mps2());
    if (lead.phase() == LeadVehicle::Phase::kBraking && lead.time_s() > lead.braking_start_time_s() + 1.0) {
      CHECK(lead.demand_mps2() == Approx(-p.gravity_mps2 * 0.3));
      CHECK(lead.tangential_accel_mps2() == Approx(-p.gravity_mps2 * 0.3).epsilon(0.01));
    }
  }
  REQUIRE(lead.final_speed_reached());
  CHECK(min_demand == Approx(-p.gravity_mps2 * 0.3));
  CHECK(min_speed >= 0.0);
  CHECK(min_speed < p.final_speed_mps);  // the lag undershoot, ≈ g μ τ
  CHECK(min_speed > p.final_speed_mps - p.gravity_mps2 * 0.3 * p.tau_av_s - 0.05);
  CHECK(lead.speed_mps() == Approx(p.final_speed_mps).epsilon(0.01));  // back at V_f
}
