// Tests of the fast MPC backend (controller/fast_solver.h) for problem (40), first
// independently of Ipopt — RK4 derivatives against the jets of rk4_internal.h and finite
// differences, plans re-integrated with Rk4Step and checked against every bound, KKT
// stationarity of the Lagrangian by finite differences at the returned multipliers, a
// small unconstrained case against a dense Newton solve of the full KKT system, statuses
// for infeasible and non-finite data, no allocation in a steady-state solve — then
// against the Ipopt backend on a few hundred closed-loop AEB/ACC problems.
#include "controller/fast_solver.h"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include "controller/fast_solver_internal.h"
#include "controller/ipopt_solver.h"
#include "controller/rk4_internal.h"
#include "gp/normal_rng.h"
#include "mpc_test_util.h"
#include "tests/support/problem_sequences.h"

// Counting global allocator: lets a test assert that a solve does not allocate. It only
// counts; every other test in this executable is unaffected.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
// The nothrow pair too (Catch allocates with it): left to the library, its allocation came
// from AddressSanitizer's operator new and went back through the free() above, which ASan
// reports as an alloc-dealloc mismatch at the exit of every test of this executable.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop

namespace fc = fasp::controller;
namespace fi = fasp::controller::internal;
namespace ts = fasp::test_support;
using fc::testing::CheckPlan;
using fc::testing::UniformProblem;

namespace {

constexpr double kVf = 5.0 / 3.6;

fc::MpcProblem TailProblem(double mu, double v0, double a0, double bound) {
  auto p = UniformProblem(mu, v0, a0);
  p.terminal = fc::TerminalKind::kTailBound;
  p.terminal_speed_sq_bound = bound;
  return p;
}

// Slack of the ε-eliminated problem (fast_solver.h): ε = max(0, (|a| − a_cmax)/c).
double EliminatedSlack(const fc::MpcProblem& p, int i, double a) {
  const double c = p.gravity_mps2 * p.mu_lower[i] - p.comfort_accel_mps2;
  if (!(c > 0.0)) return 0.0;
  return std::max(0.0, (std::abs(a) - p.comfort_accel_mps2) / c);
}

// Lagrangian of the ε-eliminated problem at z = (V_1..V_N, a_1..a_N, u_0..u_{N-1}),
// written with the problem's own Objective and Rk4Step (not the solver's code).
struct Lagrangian {
  const fc::MpcProblem& p;
  const fc::FastSolverMultipliers& m;
  double operator()(const std::vector<double>& v, const std::vector<double>& a,
                    const std::vector<double>& u) const {
    const int n = p.intervals;
    std::vector<double> eps(n);
    for (int i = 0; i < n; ++i) eps[i] = EliminatedSlack(p, i, a[i]);
    double l = fc::Objective(p, v, u, eps);
    for (int i = 0; i < n; ++i) {
      double vn, an;
      fc::Rk4Step(p, v[i], a[i], u[i], &vn, &an);
      l += m.dynamics_speed[i] * (vn - v[i + 1]) + m.dynamics_accel[i] * (an - a[i + 1]);
    }
    const double gm = p.gravity_mps2;
    for (int i = 1; i <= n; ++i) {
      l -= m.speed_lower[i] * (v[i] - p.min_speed_mps);
      l -= m.speed_upper[i] * (m.speed_upper_bound[i] - v[i]);
    }
    for (int i = 0; i < n; ++i) {
      l -= m.accel_upper[i] * (m.accel_bound[i] - a[i]) + m.accel_lower[i] * (a[i] + m.accel_bound[i]);
      l -=
          m.command_lower[i] * (u[i] + gm * p.mu_lower[i]) + m.command_upper[i] * (gm * p.mu_lower[i] - u[i]);
    }
    return l;
  }
};

// Central-difference gradient of the Lagrangian at the solution; returns its max-norm
// relative to the largest cost/multiplier scale.
double LagrangianStationarity(const fc::MpcProblem& p, const fc::MpcSolution& s,
                              const fc::FastSolverMultipliers& m) {
  const int n = p.intervals;
  Lagrangian lag{p, m};
  std::vector<double> v = s.speed_mps, a = s.accel_mps2, u = s.command_mps2;
  double worst = 0.0;
  auto probe = [&](std::vector<double>& x, int i) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[i]));
    const double x0 = x[i];
    x[i] = x0 + h;
    const double lp = lag(v, a, u);
    x[i] = x0 - h;
    const double lm = lag(v, a, u);
    x[i] = x0;
    worst = std::max(worst, std::abs(lp - lm) / (2.0 * h));
  };
  for (int i = 1; i <= n; ++i) {
    probe(v, i);
    probe(a, i);
  }
  for (int i = 0; i < n; ++i) probe(u, i);
  return worst;
}

double MaxMultiplier(const fc::FastSolverMultipliers& m) {
  double x = 1.0;
  for (const auto* vec : {&m.dynamics_speed, &m.dynamics_accel, &m.speed_lower, &m.speed_upper,
                          &m.accel_upper, &m.accel_lower, &m.command_lower, &m.command_upper})
    for (double y : *vec) x = std::max(x, std::abs(y));
  return x;
}

}  // namespace

TEST_CASE("fast solver: RK4 value, Jacobian and λ-Hessian match the jets and finite differences") {
  // Uniform draws through NormalRng::Uniform (the same points with every standard library).
  fasp::gp::NormalRng rng(11);
  auto uniform = [&rng](double lo, double hi) {
    return [&rng, lo, hi] { return lo + (hi - lo) * rng.Uniform(); };
  };
  auto vs = uniform(1.0, 30.0), as = uniform(-8.0, 3.0), us = uniform(-9.0, 4.0), ls = uniform(-50.0, 50.0);
  auto vs_fd = uniform(4.0, 30.0);
  const double kd = 2.3e-4, lag = 0.2, h = 0.5;
  for (int trial = 0; trial < 200; ++trial) {
    // Jets anywhere down to 1 m/s; finite differences only where RK4 is smooth enough
    // for a 1e-5 step (at 1 m/s and −8 m/s² an RK4 stage point is near V = 0).
    const bool fd_check = trial % 2 == 0;
    const double v = fd_check ? vs_fd() : vs();
    const double a = as(), u = us(), lv = ls(), la = ls();
    double f[2], jac[6], hess[9];
    fi::Rk4Lagrangian(kd, lag, h, v, a, u, lv, la, f, jac, hess);
    using fi::Jet2;
    Jet2 fv, fa;
    fi::Rk4(kd, lag, h, Jet2::Variable(v, 0), Jet2::Variable(a, 1), Jet2::Variable(u, 2), &fv, &fa);
    INFO("v " << v << " a " << a << " u " << u);
    CHECK(f[0] == fv.v);  // same operation order: bit-identical
    CHECK(f[1] == fa.v);
    for (int m = 0; m < 3; ++m) {
      CHECK(jac[m] == Approx(fv.g[m]).epsilon(1e-12).margin(1e-14));
      CHECK(jac[3 + m] == Approx(fa.g[m]).epsilon(1e-12).margin(1e-14));
    }
    // Jet2 Hessian: lower triangle (0,0) (1,0) (1,1) (2,0) (2,1) (2,2).
    const int tri[3][3] = {{0, 1, 3}, {1, 2, 4}, {3, 4, 5}};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        const double ref = lv * fv.h[tri[r][c]] + la * fa.h[tri[r][c]];
        CHECK(hess[3 * r + c] == Approx(ref).epsilon(1e-10).margin(1e-10));
      }
    // As the backend calls the parts: constants once per problem, F and ∂F from the sweep
    // (equal bit for bit to the plain RK4 its line search uses for the same point), and
    // the Hessian from a kept sweep, for this λ and for another one.
    {
      const fi::Rk4Constants k = fi::MakeRk4Constants(lag, h);
      fi::Rk4Stash stash;
      double f2[2], j2[6], h2[9], h3[9], f3[2], j3[6], hess3[9];
      fi::Rk4Sensitivities(kd, k, v, a, u, f2, j2, &stash);
      double vn = 0.0, an = 0.0;
      fi::Rk4(kd, lag, h, v, a, u, &vn, &an);
      CHECK(f2[0] == vn);
      CHECK(f2[1] == an);
      for (int m = 0; m < 6; ++m) CHECK(j2[m] == jac[m]);
      fi::Rk4LagrangianHessian(k, stash, lv, la, h2);
      for (int m = 0; m < 9; ++m) CHECK(h2[m] == hess[m]);
      fi::Rk4LagrangianHessian(k, stash, la, -lv, h3);
      fi::Rk4Lagrangian(kd, lag, h, v, a, u, la, -lv, f3, j3, hess3);
      for (int m = 0; m < 9; ++m) CHECK(h3[m] == hess3[m]);
    }
    if (!fd_check) continue;
    // Finite differences of λᵀF's gradient (from the analytic Jacobian).
    const double x0[3] = {v, a, u};
    for (int c = 0; c < 3; ++c) {
      const double step = 1e-5 * std::max(1.0, std::abs(x0[c]));
      double xp[3] = {v, a, u}, xm[3] = {v, a, u};
      xp[c] += step;
      xm[c] -= step;
      double fp[2], jp[6], hp[9], fm[2], jm[6], hm[9];
      fi::Rk4Lagrangian(kd, lag, h, xp[0], xp[1], xp[2], lv, la, fp, jp, hp);
      fi::Rk4Lagrangian(kd, lag, h, xm[0], xm[1], xm[2], lv, la, fm, jm, hm);
      for (int r = 0; r < 3; ++r) {
        const double fd = (lv * (jp[r] - jm[r]) + la * (jp[3 + r] - jm[3 + r])) / (2.0 * step);
        CHECK(std::abs(hess[3 * r + c] - fd) <= 1e-6 * std::max(1.0, std::abs(fd)));
      }
    }
  }
}

TEST_CASE("fast solver: plans satisfy dynamics (re-integrated) and every bound") {
  fc::FastSolver solver;
  fc::MpcSolution s;
  SECTION("terminal bound active") {
    const auto p = TailProblem(0.6, 60.0 / 3.6, 0.0, 200.0);
    solver.Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    CheckPlan(p, s);
    CHECK(s.speed_mps.back() == Approx(std::sqrt(200.0)).epsilon(1e-8));
  }
  SECTION("braking into the comfort slack, spatially varying friction") {
    // 18 -> sqrt(250) m/s in 10 m: ≈ 3.7 m/s² on average, beyond a_cmax = 2.
    auto p = TailProblem(0.7, 18.0, -1.0, 250.0);
    for (int i = 0; i <= p.intervals; ++i) p.mu_lower[i] = 0.75 - 0.01 * i;
    solver.Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    CheckPlan(p, s);
    double max_slack = 0.0;
    for (double e : s.slack) max_slack = std::max(max_slack, e);
    CHECK(max_slack > 0.05);  // |a| beyond a_cmax somewhere
  }
  SECTION("friction below the comfort limit (g m < a_cmax)") {
    auto p = TailProblem(0.15, 12.0, -0.5, 130.0);
    solver.Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    CheckPlan(p, s);
  }
  SECTION("in-horizon stop") {
    auto p = UniformProblem(0.9, 8.0);
    p.terminal = fc::TerminalKind::kInHorizonStop;
    p.stop_node = 20;
    p.stop_speed_mps = kVf;
    solver.Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    CheckPlan(p, s);
  }
  SECTION("speed upper bound active, accelerating") {
    auto p = UniformProblem(0.8, 19.0, 1.0);
    std::fill(p.max_speed_mps.begin(), p.max_speed_mps.end(), 19.5);
    solver.Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    CheckPlan(p, s);
  }
  CHECK(solver.last_dynamics_residual() <= 1e-10);
  CHECK(solver.last_violation() <= 1e-9);
}

TEST_CASE("fast solver: the Lagrangian is stationary at the returned point and multipliers") {
  fc::FastSolver solver;
  fc::MpcSolution s;
  std::vector<fc::MpcProblem> problems;
  problems.push_back(TailProblem(0.6, 60.0 / 3.6, 0.0, 200.0));
  {
    auto p = TailProblem(0.7, 18.0, -1.0, 250.0);
    for (int i = 0; i <= p.intervals; ++i) p.mu_lower[i] = 0.75 - 0.01 * i;
    problems.push_back(p);
  }
  {
    auto p = UniformProblem(0.8, 19.0, 1.0);
    std::fill(p.max_speed_mps.begin(), p.max_speed_mps.end(), 19.5);
    problems.push_back(p);
  }
  for (const auto& p : problems) {
    solver.Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    const auto& m = solver.multipliers();
    // Dual feasibility and complementarity.
    for (int i = 1; i <= p.intervals; ++i) {
      CHECK(m.speed_lower[i] >= 0.0);
      CHECK(m.speed_upper[i] >= 0.0);
      CHECK(m.speed_lower[i] * (s.speed_mps[i] - p.min_speed_mps) <= 1e-7);
      CHECK(m.speed_upper[i] * (m.speed_upper_bound[i] - s.speed_mps[i]) <= 1e-7);
    }
    for (int i = 0; i < p.intervals; ++i) {
      const double gm = p.gravity_mps2 * p.mu_lower[i];
      CHECK(m.command_lower[i] * (s.command_mps2[i] + gm) <= 1e-7);
      CHECK(m.command_upper[i] * (gm - s.command_mps2[i]) <= 1e-7);
      CHECK(m.accel_upper[i] * (m.accel_bound[i] - s.accel_mps2[i]) <= 1e-7);
    }
    // FD step 1e-6 on a Lagrangian of size ~1e3: truncation + rounding ~1e-5 relative.
    const double stat = LagrangianStationarity(p, s, m);
    INFO("stationarity " << stat << " scale " << MaxMultiplier(m));
    CHECK(stat <= 1e-5 * MaxMultiplier(m));
  }
}

TEST_CASE("fast solver: an unconstrained case equals a dense Newton solve of the full KKT system") {
  // Nothing active: gentle acceleration 15 -> 16 m/s reference, wide bounds, |a| < a_cmax,
  // jerk weight 0 (and separately with jerk). Dense Newton on
  // [∇²L  Jᵀ; J  0] [dz; λ] = −[∇J; c] over z = (u_0.., V_1.., a_1..), derivatives from the
  // jets of rk4_internal.h (independent of the solver's RK4 derivatives).
  for (double jerk : {0.0, 2.5}) {
    auto p = UniformProblem(0.9, 15.0, 0.0);
    std::fill(p.ref_speed_mps.begin(), p.ref_speed_mps.end(), 16.0);
    std::fill(p.max_speed_mps.begin(), p.max_speed_mps.end(), 40.0);
    p.weights.jerk = jerk;
    const int n = p.intervals;
    const int nz = 3 * n, nc = 2 * n;
    auto U = [](int i) { return i; };
    auto V = [n](int k) { return n + k - 1; };  // k = 1..n
    auto A = [n](int k) { return 2 * n + k - 1; };
    Eigen::VectorXd z = Eigen::VectorXd::Zero(nz), lam = Eigen::VectorXd::Zero(nc);
    for (int k = 1; k <= n; ++k) z(V(k)) = 15.0;
    const double h = p.step_m;
    const auto& w = p.weights;
    for (int iter = 0; iter < 30; ++iter) {
      Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(nz + nc, nz + nc);
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nz + nc);
      // Cost gradient and Hessian (comfort term inactive: |a| < a_cmax).
      for (int k = 1; k <= n; ++k) {
        rhs(V(k)) -= 2.0 * w.speed * h * (z(V(k)) - p.ref_speed_mps[k]);
        kkt(V(k), V(k)) += 2.0 * w.speed * h;
      }
      for (int i = 0; i < n; ++i) {
        rhs(U(i)) -= 2.0 * w.input * h * z(U(i));
        kkt(U(i), U(i)) += 2.0 * w.input * h;
      }
      for (int i = 0; i + 1 < n; ++i) {
        const double c = 2.0 * w.jerk / h;
        const double d = z(U(i + 1)) - z(U(i));
        rhs(U(i + 1)) -= c * d;
        rhs(U(i)) += c * d;
        kkt(U(i + 1), U(i + 1)) += c;
        kkt(U(i), U(i)) += c;
        kkt(U(i), U(i + 1)) -= c;
        kkt(U(i + 1), U(i)) -= c;
      }
      // Dynamics c_i = F(x_i, u_i) − x_{i+1}, multipliers λ (L = J + λᵀc).
      for (int i = 0; i < n; ++i) {
        using fi::Jet2;
        const double vi = i == 0 ? p.initial_speed_mps : z(V(i));
        const double ai = i == 0 ? p.initial_accel_mps2 : z(A(i));
        Jet2 fv, fa;
        fi::Rk4(p.drag_per_m, p.lag_s, h, Jet2::Variable(vi, 0), Jet2::Variable(ai, 1),
                Jet2::Variable(z(U(i)), 2), &fv, &fa);
        const int cols[3] = {i == 0 ? -1 : V(i), i == 0 ? -1 : A(i), U(i)};
        const Jet2* out[2] = {&fv, &fa};
        const int tri[3][3] = {{0, 1, 3}, {1, 2, 4}, {3, 4, 5}};
        for (int r = 0; r < 2; ++r) {
          const int row = nz + 2 * i + r;
          const int next = r == 0 ? V(i + 1) : A(i + 1);
          rhs(row) = -(out[r]->v - z(next));
          kkt(row, next) = -1.0;
          kkt(next, row) = -1.0;
          rhs(next) += lam(2 * i + r);
          for (int c = 0; c < 3; ++c) {
            if (cols[c] < 0) continue;
            kkt(row, cols[c]) = out[r]->g[c];
            kkt(cols[c], row) = out[r]->g[c];
            rhs(cols[c]) -= lam(2 * i + r) * out[r]->g[c];
            for (int d = 0; d < 3; ++d)
              if (cols[d] >= 0) kkt(cols[c], cols[d]) += lam(2 * i + r) * out[r]->h[tri[c][d]];
          }
        }
      }
      // Newton step on (z, λ): the λ-block of the solution is the new multiplier step.
      const Eigen::VectorXd step = kkt.partialPivLu().solve(rhs);
      z += step.head(nz);
      lam += step.tail(nc);
      if (step.lpNorm<Eigen::Infinity>() < 1e-13) break;
    }
    fc::FastSolver solver;
    fc::MpcSolution s;
    solver.Solve(p, nullptr, &s);
    REQUIRE(s.ok());
    INFO("jerk " << jerk);
    for (int k = 1; k <= n; ++k) {
      CHECK(std::abs(s.speed_mps[k] - z(V(k))) <= 1e-8);
      CHECK(std::abs(s.accel_mps2[k] - z(A(k))) <= 1e-8);
    }
    for (int i = 0; i < n; ++i) CHECK(std::abs(s.command_mps2[i] - z(U(i))) <= 1e-7);
    // The reference really was unconstrained: nothing near a bound.
    for (double a : s.accel_mps2) CHECK(std::abs(a) < p.comfort_accel_mps2 - 0.1);
  }
}

TEST_CASE("fast solver: infeasible problems return kInfeasible") {
  fc::FastSolver solver;
  fc::MpcSolution s;
  // Right side of (32) below V_min².
  solver.Solve(TailProblem(0.6, 16.0, 0.0, 0.1), nullptr, &s);
  CHECK(s.status == fc::SolveStatus::kInfeasible);
  // Negative right side.
  solver.Solve(TailProblem(0.6, 16.0, 0.0, -5.0), nullptr, &s);
  CHECK(s.status == fc::SolveStatus::kInfeasible);
  // Reachable only with more than g m_lower of braking: from 16 m/s, at most ~5.9 m/s²
  // over 10 m leaves V_N² >= 256 − 2·5.9·10 > 100.
  solver.Solve(TailProblem(0.6, 16.0, 0.0, 100.0), nullptr, &s);
  CHECK(s.status == fc::SolveStatus::kInfeasible);
  // Initial acceleration beyond max(a_cmax, g m_lower) at node 0 ((40d) with ε <= 1).
  solver.Solve(TailProblem(0.3, 16.0, -5.0, 400.0), nullptr, &s);
  CHECK(s.status == fc::SolveStatus::kInfeasible);
  // The same solver then solves a feasible problem again.
  const auto ok = TailProblem(0.6, 16.0, 0.0, 200.0);
  solver.Solve(ok, nullptr, &s);
  REQUIRE(s.ok());
  CheckPlan(ok, s);
}

TEST_CASE("fast solver: non-finite data is kNonFinite, bad warm starts are ignored, misuse throws") {
  fc::FastSolver solver;
  fc::MpcSolution s;
  auto p = TailProblem(0.6, 16.0, 0.0, 200.0);
  p.ref_speed_mps[4] = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_NOTHROW(solver.Solve(p, nullptr, &s));
  CHECK(s.status == fc::SolveStatus::kNonFinite);
  p = TailProblem(0.6, 16.0, 0.0, 200.0);
  p.terminal_speed_sq_bound = std::numeric_limits<double>::infinity();
  solver.Solve(p, nullptr, &s);
  CHECK(s.status == fc::SolveStatus::kNonFinite);
  p = TailProblem(0.6, 16.0, 0.0, 200.0);
  fc::MpcSolution warm;
  solver.Solve(p, nullptr, &warm);
  REQUIRE(warm.ok());
  warm.command_mps2[3] = std::numeric_limits<double>::quiet_NaN();
  solver.Solve(p, &warm, &s);
  REQUIRE(s.ok());
  CheckPlan(p, s);
  p.intervals = 1;
  CHECK_THROWS_AS(solver.Solve(p, nullptr, &s), std::invalid_argument);
  fc::FastSolverOptions bad;
  bad.tolerance = -1.0;
  CHECK_THROWS_AS(fc::FastSolver(bad), std::invalid_argument);
  CHECK_NOTHROW(fc::FastSolverOptions{}.Validate());
}

TEST_CASE("fast solver: warm start reproduces the optimum and a steady-state solve does not allocate") {
  fc::FastSolver solver;
  const auto p = TailProblem(0.6, 60.0 / 3.6, -0.5, 210.0);
  fc::MpcSolution cold, warm_sol, warm;
  solver.Solve(p, nullptr, &cold);
  REQUIRE(cold.ok());
  warm = cold;
  solver.Solve(p, &warm, &warm_sol);
  REQUIRE(warm_sol.ok());
  for (int i = 0; i <= p.intervals; ++i) CHECK(std::abs(warm_sol.speed_mps[i] - cold.speed_mps[i]) <= 1e-7);
  CHECK(warm_sol.iterations <= cold.iterations);
  // Shifted warm start at the next state of a closed loop.
  auto next = p;
  next.initial_speed_mps = cold.speed_mps[1];
  next.initial_accel_mps2 = cold.accel_mps2[1];
  fc::ShiftSolution(&warm);
  const long before = g_allocations.load();
  solver.Solve(next, &warm, &warm_sol);
  const long after = g_allocations.load();
  REQUIRE(warm_sol.ok());
  CHECK(after - before == 0);
  CheckPlan(next, warm_sol);
}

TEST_CASE("fast solver: agrees with Ipopt on closed-loop AEB/ACC problems") {
  // Sequences of the standard mix (risks 1..99 %, friction 0.3..0.8, terminal offsets
  // towards infeasibility, in-horizon stops, ACC with friction patches), every 6th
  // problem, each backend warm-started as the supervisor does it from its own last
  // successful solution (shifted by the distance travelled).
  auto generator = fc::MakeFastSolver();
  const auto specs = ts::StandardSequenceMix(1, 2024);
  auto fast = fc::MakeFastSolver();
  auto ipopt = fc::MakeIpoptSolver();
  int compared = 0, solved = 0, infeasible = 0, skipped = 0;
  double max_dv = 0.0, max_du = 0.0, max_dj = 0.0;
  for (const auto& spec : specs) {
    const ts::ProblemSequence seq = ts::GenerateSequence(spec, *generator);
    fc::MpcSolution sf, si;
    ts::WarmStarter wf, wi;
    for (std::size_t k = 0; k < seq.size(); k += 6) {
      const auto& p = seq.problems[k];
      const double at = seq.positions_m[k];
      fast->Solve(p, wf.For(p, at), &sf);
      ipopt->Solve(p, wi.For(p, at), &si);
      wf.Record(sf, at);
      wi.Record(si, at);
      // Ipopt's own failures other than a proven infeasibility say nothing about (40).
      if (si.status != fc::SolveStatus::kSuccess && si.status != fc::SolveStatus::kInfeasible) {
        ++skipped;
        continue;
      }
      ++compared;
      INFO("sequence mode " << static_cast<int>(spec.mode) << " risk " << spec.risk << " k " << k << " v0 "
                            << p.initial_speed_mps << " terminal " << static_cast<int>(p.terminal));
      CHECK(fc::ToString(sf.status) == fc::ToString(si.status));
      if (sf.ok() && si.ok()) {
        ++solved;
        double dv = 0.0, du = 0.0;
        for (int i = 0; i <= p.intervals; ++i) dv = std::max(dv, std::abs(sf.speed_mps[i] - si.speed_mps[i]));
        for (int i = 0; i < p.intervals; ++i)
          du = std::max(du, std::abs(sf.command_mps2[i] - si.command_mps2[i]));
        const double dj = std::abs(sf.objective - si.objective) / std::max(1.0, std::abs(si.objective));
        CHECK(dv <= 1e-5);
        CHECK(du <= 1e-4);
        CHECK(dj <= 1e-6);
        max_dv = std::max(max_dv, dv);
        max_du = std::max(max_du, du);
        max_dj = std::max(max_dj, dj);
        CheckPlan(p, sf);
      }
      if (si.status == fc::SolveStatus::kInfeasible) ++infeasible;
    }
  }
  WARN("compared " << compared << " (solved " << solved << ", infeasible " << infeasible
                   << ", Ipopt-undecided skipped " << skipped << "); max |dV| " << max_dv << " max |du| "
                   << max_du << " max rel dJ " << max_dj);
  CHECK(compared >= 250);
  CHECK(infeasible >= 5);
}

TEST_CASE("fast solver: a solve depends only on its inputs (byte-identical after other solves)") {
  const auto p = TailProblem(0.6, 60.0 / 3.6, -0.5, 210.0);
  fc::FastSolver fresh, used;
  fc::MpcSolution a, b, scratch;
  // `used` first meets an infeasible and a hard problem (regularisation, penalties).
  used.Solve(TailProblem(0.6, 16.0, 0.0, 100.0), nullptr, &scratch);
  used.Solve(UniformProblem(1.0, 3.0), nullptr, &scratch);
  fresh.Solve(p, nullptr, &a);
  used.Solve(p, nullptr, &b);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(a.iterations == b.iterations);
  CHECK(a.objective == b.objective);
  CHECK(a.speed_mps == b.speed_mps);
  CHECK(a.command_mps2 == b.command_mps2);
}

TEST_CASE(
    "fast solver: dual warm start — multipliers returned, shifted with the nodes, foreign ones ignored") {
  fc::FastSolver solver;
  const auto p = TailProblem(0.6, 60.0 / 3.6, -0.5, 210.0);
  fc::MpcSolution cold;
  solver.Solve(p, nullptr, &cold);
  REQUIRE(cold.ok());
  const std::size_t k = static_cast<std::size_t>(cold.multipliers_per_node);
  REQUIRE(cold.multipliers_backend == "fast");
  REQUIRE(k > 0);
  REQUIRE(cold.multipliers.size() == k * static_cast<std::size_t>(p.intervals + 1));
  // The layout holds λ first: node i's first two entries are the dynamics multipliers.
  const auto& m = solver.multipliers();
  for (int i = 0; i < p.intervals; ++i) {
    CHECK(cold.multipliers[k * i] == m.dynamics_speed[i]);
    CHECK(cold.multipliers[k * i + 1] == m.dynamics_accel[i]);
  }
  fc::MpcSolution shifted = cold;
  fc::ShiftSolution(&shifted);
  for (std::size_t j = 0; j + k < cold.multipliers.size(); ++j)
    CHECK(shifted.multipliers[j] == cold.multipliers[j + k]);
  // Next state of a closed loop: with, without and with foreign duals, same optimum.
  auto next = p;
  next.initial_speed_mps = cold.speed_mps[1];
  next.initial_accel_mps2 = cold.accel_mps2[1];
  fc::MpcSolution primal_only = shifted, foreign = shifted;
  primal_only.multipliers.clear();
  foreign.multipliers_backend = "ipopt";
  fc::MpcSolution a, b, c;
  solver.Solve(next, &shifted, &a);
  solver.Solve(next, &primal_only, &b);
  solver.Solve(next, &foreign, &c);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  REQUIRE(c.ok());
  CheckPlan(next, a);
  for (int i = 0; i <= p.intervals; ++i) {
    CHECK(std::abs(a.speed_mps[i] - b.speed_mps[i]) <= 1e-7);
    CHECK(c.speed_mps[i] == b.speed_mps[i]);  // ignored: exactly the primal-only solve
  }
  CHECK(c.iterations == b.iterations);
  // Non-finite multipliers are ignored too.
  fc::MpcSolution bad = shifted;
  bad.multipliers[3] = std::numeric_limits<double>::quiet_NaN();
  fc::MpcSolution d;
  solver.Solve(next, &bad, &d);
  REQUIRE(d.ok());
  CHECK(d.speed_mps == b.speed_mps);
}
