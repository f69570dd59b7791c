// Tests of the evaluation plant (paper §II-C): drag, ABS braking at the friction limit,
// pitch and load transfer, standstill, demand tracking, axle friction positions and
// step-size convergence. Expected values are computed independently (drag law, static
// load transfer m a h / L, the particle model (3) integrated separately).
#include "sim/plant/vehicle_plant.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

namespace {

using fasp::gp::FrictionProfile;
using fasp::sim::VehicleParams;
using fasp::sim::VehiclePlant;

constexpr double kDt = 1e-3;

FrictionProfile VehiclePlantConstant(double mu) {
  FrictionProfile p;
  p.start_m = -1000.0;
  p.step_m = 5000.0;
  p.mu = {mu, mu};
  return p;
}

// μ = before for s <= at_m − 0.01, after for s >= at_m (a 1 cm ramp between).
FrictionProfile StepAt(double at_m, double before, double after) {
  FrictionProfile p;
  p.start_m = at_m - 0.01;
  p.step_m = 0.01;
  p.mu = {before, after};
  return p;
}

std::string ThrowMessage(const VehicleParams& p) {
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("default vehicle parameters are valid and bad ones are named") {
  VehicleParams p;
  REQUIRE_NOTHROW(p.Validate());
  p.mass_kg = -1.0;
  CHECK(ThrowMessage(p).find("mass_kg") != std::string::npos);
  p = VehicleParams{};
  p.cog_to_front_axle_m = 3.0;
  CHECK(ThrowMessage(p).find("cog_to_front_axle_m") != std::string::npos);
  p = VehicleParams{};
  p.tire_C = 2.5;
  CHECK(ThrowMessage(p).find("tire_C") != std::string::npos);
  p = VehicleParams{};
  p.front_brake_share = 1.5;
  CHECK(ThrowMessage(p).find("front_brake_share") != std::string::npos);
  p = VehicleParams{};
  p.abs_target_slip = 0.0;
  CHECK_THROWS_AS(VehiclePlant(p), std::invalid_argument);
}

TEST_CASE("plant rejects a step above 1 ms, a non-positive step and a negative reset speed") {
  VehiclePlant plant{VehicleParams{}};
  const FrictionProfile mu = VehiclePlantConstant(0.8);
  plant.Reset(0.0, 10.0);
  CHECK_THROWS_AS(plant.Step(0.0, 2e-3, mu), std::invalid_argument);
  CHECK_THROWS_AS(plant.Step(0.0, 0.0, mu), std::invalid_argument);
  CHECK_THROWS_AS(plant.Step(std::nan(""), kDt, mu), std::invalid_argument);
  CHECK_THROWS_AS(plant.Reset(0.0, -1.0), std::invalid_argument);
}

TEST_CASE("Magic Formula peak slip is the maximum of the curve") {
  const VehicleParams p;
  const double k = p.peak_slip();
  CHECK(k > 0.1);
  CHECK(k < 0.3);
  const double peak = fasp::sim::MagicFormula(p, k);
  CHECK(peak == Approx(p.tire_D).epsilon(1e-9));
  for (double dk : {-0.05, -1e-3, 1e-3, 0.05}) CHECK(fasp::sim::MagicFormula(p, k + dk) < peak);
  // Odd in slip, and the ABS target sits where the force is within 1 % of the peak.
  CHECK(fasp::sim::MagicFormula(p, -0.1) == Approx(-fasp::sim::MagicFormula(p, 0.1)));
  CHECK(fasp::sim::MagicFormula(p, p.abs_target_slip) > 0.99 * peak);
}

TEST_CASE("reset gives free rolling, static loads and no pitch") {
  const VehicleParams p;
  VehiclePlant plant{p};
  plant.Reset(12.0, 20.0);
  CHECK(plant.position_m() == 12.0);
  CHECK(plant.speed_mps() == 20.0);
  CHECK(plant.front_wheel_speed_radps() * p.wheel_radius_m == Approx(20.0));
  CHECK(plant.pitch_rad() == 0.0);
  CHECK(plant.front_load_N() == Approx(p.mass_kg * p.gravity_mps2 * p.cog_to_rear_axle_m() / p.wheelbase_m));
  CHECK(plant.front_load_N() + plant.rear_load_N() == Approx(p.mass_kg * p.gravity_mps2));
  CHECK(plant.front_axle_position_m() == Approx(12.0 + p.cog_to_front_axle_m));
  CHECK(plant.rear_axle_position_m() == Approx(12.0 - p.cog_to_rear_axle_m()));
}

TEST_CASE("coasting deceleration matches the drag model") {
  const VehicleParams p;
  VehiclePlant plant{p};
  const FrictionProfile mu = VehiclePlantConstant(0.8);
  const double v0 = 30.0;
  plant.Reset(0.0, v0);
  const double k_d = 0.5 * p.air_density_kg_per_m3 * p.drag_area_m2 / p.mass_kg;
  CHECK(p.drag_per_m() == Approx(k_d));
  const int steps = 10000;  // 10 s
  for (int i = 1; i <= steps; ++i) {
    plant.Step(0.0, kDt, mu);
    if (i % 1000 == 0) {
      const double V = plant.speed_mps();
      const double expected = -0.5 * p.air_density_kg_per_m3 * p.drag_area_m2 * V * V / p.mass_kg;
      CHECK(plant.accel_mps2() == Approx(expected).epsilon(0.03));
    }
  }
  // V̇ = −k_d V² integrates to V(t) = V0 / (1 + k_d V0 t); compare the speed lost.
  const double expected_v = v0 / (1.0 + k_d * v0 * 10.0);
  CHECK(v0 - plant.speed_mps() == Approx(v0 - expected_v).epsilon(0.03));
  CHECK_FALSE(plant.abs_active());
}

TEST_CASE("full braking with ABS settles within 10 % of g mu on constant friction") {
  const VehicleParams p;
  for (double mu_value : {0.8, 0.4, 0.2}) {
    CAPTURE(mu_value);
    const FrictionProfile mu = VehiclePlantConstant(mu_value);
    VehiclePlant plant{p};
    plant.Reset(0.0, 60.0 / 3.6);
    double sum_accel = 0.0, max_abs_slip = 0.0;
    int samples = 0, abs_samples = 0;
    while (plant.speed_mps() > 3.0) {
      plant.Step(-15.0, kDt, mu);
      if (plant.time_s() > 0.8) {
        sum_accel += plant.accel_mps2();
        ++samples;
        abs_samples += plant.abs_active() ? 1 : 0;
        max_abs_slip = std::max({max_abs_slip, std::abs(plant.front_slip()), std::abs(plant.rear_slip())});
      }
      if (plant.time_s() > 20.0) break;
    }
    REQUIRE(plant.speed_mps() <= 3.0);
    REQUIRE(samples > 100);
    const double mean_decel = -sum_accel / samples;
    CHECK(mean_decel > 0.9 * p.gravity_mps2 * mu_value);
    CHECK(mean_decel < 1.1 * p.gravity_mps2 * mu_value);
    CHECK(abs_samples == samples);  // the demand exceeds the friction: ABS limits throughout
    CHECK(max_abs_slip < 0.25);     // and keeps the slip near the peak, no lock
    CHECK(max_abs_slip > 0.1);
  }
}

TEST_CASE("without ABS the same full braking locks the wheels") {
  VehicleParams p;
  p.abs_min_speed_mps = 1e9;  // limiter never on
  VehiclePlant plant{p};
  const FrictionProfile mu = VehiclePlantConstant(0.4);
  plant.Reset(0.0, 60.0 / 3.6);
  for (int i = 0; i < 1000; ++i) plant.Step(-15.0, kDt, mu);
  CHECK(plant.front_wheel_speed_radps() == 0.0);
  CHECK(plant.front_slip() < -0.9);
  CHECK_FALSE(plant.abs_active());
}

TEST_CASE("braking pitches the nose down and moves load to the front axle") {
  const VehicleParams p;
  VehiclePlant plant{p};
  const FrictionProfile mu = VehiclePlantConstant(0.8);
  plant.Reset(0.0, 25.0);
  const double static_front = p.static_front_load_N();
  double max_pitch = 0.0;
  for (int i = 0; i < 2500; ++i) {
    plant.Step(-6.0, kDt, mu);
    max_pitch = std::max(max_pitch, plant.pitch_rad());
  }
  CHECK(plant.pitch_rad() > 0.0);
  CHECK(plant.front_load_N() > static_front);
  CHECK(plant.rear_load_N() < p.static_rear_load_N());
  CHECK(plant.front_load_N() + plant.rear_load_N() == Approx(p.mass_kg * p.gravity_mps2));
  // After the pitch mode has settled: the steady load transfer m a_x h / L, with a_x the
  // tyre (tangential) deceleration.
  const double a_tyre = -(plant.front_tire_force_N() + plant.rear_tire_force_N()) / p.mass_kg;
  CHECK(a_tyre == Approx(6.0).epsilon(0.03));
  const double transfer = p.mass_kg * a_tyre * p.cog_height_m / p.wheelbase_m;
  CHECK(plant.front_load_N() - static_front == Approx(transfer).epsilon(0.05));
  CHECK(max_pitch < 0.1);  // a few degrees, not a flip
}

TEST_CASE("standstill with a braking command is stable") {
  const VehicleParams p;
  VehiclePlant plant{p};
  const FrictionProfile mu = VehiclePlantConstant(0.8);
  plant.Reset(0.0, 10.0);
  while (plant.speed_mps() > 1e-3 && plant.time_s() < 10.0) plant.Step(-5.0, kDt, mu);
  REQUIRE(plant.speed_mps() <= 1e-3);
  const double stop_position = plant.position_m();
  double max_speed = 0.0, min_speed = 0.0, max_wheel = 0.0;
  int sign_changes = 0;
  double prev_accel = 0.0;
  for (int i = 0; i < 5000; ++i) {  // 5 s
    plant.Step(-5.0, kDt, mu);
    max_speed = std::max(max_speed, plant.speed_mps());
    min_speed = std::min(min_speed, plant.speed_mps());
    max_wheel = std::max(
        {max_wheel, std::abs(plant.front_wheel_speed_radps()), std::abs(plant.rear_wheel_speed_radps())});
    if (i > 0 && std::abs(plant.accel_mps2()) > 1e-6 && prev_accel * plant.accel_mps2() < 0.0) ++sign_changes;
    if (std::abs(plant.accel_mps2()) > 1e-6) prev_accel = plant.accel_mps2();
  }
  CHECK(max_speed < 1e-3);
  CHECK(min_speed > -1e-6);  // never rolls backwards
  CHECK(std::abs(plant.position_m() - stop_position) < 0.01);
  CHECK(max_wheel < 1e-9);   // the brakes hold the wheels
  CHECK(sign_changes == 0);  // no oscillation of the body speed
  CHECK(std::abs(plant.accel_mps2()) < 1e-6);
  CHECK(std::abs(plant.pitch_rate_radps()) < 1e-3);  // the stop pitch-back has died out
}

TEST_CASE("a moderate demand is tracked and the plant follows the particle model") {
  const VehicleParams p;
  VehiclePlant plant{p};
  const FrictionProfile mu = VehiclePlantConstant(0.8);
  const double v0 = 25.0, demand = -3.0;
  plant.Reset(0.0, v0);
  // Independent reference: particle model (3) with τ_av = actuator lag, k_d of the plant,
  // a_v(0) = 0 (actuators at zero), integrated with small explicit Euler steps.
  const double tau = p.actuator_time_constant_s, k_d = p.drag_per_m();
  double v_ref = v0, a_ref = 0.0, s_ref = 0.0, max_speed_error = 0.0, max_pos_error = 0.0;
  for (int i = 1; i <= 4000; ++i) {
    plant.Step(demand, kDt, mu);
    for (int j = 0; j < 10; ++j) {
      const double h = kDt / 10.0;
      s_ref += h * v_ref;
      const double dv = a_ref - k_d * v_ref * v_ref;
      a_ref += h * (demand - a_ref) / tau;
      v_ref += h * dv;
    }
    max_speed_error = std::max(max_speed_error, std::abs(plant.speed_mps() - v_ref));
    max_pos_error = std::max(max_pos_error, std::abs(plant.position_m() - s_ref));
    if (plant.time_s() > 1.0 && i % 250 == 0) {
      CHECK(plant.tangential_accel_mps2() == Approx(demand).epsilon(0.05));
      CHECK(plant.accel_mps2() == Approx(demand - k_d * plant.speed_mps() * plant.speed_mps()).epsilon(0.05));
    }
  }
  CHECK_FALSE(plant.abs_active());
  CHECK(max_speed_error < 0.03);  // m/s over 4 s
  CHECK(max_pos_error < 0.05);    // m
}

TEST_CASE("each axle reads the true friction at its own road position") {
  const VehicleParams p;
  const double boundary = 50.0;
  const double s0 = boundary + 0.5;  // front axle beyond the boundary, rear axle before it
  for (bool low_ahead : {true, false}) {
    CAPTURE(low_ahead);
    const FrictionProfile mu = low_ahead ? StepAt(boundary, 0.8, 0.0) : StepAt(boundary, 0.0, 0.8);
    VehiclePlant plant{p};
    plant.Reset(s0, 5.0);
    for (int i = 0; i < 60; ++i) plant.Step(-8.0, kDt, mu);  // 0.3 m travelled
    REQUIRE(plant.front_axle_position_m() > boundary + 0.5);
    REQUIRE(plant.rear_axle_position_m() < boundary - 0.5);
    if (low_ahead) {
      CHECK(plant.front_tire_force_N() == 0.0);
      CHECK(plant.rear_tire_force_N() < -1000.0);
    } else {
      CHECK(plant.front_tire_force_N() < -1000.0);
      CHECK(plant.rear_tire_force_N() == 0.0);
    }
  }
}

TEST_CASE("braking distance converges with the step size") {
  const VehicleParams p;
  const FrictionProfile mu = VehiclePlantConstant(0.4);
  auto distance = [&](double dt) {
    VehiclePlant plant{p};
    plant.Reset(0.0, 20.0);
    while (plant.speed_mps() > 0.5) {
      plant.Step(-15.0, dt, mu);
      if (plant.time_s() > 20.0) break;
    }
    return plant.position_m();
  };
  const double coarse = distance(1e-3);
  const double fine = distance(1e-4);
  CHECK(coarse == Approx(fine).margin(0.05));
  // Rough magnitude: V0²/(2 g μ) plus the lag distance ≈ V0 τ.
  const double nominal = 20.0 * 20.0 / (2.0 * p.gravity_mps2 * 0.4);
  CHECK(fine > nominal);
  CHECK(fine < nominal + 20.0 * p.actuator_time_constant_s + 1.0);
}

TEST_CASE("rear-wheel drive with traction control accelerates at the rear friction limit") {
  const VehicleParams p;
  VehiclePlant plant{p};
  const FrictionProfile mu = VehiclePlantConstant(0.3);
  plant.Reset(0.0, 10.0);
  for (int i = 0; i < 2000; ++i) plant.Step(3.0, kDt, mu);
  // Undriven front axle: only the force that spins its wheels up, 2 J_w ω̇ / r ≈ 30 N.
  CHECK(plant.front_tire_force_N() == Approx(0.0).margin(100.0));
  CHECK(plant.abs_active());
  CHECK(plant.rear_slip() == Approx(p.abs_target_slip).margin(0.02));
  CHECK(plant.rear_tire_force_N() == Approx(0.3 * plant.rear_load_N()).epsilon(0.02));
}

TEST_CASE("two plants fed the same inputs evolve identically") {
  const FrictionProfile mu = StepAt(30.0, 0.8, 0.3);
  VehiclePlant a{VehicleParams{}}, b{VehicleParams{}};
  a.Reset(0.0, 20.0);
  b.Reset(0.0, 20.0);
  for (int i = 0; i < 4000; ++i) {
    const double command = i < 1000 ? 0.5 : -12.0;
    a.Step(command, kDt, mu);
    b.Step(command, kDt, mu);
  }
  CHECK(a.position_m() == b.position_m());
  CHECK(a.speed_mps() == b.speed_mps());
  CHECK(a.pitch_rad() == b.pitch_rad());
  CHECK(a.front_slip() == b.front_slip());
}

TEST_CASE("near the friction limit the unlimited axle makes up for the ABS-limited one") {
  // μ = 1, demand −9 m/s²: with the fixed 65/35 split the rear axle (unloaded by the
  // load transfer) reaches its limit first; the PI keeps integrating and the front axle
  // delivers the rest.
  VehicleParams p;
  p.electronic_brake_distribution = false;
  VehiclePlant plant{p};
  const FrictionProfile mu = VehiclePlantConstant(1.0);
  plant.Reset(0.0, 25.0);
  for (int i = 0; i < 2000; ++i) plant.Step(-9.0, kDt, mu);
  CHECK(plant.abs_rear_active());
  CHECK_FALSE(plant.abs_front_active());
  CHECK(plant.tangential_accel_mps2() == Approx(-9.0).epsilon(0.015));
}

TEST_CASE("with EBD a demand just below the friction limit is delivered without ABS") {
  // μ = 0.84, demand −0.8 g: the load-proportional split uses both axles equally, so
  // neither saturates and the demand is tracked (with the fixed 65/35 split the rear axle
  // would be ABS-limited here and the plant would fall short).
  const VehicleParams p;
  VehiclePlant plant{p};
  const FrictionProfile mu = VehiclePlantConstant(0.84);
  plant.Reset(0.0, 25.0);
  const double demand = -0.8 * p.gravity_mps2;
  for (int i = 0; i < 1500; ++i) plant.Step(demand, kDt, mu);
  CHECK_FALSE(plant.abs_active());
  CHECK(plant.tangential_accel_mps2() == Approx(demand).epsilon(0.01));
}
