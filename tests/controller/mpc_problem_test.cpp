// MpcProblem (40): sizing, validation, the RK4 step of (6) and the objective (40a).
#include "controller/mpc_problem.h"

#include <cmath>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "controller/mpc_solver.h"
#include "controller/particle_model.h"
#include "controller/rk4_internal.h"
#include "mpc_test_util.h"

namespace fc = fasp::controller;
using fc::testing::UniformProblem;

TEST_CASE("Resize sizes the per-node vectors to N+1 and Validate accepts defaults") {
  fc::MpcProblem p;
  p.Resize(20);
  CHECK(p.ref_speed_mps.size() == 21);
  CHECK(p.max_speed_mps.size() == 21);
  CHECK(p.mu_lower.size() == 21);
  auto q = UniformProblem(0.6, 15.0);
  CHECK_NOTHROW(q.Validate());
}

TEST_CASE("Validate names the bad field") {
  auto p = UniformProblem(0.6, 15.0);
  p.step_m = -1.0;
  CHECK_THROWS_WITH(p.Validate(), Catch::Contains("step_m"));
  p = UniformProblem(0.6, 15.0);
  p.mu_lower.pop_back();
  CHECK_THROWS_WITH(p.Validate(), Catch::Contains("mu_lower.size()"));
  p = UniformProblem(0.6, 15.0);
  p.terminal = fc::TerminalKind::kInHorizonStop;
  p.stop_node = 0;
  p.stop_speed_mps = 1.0;
  CHECK_THROWS_WITH(p.Validate(), Catch::Contains("stop_node"));
  p = UniformProblem(0.6, 15.0);
  p.weights.jerk = -1.0;
  CHECK_THROWS_AS(p.Validate(), std::invalid_argument);
  CHECK_THROWS_AS(p.Resize(1), std::invalid_argument);
}

TEST_CASE("Rk4Step matches the exact spatial solution for constant acceleration") {
  // k_d = 0 and u = a_v: a_v stays constant, V(s)² = V0² + 2 a s exactly.
  auto p = UniformProblem(0.6, 15.0);
  p.drag_per_m = 0.0;
  for (double a : {-6.0, -2.0, 0.0, 1.5}) {
    double v = 15.0, acc = a;
    for (int i = 0; i < 20; ++i) {
      double vn, an;
      fc::Rk4Step(p, v, acc, a, &vn, &an);
      v = vn;
      acc = an;
    }
    const double exact = std::sqrt(15.0 * 15.0 + 2.0 * a * 10.0);
    CHECK(acc == Approx(a).margin(1e-12));
    CHECK(v == Approx(exact).epsilon(1e-7));
  }
}

TEST_CASE("Rk4Step converges to a fine-step integration of (6) at fourth order") {
  auto p = UniformProblem(0.6, 15.0);
  p.drag_per_m = 1e-3;
  const double v0 = 12.0, a0 = -1.0, u = -5.0;
  auto integrate = [&](double h, int steps) {
    fc::MpcProblem q = p;
    q.step_m = h;
    double v = v0, a = a0;
    for (int i = 0; i < steps; ++i) {
      double vn, an;
      fc::Rk4Step(q, v, a, u, &vn, &an);
      v = vn;
      a = an;
    }
    return std::pair{v, a};
  };
  const auto ref = integrate(0.5 / 512, 512);
  const auto one = integrate(0.5, 1);
  const auto two = integrate(0.25, 2);
  const double e1 = std::abs(one.first - ref.first), e2 = std::abs(two.first - ref.first);
  CHECK(e1 < 1e-3);
  CHECK(e1 / e2 > 12.0);  // ≈ 16 for a fourth-order method
}

TEST_CASE("Jet2 RK4 values equal the double RK4") {
  namespace fi = fasp::controller::internal;
  auto p = UniformProblem(0.6, 15.0);
  double vn, an;
  fc::Rk4Step(p, 14.0, -3.0, -6.0, &vn, &an);
  fi::Jet2 jv, ja;
  fi::Rk4(p.drag_per_m, p.lag_s, p.step_m, fi::Jet2::Variable(14.0, 0), fi::Jet2::Variable(-3.0, 1),
          fi::Jet2::Variable(-6.0, 2), &jv, &ja);
  CHECK(jv.v == vn);
  CHECK(ja.v == an);
}

TEST_CASE("Objective evaluates (40a) term by term") {
  auto p = UniformProblem(0.6, 15.0);
  const int n = p.intervals;
  std::vector<double> v(n + 1), u(n), e(n);
  double expect = 0.0;
  for (int i = 0; i <= n; ++i) {
    v[i] = 10.0 + 0.1 * i;
    expect += p.weights.speed * std::pow(v[i] - 70.0 / 3.6, 2) * p.step_m;
  }
  for (int i = 0; i < n; ++i) {
    u[i] = -0.2 * i;
    e[i] = 0.01 * i;
    expect += (p.weights.slack * e[i] * e[i] + p.weights.input * u[i] * u[i]) * p.step_m;
  }
  for (int i = 0; i + 1 < n; ++i) expect += p.weights.jerk * 0.04 / p.step_m;
  CHECK(fc::Objective(p, v, u, e) == Approx(expect).epsilon(1e-13));
}

TEST_CASE("ShiftSolution moves every node one step forward, last repeated") {
  fc::MpcSolution s;
  s.speed_mps = {1, 2, 3};
  s.accel_mps2 = {4, 5, 6};
  s.command_mps2 = {7, 8};
  s.slack = {0.1, 0.2};
  fc::ShiftSolution(&s);
  CHECK(s.speed_mps == std::vector<double>{2, 3, 3});
  CHECK(s.accel_mps2 == std::vector<double>{5, 6, 6});
  CHECK(s.command_mps2 == std::vector<double>{8, 8});
  CHECK(s.slack == std::vector<double>{0.2, 0.2});
}

TEST_CASE("ShiftWarmStart maps node 0 to the distance travelled and node N to the plan's last node") {
  // Plan on N = 4 nodes of 0.5 m with affine node values, so linear interpolation is exact.
  auto p = UniformProblem(0.5, 10.0);
  p.Resize(4);
  fc::MpcSolution plan;
  for (int i = 0; i <= 4; ++i) {
    plan.speed_mps.push_back(10.0 - i);
    plan.accel_mps2.push_back(0.5 * i);
  }
  plan.command_mps2 = {-1.0, -2.0, -3.0, -4.0};
  plan.slack = {0.0, 0.1, 0.2, 0.3};
  plan.multipliers_per_node = 2;
  plan.multipliers_backend = "fast";
  for (int i = 0; i <= 4; ++i) {
    plan.multipliers.push_back(100.0 + i);
    plan.multipliers.push_back(-3.0 * i);
  }
  fc::MpcSolution warm;
  SECTION("no distance: the plan itself") {
    fc::ShiftWarmStart(p, plan, 0.0, &warm);
    CHECK(warm.speed_mps == plan.speed_mps);
    CHECK(warm.accel_mps2 == plan.accel_mps2);
    CHECK(warm.command_mps2 == plan.command_mps2);
    CHECK(warm.multipliers == plan.multipliers);
    CHECK(warm.multipliers_backend == "fast");
    CHECK(warm.multipliers_per_node == 2);
  }
  SECTION("0.75 m = 1.5 nodes: f_j = 1.5 + j (4 - 1.5)/4") {
    fc::ShiftWarmStart(p, plan, 0.75, &warm);
    for (int j = 0; j <= 4; ++j) {
      const double f = 1.5 + j * 2.5 / 4.0;
      INFO("node " << j);
      CHECK(warm.speed_mps[j] == Approx(10.0 - f).epsilon(1e-14));
      CHECK(warm.accel_mps2[j] == Approx(0.5 * f).epsilon(1e-14));
      CHECK(warm.multipliers[2 * j] == Approx(100.0 + f).epsilon(1e-14));
      CHECK(warm.multipliers[2 * j + 1] == Approx(-3.0 * f).epsilon(1e-14));
      // Commands exist for stages 0..N-1: held at u_{N-1} beyond f = N - 1.
      if (j < 4) CHECK(warm.command_mps2[j] == Approx(f >= 3.0 ? -4.0 : -1.0 - f).epsilon(1e-14));
    }
    CHECK(warm.speed_mps[4] == plan.speed_mps[4]);  // the terminal node stays the last one
  }
  SECTION("a plan without multipliers gives none, inconsistent sizes throw") {
    plan.multipliers.clear();
    fc::ShiftWarmStart(p, plan, 0.25, &warm);
    CHECK(warm.multipliers.empty());
    CHECK(warm.multipliers_per_node == 0);
    CHECK(warm.multipliers_backend.empty());
    plan.command_mps2.pop_back();
    CHECK_THROWS_AS(fc::ShiftWarmStart(p, plan, 0.25, &warm), std::invalid_argument);
  }
}

TEST_CASE("ParticleRk4Step matches the closed form of (3) without drag") {
  // k_d = 0: V̇ = a, ȧ = (u − a)/τ is linear, so with e = exp(−t/τ)
  // a(t) = u + (a0 − u) e, V(t) = V0 + u t + (a0 − u) τ (1 − e),
  // s(t) = s0 + V0 t + u t²/2 + (a0 − u) τ (t − τ (1 − e)).
  const double tau = 0.2, u = -6.0, a0 = 1.0, v0 = 20.0, s0 = 3.0;
  fc::ParticleState x{s0, v0, a0};
  const double h = 0.005;
  for (int k = 0; k < 200; ++k) x = fc::ParticleRk4Step(0.0, tau, h, x, u);
  const double t = 200 * h, e = std::exp(-t / tau);
  CHECK(x.accel_mps2 == Approx(u + (a0 - u) * e).margin(1e-9));
  CHECK(x.speed_mps == Approx(v0 + u * t + (a0 - u) * tau * (1.0 - e)).margin(1e-9));
  CHECK(x.position_m ==
        Approx(s0 + v0 * t + 0.5 * u * t * t + (a0 - u) * tau * (t - tau * (1.0 - e))).margin(1e-9));
  // With drag, V̇ = a − k_d V|V| at the state, and a held demand equals the function form.
  CHECK(fc::ParticleSpeedRate(2e-4, -10.0, 0.0) == Approx(2e-4 * 100.0));
  const fc::ParticleState y = fc::ParticleRk4Step(2.3e-4, tau, h, {0.0, 15.0, -1.0}, -3.0);
  const fc::ParticleState z =
      fc::ParticleRk4Step(2.3e-4, tau, h, {0.0, 15.0, -1.0}, -3.0, [](double) { return -3.0; });
  CHECK(y.position_m == z.position_m);
  CHECK(y.speed_mps == z.speed_mps);
  CHECK(y.accel_mps2 == z.accel_mps2);
}

TEST_CASE("MakeSolver knows ipopt and rejects unknown names listing the allowed ones") {
  CHECK(fc::MakeSolver("ipopt")->name() == "ipopt");
  CHECK_THROWS_WITH(fc::MakeSolver("cplex"), Catch::Contains("\"ipopt\", \"fast\""));
  CHECK_THROWS_AS(fc::MakeSolver("cplex"), std::invalid_argument);
  CHECK(fc::ToString(fc::SolveStatus::kSuccess) == "solved");
  CHECK(fc::ToString(fc::SolveStatus::kInfeasible) == "infeasible");
  CHECK(fc::ToString(fc::SolveStatus::kIterationLimit) == "iteration_limit");
  CHECK(fc::ToString(fc::SolveStatus::kNonFinite) == "non_finite");
  CHECK(fc::ToString(fc::SolveStatus::kFailure) == "failure");
}
