// Shared helpers for the controller tests: hand-made MPC problems and an independent
// check of a plan against every constraint of (40).
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "controller/mpc_problem.h"
#include "controller/mpc_solver.h"
#include "controller/particle_model.h"

namespace fasp::controller::testing {

/// Standard-normal quantiles (reference values, 10 significant digits).
inline constexpr double kZ90 = 1.2815515655446004;  // z_{0.90}
inline constexpr double kZ95 = 1.6448536269514722;  // z_{0.95}
inline constexpr double kZ975 = 1.959963984540054;  // z_{0.975}
inline constexpr double kZ99 = 2.3263478740408408;  // z_{0.99}

/// The §IX damp-road problem at one state: uniform m_lower, V_ref = 70 km/h.
inline MpcProblem UniformProblem(double mu_lower, double v0_mps, double a0_mps2 = 0.0) {
  MpcProblem p;
  p.Resize(20);
  p.step_m = 0.5;
  p.drag_per_m = 2.3e-4;
  p.lag_s = 0.2;
  p.min_speed_mps = 0.5;
  p.initial_speed_mps = v0_mps;
  p.initial_accel_mps2 = a0_mps2;
  std::fill(p.ref_speed_mps.begin(), p.ref_speed_mps.end(), 70.0 / 3.6);
  std::fill(p.max_speed_mps.begin(), p.max_speed_mps.end(), 80.0 / 3.6);
  std::fill(p.mu_lower.begin(), p.mu_lower.end(), mu_lower);
  return p;
}

/// Checks a plan independently of the solver: dynamics (40b) re-integrated with Rk4Step
/// to `dyn_tol`, every bound (40c)-(40e), the terminal constraint (40f) and x_0 (40g)
/// to `bound_tol`.
inline void CheckPlan(const MpcProblem& p, const MpcSolution& s, double dyn_tol = 1e-8,
                      double bound_tol = 1e-6) {
  const int n = p.intervals;
  REQUIRE(s.speed_mps.size() == static_cast<std::size_t>(n + 1));
  REQUIRE(s.accel_mps2.size() == static_cast<std::size_t>(n + 1));
  REQUIRE(s.command_mps2.size() == static_cast<std::size_t>(n));
  REQUIRE(s.slack.size() == static_cast<std::size_t>(n));
  CHECK(s.speed_mps[0] == p.initial_speed_mps);
  CHECK(s.accel_mps2[0] == p.initial_accel_mps2);
  const double g = p.gravity_mps2;
  for (int i = 0; i < n; ++i) {
    double vn = 0.0, an = 0.0;
    Rk4Step(p, s.speed_mps[i], s.accel_mps2[i], s.command_mps2[i], &vn, &an);
    INFO("stage " << i);
    CHECK(std::abs(s.speed_mps[i + 1] - vn) <= dyn_tol);
    CHECK(std::abs(s.accel_mps2[i + 1] - an) <= dyn_tol);
    CHECK(std::abs(s.command_mps2[i]) <= g * p.mu_lower[i] + bound_tol);
    CHECK(s.slack[i] >= -bound_tol);
    CHECK(s.slack[i] <= 1.0 + bound_tol);
    const double comfort = p.comfort_accel_mps2 + (g * p.mu_lower[i] - p.comfort_accel_mps2) * s.slack[i];
    CHECK(std::abs(s.accel_mps2[i]) <= comfort + bound_tol);
  }
  for (int k = 1; k <= n; ++k) {
    INFO("node " << k);
    CHECK(s.speed_mps[k] >= p.min_speed_mps - bound_tol);
    CHECK(s.speed_mps[k] <= p.max_speed_mps[k] + bound_tol);
  }
  if (p.terminal == TerminalKind::kTailBound)
    CHECK(s.speed_mps[n] * s.speed_mps[n] <= p.terminal_speed_sq_bound + bound_tol);
  if (p.terminal == TerminalKind::kInHorizonStop)
    CHECK(s.speed_mps[p.stop_node] <= p.stop_speed_mps + bound_tol);
  CHECK(std::abs(s.objective - Objective(p, s.speed_mps, s.command_mps2, s.slack)) <=
        1e-9 * (1.0 + std::abs(s.objective)));
}

struct CruiseResult {
  double speed_mps = 0.0;
  int failures = 0;
};

/// Closed loop on the MPC's own prediction model (3) in time at 20 Hz: each update
/// re-solves `problem` (same per-node data, new x_init), applies u_0 for 0.05 s (RK4 of (3)
/// in time, controller/particle_model.h, 10 substeps) and warm-starts from the previous plan. Returns the
/// final speed.
inline CruiseResult Cruise(MpcSolver& solver, MpcProblem problem, int updates) {
  CruiseResult r;
  MpcSolution plan, warm;
  bool have_warm = false;
  double v = problem.initial_speed_mps, a = problem.initial_accel_mps2;
  const double dt = 0.05 / 10;
  for (int k = 0; k < updates; ++k) {
    problem.initial_speed_mps = v;
    problem.initial_accel_mps2 = a;
    solver.Solve(problem, have_warm ? &warm : nullptr, &plan);
    if (!plan.ok()) {
      ++r.failures;
      have_warm = false;
      continue;
    }
    const double u = plan.command_mps2[0];
    ParticleState x{0.0, v, a};
    for (int j = 0; j < 10; ++j) x = ParticleRk4Step(problem.drag_per_m, problem.lag_s, dt, x, u);
    v = x.speed_mps;
    a = x.accel_mps2;
    warm = plan;
    ShiftSolution(&warm);
    have_warm = true;
  }
  r.speed_mps = v;
  return r;
}

}  // namespace fasp::controller::testing
