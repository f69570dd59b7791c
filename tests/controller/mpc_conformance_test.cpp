// Solver conformance suite for MpcProblem (40), written once and run for every backend
// in backends.h: plans are checked independently (dynamics re-integrated with Rk4Step,
// every bound and terminal constraint), against the analytic tail bound (32) for
// spatially uniform friction, monotone in the risk, and failures are reported as status.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "backends.h"
#include "controller/mpc_solver.h"
#include "mpc_test_util.h"

namespace fc = fasp::controller;
using fc::testing::CheckPlan;
using fc::testing::kBackends;
using fc::testing::UniformProblem;

namespace {

constexpr double kG = 9.81;
constexpr double kVf = 5.0 / 3.6;
// §IX damp road: envelopes 0.6 / 1.0, mean 0.8, a0 = h / z_{0.975} (eq. 10).
constexpr double kMean = 0.8;
const double kA0 = 0.2 / fc::testing::kZ975;

// Spatially uniform friction, S* = 30 m, S = 10 m: L_tail = 20 m, m_W = g L m,
// σ_W = g L a0 (fully correlated), so (32) is V_f² + 2 g L (m − z a0).
fc::MpcProblem UniformTailProblem(double z, double v0_mps) {
  auto p = UniformProblem(kMean - z * kA0, v0_mps);
  p.terminal = fc::TerminalKind::kTailBound;
  p.terminal_speed_sq_bound = kVf * kVf + 2.0 * kG * 20.0 * (kMean - z * kA0);
  return p;
}

std::string_view Backend() {
  return GENERATE(from_range(std::begin(kBackends), std::end(kBackends)));
}

}  // namespace

TEST_CASE("conformance: a solved plan satisfies dynamics and every constraint") {
  const auto name = Backend();
  INFO("backend " << name);
  auto solver = fc::MakeSolver(name);
  fc::MpcSolution s;
  SECTION("tail bound active, braking from 60 km/h") {
    const auto p = UniformTailProblem(fc::testing::kZ90, 60.0 / 3.6);
    solver->Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    CheckPlan(p, s);
    CHECK(s.iterations > 0);
    CHECK(s.solve_time_s > 0.0);
  }
  SECTION("no terminal constraint, accelerating towards V_ref") {
    auto p = UniformProblem(0.3, 12.0);
    solver->Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    CheckPlan(p, s);
    CHECK(s.speed_mps.back() > 12.0);
  }
  SECTION("spatially varying friction and references, nonzero initial acceleration") {
    auto p = UniformProblem(0.4, 16.0, -1.0);
    for (int i = 0; i <= p.intervals; ++i) {
      p.mu_lower[i] = 0.4 - 0.01 * i;
      p.ref_speed_mps[i] = 15.0 + 0.2 * i;
      p.max_speed_mps[i] = p.ref_speed_mps[i] + 2.0;
    }
    p.terminal = fc::TerminalKind::kTailBound;
    p.terminal_speed_sq_bound = 15.0 * 15.0;
    solver->Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    CheckPlan(p, s);
  }
  SECTION("in-horizon stop at a node") {
    auto p = UniformProblem(0.9, 6.0);
    p.terminal = fc::TerminalKind::kInHorizonStop;
    p.stop_node = 20;
    p.stop_speed_mps = kVf;
    solver->Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    CheckPlan(p, s);
    CHECK(s.speed_mps[20] <= kVf + 1e-6);
  }
  SECTION("warm start from its own shifted solution gives the same constraints") {
    const auto p = UniformTailProblem(fc::testing::kZ90, 60.0 / 3.6);
    solver->Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    fc::MpcSolution warm = s, s2;
    solver->Solve(p, &warm, &s2);
    REQUIRE(s2.ok());
    CheckPlan(p, s2);
    CHECK(s2.objective == Approx(s.objective).epsilon(1e-6));
  }
}

TEST_CASE("conformance: terminal speed equals the analytic uniform-friction tail bound") {
  const auto name = Backend();
  INFO("backend " << name);
  auto solver = fc::MakeSolver(name);
  fc::MpcSolution s;
  for (double z : {fc::testing::kZ99, fc::testing::kZ95, fc::testing::kZ90}) {
    // V_ref = 70 km/h is well above what the risk allows at S* = 30 m.
    const auto p = UniformTailProblem(z, 60.0 / 3.6);
    solver->Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    const double analytic = std::sqrt(kVf * kVf + 2.0 * kG * 20.0 * (kMean - z * kA0));
    INFO("z " << z);
    CHECK(std::abs(s.speed_mps.back() - analytic) <= 1e-4);
  }
}

TEST_CASE("conformance: higher risk gives a higher planned cruising speed") {
  const auto name = Backend();
  INFO("backend " << name);
  auto solver = fc::MakeSolver(name);
  // z_{1−α} for α = 1, 5, 10, 50, 99 %.
  const double zs[] = {fc::testing::kZ99, fc::testing::kZ95, fc::testing::kZ90, 0.0, -fc::testing::kZ99};
  double previous = 0.0;
  for (double z : zs) {
    // Cruise phase of §IX with S* = 30 m held constant: closed loop on the prediction
    // model at 20 Hz for 3 s from 60 km/h; the cruising speed is the final speed.
    fc::testing::CruiseResult r = fc::testing::Cruise(*solver, UniformTailProblem(z, 60.0 / 3.6), 60);
    REQUIRE(r.failures == 0);
    INFO("z " << z << " cruise " << r.speed_mps);
    CHECK(r.speed_mps > previous + 0.05);
    CHECK(r.speed_mps <= 70.0 / 3.6 + 1e-6);
    previous = r.speed_mps;
  }
}

TEST_CASE("conformance: speed never drops below V_min even when braking hard") {
  const auto name = Backend();
  auto solver = fc::MakeSolver(name);
  auto p = UniformProblem(1.0, 3.0);
  std::fill(p.ref_speed_mps.begin(), p.ref_speed_mps.end(), 0.0);
  p.weights.input = 0.0;
  fc::MpcSolution s;
  solver->Solve(p, nullptr, &s);
  REQUIRE(s.ok());
  CheckPlan(p, s);
  for (double v : s.speed_mps) CHECK(v >= p.min_speed_mps - 1e-6);
  CHECK(*std::min_element(s.speed_mps.begin(), s.speed_mps.end()) < 1.0);
}

TEST_CASE("conformance: an infeasible terminal bound returns a failure status") {
  const auto name = Backend();
  auto solver = fc::MakeSolver(name);
  auto p = UniformProblem(0.6, 16.0);
  p.terminal = fc::TerminalKind::kTailBound;
  p.terminal_speed_sq_bound = -5.0;  // right side of (32) below V_min²
  fc::MpcSolution s;
  solver->Solve(p, nullptr, &s);
  CHECK_FALSE(s.ok());
  CHECK(s.status != fc::SolveStatus::kSuccess);
  // Stopping from 16 m/s within 10 m at m_lower = 0.2 is impossible too.
  auto q = UniformProblem(0.2, 16.0);
  q.terminal = fc::TerminalKind::kInHorizonStop;
  q.stop_node = 20;
  q.stop_speed_mps = kVf;
  solver->Solve(q, nullptr, &s);
  CHECK_FALSE(s.ok());
}

TEST_CASE("conformance: non-finite problem data is a status, misuse throws") {
  const auto name = Backend();
  auto solver = fc::MakeSolver(name);
  auto p = UniformProblem(0.6, 16.0);
  p.mu_lower[3] = std::numeric_limits<double>::quiet_NaN();
  fc::MpcSolution s;
  REQUIRE_NOTHROW(solver->Solve(p, nullptr, &s));
  CHECK(s.status == fc::SolveStatus::kNonFinite);
  auto q = UniformProblem(0.6, 16.0);
  q.ref_speed_mps.resize(3);
  CHECK_THROWS_AS(solver->Solve(q, nullptr, &s), std::invalid_argument);
}

TEST_CASE("conformance: consecutive solves with changing bounds and fixed inputs") {
  // Same structure solved repeatedly with different data, including nodes where
  // m_lower = 0 pins u_i = 0 (a fixed variable), then back: each plan must satisfy its own
  // problem.
  const auto name = Backend();
  auto solver = fc::MakeSolver(name);
  fc::MpcSolution s;
  for (int round = 0; round < 4; ++round) {
    auto p = UniformProblem(0.5 + 0.1 * round, 15.0);
    if (round % 2 == 1) {
      p.mu_lower[3] = 0.0;
      p.mu_lower[4] = 0.0;
    }
    p.terminal = fc::TerminalKind::kTailBound;
    p.terminal_speed_sq_bound = 195.0 + 5.0 * round;
    solver->Solve(p, round > 0 ? &s : nullptr, &s);
    INFO("round " << round);
    REQUIRE(s.ok());
    CheckPlan(p, s);
    if (round % 2 == 1) {
      CHECK(std::abs(s.command_mps2[3]) <= 1e-9);
      CHECK(std::abs(s.command_mps2[4]) <= 1e-9);
    }
  }
}

TEST_CASE("conformance: a cold solve does not depend on the solver's history") {
  const auto name = Backend();
  auto fresh = fc::MakeSolver(name);
  auto used = fc::MakeSolver(name);
  fc::MpcSolution a, b, scratch;
  // History: a few warm-started solves of other problems.
  for (int k = 0; k < 3; ++k) {
    auto q = UniformTailProblem(fc::testing::kZ95, 15.0 + 0.5 * k);  // same structure
    used->Solve(q, k > 0 ? &scratch : nullptr, &scratch);
    REQUIRE(scratch.ok());
  }
  const auto p = UniformTailProblem(fc::testing::kZ90, 60.0 / 3.6);
  fresh->Solve(p, nullptr, &a);
  used->Solve(p, nullptr, &b);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(a.iterations == b.iterations);
  CHECK(a.speed_mps == b.speed_mps);
  CHECK(a.command_mps2 == b.command_mps2);
}

TEST_CASE("conformance: every solve ends within its iteration and time budgets") {
  const auto name = Backend();
  INFO("backend " << name);
  // A cold solve of the §IX braking problem needs several iterations.
  auto p = UniformTailProblem(fc::testing::kZ90, 60.0 / 3.6);
  fc::MpcSolution s;
  {
    auto solver = fc::testing::MakeBackend(name, {1, 10.0});
    solver->Solve(p, nullptr, &s);
    CHECK(s.status == fc::SolveStatus::kIterationLimit);
    CHECK(s.iterations <= 1);
    CHECK(s.speed_mps.size() == static_cast<std::size_t>(p.intervals + 1));
  }
  // Generous budget: the same problem is solved (the budget does not change results).
  fc::MpcSolution full;
  {
    auto solver = fc::testing::MakeBackend(name, {200, 10.0});
    fc::MpcSolution ref;
    auto plain = fc::MakeSolver(name);
    solver->Solve(p, nullptr, &full);
    plain->Solve(p, nullptr, &ref);
    REQUIRE(full.ok());
    CHECK(full.speed_mps == ref.speed_mps);
    CheckPlan(p, full);
  }
  {
    // A budget far below one iteration's time: the solve stops at the first check that sees
    // it spent, with an iteration-limit status, well before the full solve's iteration count.
    // (Ipopt reads the process CPU clock, whose readings can lag by a few iterations on a
    // loaded machine: "at its first check" cannot be asserted exactly.)
    auto solver = fc::testing::MakeBackend(name, {1000, 1e-12});
    solver->Solve(p, nullptr, &s);
    INFO("time-limited iterations " << s.iterations << ", full solve " << full.iterations);
    CHECK(s.status == fc::SolveStatus::kIterationLimit);
    CHECK(s.iterations < full.iterations);
    CHECK(s.speed_mps.size() == static_cast<std::size_t>(p.intervals + 1));
  }
}

TEST_CASE("conformance: a problem whose RK4 step amplifies (tiny τ_av) ends with a status") {
  // controller.lag_s = 0.00015 s, inside the documented range (0, inf): δs/(τ_av V) ≈ 200
  // ≫ 2.785, RK4's real stability limit: the discrete lag mode grows by ~1e8 per node.
  // Whatever the backend makes of it, it returns within its default budget with a status
  // (no hang, no throw), and a plan it calls solved satisfies (40).
  const auto name = Backend();
  INFO("backend " << name);
  auto solver = fc::MakeSolver(name);
  for (double lag : {1.5e-4, 1e-3, 1e-2}) {
    auto p = UniformTailProblem(fc::testing::kZ90, 60.0 / 3.6);
    p.lag_s = lag;
    fc::MpcSolution s;
    REQUIRE_NOTHROW(solver->Solve(p, nullptr, &s));
    INFO("lag " << lag << " status " << fc::ToString(s.status) << " iterations " << s.iterations);
    CHECK(s.iterations <= 300);
    if (s.ok()) CheckPlan(p, s);
  }
}

namespace {

// Two problems met by the closed loop (steep friction steps), written inline:
// the §IX road with a Matérn field and an ice patch (0.1–0.3) from 72 m with a hard step,
// ego at 62.5 m braking at −5.6 m/s² (m_lower 0.669 → 0.135 at nodes 19–20); and the §X
// ACC road with its snow→ice step made hard (0.335 → 0.135 from node 18), lead braking.
// Data as the supervisor built them (bench/solver_failures_bench --dump), rounded to 17
// significant digits.
fc::MpcProblem SteepStepProblem(double v0, double a0, double mu_before, int nodes_before, double mu_after,
                                double terminal_bound) {
  fc::MpcProblem p;
  p.Resize(20);
  p.step_m = 0.5;
  p.gravity_mps2 = 9.81;
  p.drag_per_m = 2.46e-4;
  p.lag_s = 0.15;
  p.comfort_accel_mps2 = 2.0;
  p.min_speed_mps = 0.5;
  p.weights = {1.0, 0.25, 10.0, 2.5};
  p.initial_speed_mps = v0;
  p.initial_accel_mps2 = a0;
  for (int i = 0; i <= 20; ++i) {
    p.ref_speed_mps[i] = 70.0 / 3.6;
    p.max_speed_mps[i] = 80.0 / 3.6;
    p.mu_lower[i] = i < nodes_before ? mu_before : mu_after;
  }
  p.terminal = fc::TerminalKind::kTailBound;
  p.terminal_speed_sq_bound = terminal_bound;
  return p;
}

struct SteepCase {
  const char* name;
  fc::MpcProblem problem;
  double least_feasible_bound;  // smallest V_N² bound (40) can meet, both backends (bisection)
};

std::vector<SteepCase> SteepCases() {
  return {{"AEB ice patch, hard step at 72 m",
           SteepStepProblem(12.856007359277401, -5.6023000376586456, 0.66922702910325738, 19,
                            0.13461351455162865, 42.964445058328359),
           44.07885},
          {"ACC snow to ice, hard step",
           SteepStepProblem(14.954371262252987, -3.2040524572803637, 0.33461351455162869, 18,
                            0.1346135145516287, 160.77324461846541),
           160.91289}};
}

// The supervisor's certificate (controller/supervisor.h, skip_certainly_infeasible): full
// braking u_i = −g m_i with a_v projected onto the (40d) limit at each node. Returns V_N².
double ProjectedFullBrakingSq(const fc::MpcProblem& p) {
  double v = p.initial_speed_mps, a = p.initial_accel_mps2;
  for (int i = 0; i < p.intervals; ++i) {
    double vn = 0.0, an = 0.0;
    fc::Rk4Step(p, v, a, -p.gravity_mps2 * p.mu_lower[i], &vn, &an);
    if (i + 1 < p.intervals)
      an = std::max(an, -std::max(p.comfort_accel_mps2, p.gravity_mps2 * p.mu_lower[i + 1]));
    v = vn;
    a = an;
  }
  return v * v;
}

}  // namespace

TEST_CASE(
    "conformance: a steep friction step entering the horizon is infeasible for every backend (issue 11)") {
  // Root cause of the closed-loop "solver failures" on steep steps: (40) itself has no
  // feasible point. (40d) caps |a_v| at max(a_cmax, g m_lower) node by node, so at the step
  // the acceleration state must already have risen to −max(a_cmax, g m_low); with the lag
  // (3) that costs braking before the step, and V_N² cannot reach the tail bound (32) that
  // was computed as if the deceleration followed m_lower instantly. Both backends agree on
  // the status and on the least feasible bound; the supervisor's full-braking certificate
  // projects a_v onto the (40d) limit instantly, so it cannot prove these infeasible.
  const auto name = Backend();
  INFO("backend " << name);
  auto solver = fc::MakeSolver(name);
  for (const SteepCase& c : SteepCases()) {
    INFO(c.name);
    const fc::MpcProblem& p = c.problem;
    fc::MpcSolution s;
    solver->Solve(p, nullptr, &s);
    CHECK(s.status == fc::SolveStatus::kInfeasible);
    // The certificate's relaxation reaches the bound: it cannot skip this problem.
    CHECK(ProjectedFullBrakingSq(p) < p.terminal_speed_sq_bound);
    // Just above the least feasible bound: solved, and the plan satisfies (40).
    auto above = p;
    above.terminal_speed_sq_bound = c.least_feasible_bound + 0.02;
    solver->Solve(above, nullptr, &s);
    REQUIRE(s.ok());
    CheckPlan(above, s);
    CHECK(s.speed_mps[20] * s.speed_mps[20] > c.least_feasible_bound - 0.03);
    // Just below it: infeasible.
    auto below = p;
    below.terminal_speed_sq_bound = c.least_feasible_bound - 0.02;
    solver->Solve(below, nullptr, &s);
    CHECK(s.status == fc::SolveStatus::kInfeasible);
    // Without the pointwise acceleration cap (40d) the original bound is met: the cap at
    // the step is what makes the problem infeasible.
    auto no_cap = p;
    no_cap.comfort_accel_mps2 = 50.0;
    solver->Solve(no_cap, nullptr, &s);
    REQUIRE(s.ok());
    CheckPlan(no_cap, s);
  }
}
