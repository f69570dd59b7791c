// The fast, structure-exploiting backend for the MPC problem (40) (paper §IV, §VII-D):
// dynamics (40b) = RK4 over δs of (6) with f from (3), bounds (40c)-(40e), terminal (40f)
// or the in-horizon stop (§VII-D-2), cost (40a).
//
// Design: a primal–dual interior-point method applied directly to the NLP, with the
// states kept as variables (multiple shooting), the exact Hessian of the Lagrangian
// (RK4 first and λ-weighted second derivatives by forward sensitivities and an adjoint
// sweep through the four RK4 stages, fast_solver_internal.h), and every Newton system
// solved by a Riccati recursion over the N stages with fixed-size Eigen blocks.
//   * Comfort slack eliminated. For W_a >= 0 the best ε_i for a given a_i is
//     ε_i = max(0, (|a_i| − a_cmax)/c_i), c_i = g m_i − a_cmax (ε_i = 0 when c_i <= 0), so
//     (40d) with 0 <= ε_i <= 1 is |a_i| <= max(a_cmax, g m_i) and W_a ε_i² δs becomes a C¹
//     piecewise-quadratic cost on a_i. Same optimum, one input per stage, and no
//     degenerate bound ε_i >= 0 (with zero multiplier whenever |a_i| < a_cmax, which
//     would make the interior-point iteration converge only linearly).
//   * Stage state x̃_i = [V_i, a_i, u_{i−1}], input u_i. Carrying the previous input in
//     the state turns the jerk term W_j (u_i − u_{i−1})²/δs, which couples neighbouring
//     inputs, into a stage cost: the KKT matrix stays block-tridiagonal, the recursion is
//     O(N) with 3×3 blocks and a scalar Quu.
//   * All inequalities are linear in (V, a, u) once the terminal constraint V_N² <= b
//     (40f) is written as the equivalent bound V_N <= sqrt(b) (V_N >= V_min > 0) and the
//     in-horizon stop as a bound at its node; they are condensed into the stage Hessians
//     and gradients (primal–dual barrier terms Σ y/s a aᵀ).
//   * The state constraints — speed bounds (40c) with the terminal bound, and the
//     acceleration bound from (40d) — are softened with an exact ℓ1 penalty (t >= 0,
//     cost ρ t, eliminated per constraint). With ρ above the largest multiplier the
//     softened problem has the same solution as (40) whenever (40) is feasible; when it
//     is not, the iteration still converges, to the least-violation plan, and the status
//     is kInfeasible. This replaces Ipopt's restoration phase and makes nearly infeasible
//     terminal bounds (the moments that decide a hit) ordinary solves.
//   * Inertia correction: the KKT matrix has the right inertia iff every Quu > 0 in the
//     recursion; otherwise δ I is added to the primal Hessian (Ipopt's δ_w rule).
//   * Globalisation: fraction-to-boundary τ = max(0.99, 1 − μ), backtracking Armijo line
//     search on the ℓ1 merit φ_μ + ν‖c‖₁ with ν = ‖λ⁺‖∞ + 1 for each step (not kept
//     monotone: a large ν left over from an early iterate would make the merit reject
//     every full step later, Maratos-like); monotone (Fiacco–McCormick) barrier update
//     μ ← max(tol/10, min(0.2 μ, μ²)) once the barrier problem is solved to 10 μ
//     (Ipopt's rule with θ_μ = 2 instead of 1.5: one barrier level less from a warm
//     start; an assumption measured on the closed-loop sequences, same answers).
//   * Rounding: slacks s are advanced by their own steps (not recomputed from h = V_ub − V,
//     which loses digits near an active bound), and dynamics residuals at the rounding
//     level of x are not fed to the Newton system (σ = y/s ~ 1e12 at active bounds would
//     turn them into multiplier noise).
// Memory is sized on the first solve for a given N; a solve itself does not allocate.
// Warm start: the caller's shifted solution, pushed warm_start_push (1e-8) into the
// interior, initial barrier 1e-5, and — when the warm start carries this backend's
// multipliers (MpcSolution::multipliers, returned by every solve and moved with the nodes
// by ShiftWarmStart, which the supervisor uses, or ShiftSolution) — the dynamics
// multipliers λ and the bound duals y, ζ from it (clipped
// to [1, 1e4] × the central value μ0/s); cold start: a drag-compensating constant-speed
// RK4 rollout clipped into the bounds, pushed 1e-2, initial barrier 0.1. Termination:
// scaled KKT error <= tol (stationarity, dynamics, complementarity); kInfeasible when
// converged with a state-constraint violation above infeasibility_tolerance, or not
// converged with a clear one. Budget: max_iterations Newton steps and max_solve_time_s
// of wall time per Solve (both runs of the penalty retry together) → kIterationLimit.
// Per Newton step the merit value of the current point is kept from the accepted trial
// of the previous step (no second evaluation of its 21 logarithms and cost), and the
// row loops visit only the rows a node has, as straight-line code per node pattern
// (ForRows). Work per warm solve is kept to what the Newton steps need: each accepted
// point is linearised once (F, ∂F; at the first trial point of a line search while its
// residual is evaluated), the λ-Hessian is formed only when a Newton system is (never at
// the returned point), the Riccati recursion runs on the six scalars of the symmetric P,
// and 1/s, 1/t are computed where s, t are set. None of this changes the iterates (bit for
// bit up to the Riccati's summation order).
// Iteration counts and solve times on the closed-loop sequences: bench/solver_compare_bench.cpp
// (and its header); figures in docs/build_and_speed_notes.md.
#include "controller/fast_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <Eigen/Dense>
#include <time.h>

#include "controller/fast_solver_internal.h"
#include "controller/mpc_problem.h"
#include "controller/rk4_internal.h"

namespace fasp::controller {
namespace {

using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;
using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

[[noreturn]] void Bad(const std::string& field, double value, const std::string& range) {
  std::ostringstream os;
  os << "FastSolverOptions." << field << " = " << value << " is invalid (allowed: " << range << ")";
  throw std::invalid_argument(os.str());
}

// The row bodies are small and run ~120 times per pass: inlined into their loops (GCC
// otherwise outlines some of them as calls once a loop body grows).
#if defined(__GNUC__)
#define FASP_ALWAYS_INLINE __attribute__((always_inline))
#else
#define FASP_ALWAYS_INLINE
#endif

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();

// Inequalities per node, h = coef · (V, a, u) + b >= 0 (see fast_solver.h). The first
// kSoftRows are softened.
enum Row : int {
  kSpeedLower = 0,
  kSpeedUpper,
  kAccelUpper,
  kAccelLower,
  kCommandLower,
  kCommandUpper,
  kRows
};
constexpr int kSoftRows = 4;
// Dual warm-start layout per node (MpcSolution::multipliers): λ_V, λ_a (stage i; zero at
// node N), y for the kRows rows, ζ for the kSoftRows softened rows.
constexpr int kDualsPerNode = 2 + kRows + kSoftRows;
constexpr const char* kBackendName = "fast";
constexpr double kWarmDualSpread = 1e4;
// Variable of each row (0 = V, 1 = a, 2 = u) and its coefficient (±1).
constexpr int kVar[kRows] = {0, 0, 1, 1, 2, 2};
constexpr double kSign[kRows] = {1.0, -1.0, -1.0, 1.0, 1.0, -1.0};

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool Finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

bool ProblemFinite(const MpcProblem& p) {
  for (double x : {p.initial_speed_mps, p.initial_accel_mps2, p.drag_per_m, p.lag_s, p.gravity_mps2,
                   p.comfort_accel_mps2, p.min_speed_mps, p.weights.speed, p.weights.input, p.weights.slack,
                   p.weights.jerk})
    if (!std::isfinite(x)) return false;
  if (!Finite(p.ref_speed_mps) || !Finite(p.max_speed_mps) || !Finite(p.mu_lower)) return false;
  if (p.terminal == TerminalKind::kTailBound && !std::isfinite(p.terminal_speed_sq_bound)) return false;
  if (p.terminal == TerminalKind::kInHorizonStop && !std::isfinite(p.stop_speed_mps)) return false;
  return true;
}

}  // namespace

void FastSolverOptions::Validate() const {
  if (!(tolerance > 0.0)) Bad("tolerance", tolerance, "> 0");
  if (max_iterations < 1) Bad("max_iterations", max_iterations, ">= 1");
  if (!(max_solve_time_s > 0.0)) Bad("max_solve_time_s", max_solve_time_s, "> 0");
  if (!(initial_barrier_cold > 0.0)) Bad("initial_barrier_cold", initial_barrier_cold, "> 0");
  if (!(initial_barrier_warm > 0.0)) Bad("initial_barrier_warm", initial_barrier_warm, "> 0");
  if (!(warm_start_push > 0.0 && warm_start_push < 0.5)) Bad("warm_start_push", warm_start_push, "(0, 0.5)");
  if (!(violation_penalty > 0.0)) Bad("violation_penalty", violation_penalty, "> 0");
  if (!(infeasibility_tolerance > 0.0)) Bad("infeasibility_tolerance", infeasibility_tolerance, "> 0");
}

struct FastSolver::Impl {
  explicit Impl(const FastSolverOptions& o) : opt(o) {}

  // Stage i = 0..N-1: (x_i, u_i) -> x_{i+1}.
  struct Stage {
    Vec2 f;                 // F(x_i, u_i)
    Mat2 a;                 // ∂F/∂(V, a)
    Vec2 bu;                // ∂F/∂u
    Vec2 res;               // Residual(F − x_{i+1}), the dynamics residual the Newton step removes
    internal::Rk4Stash rk;  // forward sweep of the RK4 step, for λᵀ∇²F in Assemble
    // Barrier-condensed LQ data over (x̃_i, u_i), without the regularisation δ.
    Mat3 q_xx;
    Vec3 s_ux;
    double r_uu;
    Vec3 q_x;
    double r_u;
    // Riccati factors: value function P_i, p_i; feedback u = K x̃ + k.
    Mat3 p_mat;
    Vec3 p_vec;
    Vec3 k_mat;
    double k_vec;
  };

  struct Errors {
    double stationarity = 0.0;  // max-norm, scaled
    double dynamics = 0.0;
    double complementarity = 0.0;  // max |s y| (μ = 0), scaled
    double scale = 1.0;
    double violation = 0.0;  // largest state-constraint violation
  };

  FastSolverOptions opt;
  const MpcProblem* p = nullptr;
  internal::Rk4Constants rk{};  // of p's τ_av and δs (Setup)
  int n = -1;
  std::vector<Stage> st;
  std::vector<Stage> st_try;  // linearisation at the first trial point of a line search
  Mat3 q_nn, p_nn;
  Vec3 q_n;

  std::vector<double> v, a, u, vt, at, ut;                    // primal (node 0 = x_init), trial
  std::vector<double> s, y, t, z, s_try, t_try;               // per node × kRows
  std::vector<double> inv_s, inv_t, sigma, sigma_t, inv_sum;  // per row, set by Assemble
  std::vector<char> on;
  std::vector<double> ub, amax, gm, cc, inv_c2;  // per node data
  std::vector<Vec2> lam, lam_new;
  std::vector<double> dv, da, du, ds, dt, dy, dz;  // Newton step
  FastSolverMultipliers mult;
  double last_dyn = 0.0, last_viol = 0.0, delta_last = 0.0, last_step = kInf;
  double penalty = 1.0;  // ρ of the current run
  // Budget of the current Solve: Newton steps left, start times (wall, thread CPU).
  int iteration_budget = 0;
  std::chrono::steady_clock::time_point wall_start;
  double cpu_mark = -1.0;  // thread CPU time when the wall time first exceeded the budget
  bool time_exceeded = false;

  // Reading the thread's CPU clock is a system call (~4 µs here, a tenth of a solve), so
  // it is only read once the wall time exceeds the budget: the solve then ends when it has
  // used another max_solve_time_s of CPU time from that moment on (at most 2× the budget
  // in CPU time in all). A healthy solve delayed by preemption is never cut.
  bool OutOfTime() {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    if (wall <= opt.max_solve_time_s) return false;
    if (cpu_mark < 0.0) {
      cpu_mark = ThreadCpuSeconds();
      return false;
    }
    time_exceeded = ThreadCpuSeconds() - cpu_mark > opt.max_solve_time_s;
    return time_exceeded;
  }

  static int Idx(int node, int row) { return node * kRows + row; }
  // Rows present at node i, [RowBegin, RowEnd): the speed rows at nodes 1..N, the
  // acceleration and command rows at nodes 0..N-1 (the pattern of `on`).
  static int RowBegin(int i) { return i == 0 ? kAccelUpper : kSpeedLower; }
  int RowEnd(int i) const { return i == n ? kAccelUpper : kRows; }
  // Calls f(RowC<r>{}, k) for the rows of node i in the order of [RowBegin, RowEnd), k =
  // Idx(i, r), with r a compile-time constant: the three node patterns become
  // straight-line code with the row's variable, sign and softness known (the runtime row
  // loops with their kVar/kSign look-ups and `r < kSoftRows` tests were ~1/3 of an
  // iteration's instructions). Same visiting order, so the same arithmetic.
  template <int R>
  using RowC = std::integral_constant<int, R>;
  template <class F>
  FASP_ALWAYS_INLINE void ForRows(int i, F&& f) const {
    const int k = Idx(i, 0);
    if (i == 0) {
      f(RowC<kAccelUpper>{}, k + kAccelUpper);
      f(RowC<kAccelLower>{}, k + kAccelLower);
      f(RowC<kCommandLower>{}, k + kCommandLower);
      f(RowC<kCommandUpper>{}, k + kCommandUpper);
    } else if (i == n) {
      f(RowC<kSpeedLower>{}, k + kSpeedLower);
      f(RowC<kSpeedUpper>{}, k + kSpeedUpper);
    } else {
      f(RowC<kSpeedLower>{}, k + kSpeedLower);
      f(RowC<kSpeedUpper>{}, k + kSpeedUpper);
      f(RowC<kAccelUpper>{}, k + kAccelUpper);
      f(RowC<kAccelLower>{}, k + kAccelLower);
      f(RowC<kCommandLower>{}, k + kCommandLower);
      f(RowC<kCommandUpper>{}, k + kCommandUpper);
    }
  }

  void Allocate(int nn) {
    if (nn == n) return;
    n = nn;
    const auto n1 = static_cast<std::size_t>(n) + 1;
    const auto rows = n1 * kRows;
    st.assign(static_cast<std::size_t>(n), Stage{});
    st_try.assign(static_cast<std::size_t>(n), Stage{});
    for (auto* x : {&v, &a, &u, &vt, &at, &ut, &dv, &da, &du, &ub, &amax, &gm, &cc, &inv_c2})
      x->assign(n1, 0.0);
    for (auto* x :
         {&s, &y, &t, &z, &s_try, &t_try, &ds, &dt, &dy, &dz, &inv_s, &inv_t, &sigma, &sigma_t, &inv_sum})
      x->assign(rows, 0.0);
    on.assign(rows, 0);
    lam.assign(static_cast<std::size_t>(n), Vec2::Zero());
    lam_new.assign(static_cast<std::size_t>(n), Vec2::Zero());
    for (auto* x : {&mult.speed_lower, &mult.speed_upper, &mult.speed_upper_bound}) x->assign(n1, 0.0);
    for (auto* x : {&mult.dynamics_speed, &mult.dynamics_accel, &mult.accel_upper, &mult.accel_lower,
                    &mult.command_lower, &mult.command_upper, &mult.accel_bound})
      x->assign(static_cast<std::size_t>(n), 0.0);
  }

  double Bconst(int i, int r) const {
    switch (r) {
      case kSpeedLower:
        return -p->min_speed_mps;
      case kSpeedUpper:
        return ub[i];
      case kAccelUpper:
      case kAccelLower:
        return amax[i];
      default:
        return gm[i];
    }
  }

  double H(int i, int r, const std::vector<double>& vv, const std::vector<double>& aa,
           const std::vector<double>& uu) const {
    const double x = kVar[r] == 0 ? vv[i] : (kVar[r] == 1 ? aa[i] : uu[i]);
    return kSign[r] * x + Bconst(i, r);
  }

  // Comfort cost W_a δs (max(0, |a| − a_cmax)/c)² at node i: value, gradient, curvature.
  void Comfort(int i, double ai, double* f, double* g, double* h) const {
    *f = *g = *h = 0.0;
    const double w = p->weights.slack * p->step_m * inv_c2[i];
    const double ex = std::abs(ai) - p->comfort_accel_mps2;
    if (w == 0.0 || ex <= 0.0) return;
    *f = w * ex * ex;
    *g = 2.0 * w * ex * (ai >= 0.0 ? 1.0 : -1.0);
    *h = 2.0 * w;
  }

  double Slack(int i, double ai) const {
    const double c = cc[i];
    if (!(c > 0.0)) return 0.0;
    return std::clamp((std::abs(ai) - p->comfort_accel_mps2) / c, 0.0, 1.0);
  }

  // Cost (40a) without its constant node-0 terms.
  double Cost(const std::vector<double>& vv, const std::vector<double>& aa,
              const std::vector<double>& uu) const {
    const MpcWeights& w = p->weights;
    const double h = p->step_m;
    double j = 0.0;
    for (int i = 1; i <= n; ++i) {
      const double d = vv[i] - p->ref_speed_mps[i];
      j += w.speed * d * d * h;
    }
    for (int i = 0; i < n; ++i) {
      double f, g, c;
      Comfort(i, aa[i], &f, &g, &c);
      j += f + w.input * uu[i] * uu[i] * h;
    }
    for (int i = 0; i + 1 < n; ++i) {
      const double d = uu[i + 1] - uu[i];
      j += w.jerk * d * d / h;
    }
    return j;
  }

  // ℓ1 norm of the dynamics residual at a point; false on a non-finite value.
  bool DynamicsL1(const std::vector<double>& vv, const std::vector<double>& aa, const std::vector<double>& uu,
                  double* l1) const {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      double vn, an;
      internal::Rk4(p->drag_per_m, p->lag_s, p->step_m, vv[i], aa[i], uu[i], &vn, &an);
      if (!std::isfinite(vn) || !std::isfinite(an)) return false;
      // Rounding-level residuals count as zero (see Residual): with a large penalty ν
      // they would otherwise put noise into the merit function.
      sum += std::abs(Residual(vn, vv[i + 1])) + std::abs(Residual(an, aa[i + 1]));
    }
    *l1 = sum;
    return true;
  }

  // F and ∂F at the point (vv, aa, uu) (and the forward sweep for λᵀ∇²F) into `out`, and
  // the ℓ1 norm of its dynamics residual (as DynamicsL1); false on a non-finite value.
  bool LinearizeAt(const std::vector<double>& vv, const std::vector<double>& aa,
                   const std::vector<double>& uu, std::vector<Stage>* out, double* l1) {
    bool ok = true;
    double sum = 0.0;
    const double drag = p->drag_per_m;
    for (int i = 0; i < n; ++i) {
      Stage& g = (*out)[i];
      double f[2], jac[6];
      internal::Rk4Sensitivities(drag, rk, vv[i], aa[i], uu[i], f, jac, &g.rk);
      g.f << f[0], f[1];
      g.a << jac[0], jac[1], jac[3], jac[4];
      g.bu << jac[2], jac[5];
      g.res << Residual(f[0], vv[i + 1]), Residual(f[1], aa[i + 1]);
      sum += std::abs(g.res(0)) + std::abs(g.res(1));
      ok = ok && std::isfinite(f[0]) && std::isfinite(f[1]);
    }
    *l1 = sum;
    return ok;
  }
  // The same at the current iterate into st.
  bool Linearize() {
    double l1;
    return LinearizeAt(v, a, u, &st, &l1);
  }

  // Dynamics residual F − x for the Newton right side. A residual at the rounding level
  // of x (a few ulp) cannot be removed by changing x; feeding it to the Newton system
  // would only turn it into multiplier noise of σ = y/s times its size at active bounds.
  static double Residual(double f, double x) {
    const double r = f - x;
    return std::abs(r) <= 4.0 * kEps * std::max(1.0, std::abs(x)) ? 0.0 : r;
  }

  // Barrier-condensed LQ blocks at the current iterate for barrier mu.
  void Assemble(double mu) {
    const MpcWeights& w = p->weights;
    const double h = p->step_m;
    const double rho = penalty;
    const double wj = 2.0 * w.jerk / h;
    for (int i = 0; i <= n; ++i) {
      Mat3 hl = Mat3::Zero();  // over (V, a, u)
      Vec3 gl = Vec3::Zero();
      if (i >= 1) {
        hl(0, 0) += 2.0 * w.speed * h;
        gl(0) += 2.0 * w.speed * h * (v[i] - p->ref_speed_mps[i]);
      }
      if (i < n) {
        double f, g1, c2;
        Comfort(i, a[i], &f, &g1, &c2);
        hl(1, 1) += c2;
        gl(1) += g1;
        hl(2, 2) += 2.0 * w.input * h;
        gl(2) += 2.0 * w.input * h * u[i];
        // λᵀ∇²F of the stage, at the λ of this iterate (the Hessian is formed only here:
        // the point a solve returns is linearised for its KKT errors but needs none).
        double hlag[9];
        internal::Rk4LagrangianHessian(rk, st[i].rk, lam[i](0), lam[i](1), hlag);
        hl += Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(hlag);
      }
      ForRows(i, [&](auto rc, int k) FASP_ALWAYS_INLINE {
        constexpr int r = decltype(rc)::value;
        // 1/s and 1/t of this iterate were computed where s and t were set (Initialize,
        // the update after a step) and serve here, in RecoverSteps and in the merit slope
        // (the divisions were a fifth of an iteration's time).
        const double is = inv_s[k];
        const double sig = y[k] * is;
        sigma[k] = sig;
        double seff, geff;
        if constexpr (r < kSoftRows) {
          // h + t − s = 0, t >= 0 with cost ρ t: eliminate dt (see RecoverSteps).
          const double it = inv_t[k];
          const double sigt = z[k] * it;
          const double res = mu * is + mu * it - rho;
          const double w = 1.0 / (sig + sigt);
          sigma_t[k] = sigt;
          inv_sum[k] = w;
          seff = sig * sigt * w;
          geff = -(mu * is - sig * res * w);
        } else {
          seff = sig;
          geff = -mu * is;
        }
        constexpr int j = kVar[r];
        hl(j, j) += seff;  // coef² = 1
        gl(j) += geff * kSign[r];
      });
      if (i < n) {
        Stage& g = st[i];
        g.q_xx.setZero();
        g.q_xx.topLeftCorner<2, 2>() = hl.topLeftCorner<2, 2>();
        g.s_ux << hl(2, 0), hl(2, 1), 0.0;
        g.r_uu = hl(2, 2);
        g.q_x << gl(0), gl(1), 0.0;
        g.r_u = gl(2);
        if (i >= 1) {  // jerk W_j (u_i − u_{i−1})²/δs, u_{i−1} = x̃_i(2)
          const double dj = wj * (u[i] - u[i - 1]);
          g.q_xx(2, 2) += wj;
          g.r_uu += wj;
          g.s_ux(2) -= wj;
          g.q_x(2) -= dj;
          g.r_u += dj;
        }
      } else {
        q_nn.setZero();
        q_nn.topLeftCorner<2, 2>() = hl.topLeftCorner<2, 2>();
        q_n << gl(0), gl(1), 0.0;
      }
    }
  }

  // Riccati factorisation and backward solve with regularisation delta on the NLP
  // variables. Returns false if some Quu is not positive (wrong inertia).
  bool Riccati(double delta) {
    // Scalar recursion on the six entries of the symmetric P (the upper triangle, mirrored
    // when stored for Forward) with the structure written out: Ã = [A 0; 0 0],
    // B̃ = [b_u; 1], c̃ = [c; 0]. About half the instructions of the same recursion on
    // general Eigen 3×3 blocks; the result is the same to rounding (the Eigen products
    // summed in another order and kept P symmetric only to rounding), checked against a
    // dense solve of the KKT system in tests/controller/fast_solver_test.cpp.
    double p00 = q_nn(0, 0) + delta, p01 = q_nn(0, 1), p02 = q_nn(0, 2);
    double p11 = q_nn(1, 1) + delta, p12 = q_nn(1, 2), p22 = q_nn(2, 2);
    double pv0 = q_n(0), pv1 = q_n(1), pv2 = q_n(2);
    p_nn << p00, p01, p02, p01, p11, p12, p02, p12, p22;
    for (int i = n - 1; i >= 0; --i) {
      Stage& g = st[i];
      const double b0 = g.bu(0), b1 = g.bu(1);
      const double c0 = g.res(0), c1 = g.res(1);
      // P c̃ + p and P B̃.
      const double pc0 = p00 * c0 + p01 * c1 + pv0;
      const double pc1 = p01 * c0 + p11 * c1 + pv1;
      const double pc2 = p02 * c0 + p12 * c1 + pv2;
      const double pb0 = p00 * b0 + p01 * b1 + p02;
      const double pb1 = p01 * b0 + p11 * b1 + p12;
      const double pb2 = p02 * b0 + p12 * b1 + p22;
      const double quu = g.r_uu + (b0 * pb0 + b1 * pb1 + pb2) + delta;
      if (!(quu > 1e-12 * std::max(1.0, std::abs(g.r_uu)))) return false;
      const double qu = g.r_u + (b0 * pc0 + b1 * pc1 + pc2);
      const double inv = 1.0 / quu;
      g.k_vec = -qu * inv;
      if (i == 0) break;
      // Ãᵀ P Ã, Ãᵀ P B̃ and Ãᵀ (P c̃ + p) touch only the (V, a) block.
      const double a00 = g.a(0, 0), a01 = g.a(0, 1), a10 = g.a(1, 0), a11 = g.a(1, 1);
      const double pa00 = p00 * a00 + p01 * a10, pa01 = p00 * a01 + p01 * a11;
      const double pa10 = p01 * a00 + p11 * a10, pa11 = p01 * a01 + p11 * a11;
      const double x00 = g.q_xx(0, 0) + (a00 * pa00 + a10 * pa10) + delta;
      const double x01 = g.q_xx(0, 1) + (a00 * pa01 + a10 * pa11);
      const double x11 = g.q_xx(1, 1) + (a01 * pa01 + a11 * pa11) + delta;
      const double qux0 = g.s_ux(0) + (a00 * pb0 + a10 * pb1);
      const double qux1 = g.s_ux(1) + (a01 * pb0 + a11 * pb1);
      const double qux2 = g.s_ux(2);
      const double qx0 = g.q_x(0) + (a00 * pc0 + a10 * pc1);
      const double qx1 = g.q_x(1) + (a01 * pc0 + a11 * pc1);
      const double qx2 = g.q_x(2);
      const double k0 = -qux0 * inv, k1 = -qux1 * inv, k2 = -qux2 * inv;
      g.k_mat << k0, k1, k2;
      p00 = x00 + qux0 * k0;
      p01 = x01 + qux0 * k1;
      p02 = g.q_xx(0, 2) + qux0 * k2;
      p11 = x11 + qux1 * k1;
      p12 = g.q_xx(1, 2) + qux1 * k2;
      p22 = g.q_xx(2, 2) + qux2 * k2;
      pv0 = qx0 + qux0 * g.k_vec;
      pv1 = qx1 + qux1 * g.k_vec;
      pv2 = qx2 + qux2 * g.k_vec;
      g.p_mat << p00, p01, p02, p01, p11, p12, p02, p12, p22;
      g.p_vec << pv0, pv1, pv2;
    }
    return true;
  }

  // Forward pass: primal step and the new dynamics multipliers λ_i = P x̃ + p at i+1.
  void Forward() {
    Vec3 dx = Vec3::Zero();
    dv[0] = da[0] = 0.0;
    for (int i = 0; i < n; ++i) {
      const Stage& g = st[i];
      const double dw = (i == 0) ? g.k_vec : g.k_mat.dot(dx) + g.k_vec;
      du[i] = dw;
      Vec3 nx;
      nx(0) = g.a(0, 0) * dx(0) + g.a(0, 1) * dx(1) + g.bu(0) * dw + g.res(0);
      nx(1) = g.a(1, 0) * dx(0) + g.a(1, 1) * dx(1) + g.bu(1) * dw + g.res(1);
      nx(2) = dw;
      dx = nx;
      dv[i + 1] = dx(0);
      da[i + 1] = dx(1);
      const Vec3 pi = (i + 1 == n) ? Vec3(p_nn * dx + q_n) : Vec3(st[i + 1].p_mat * dx + st[i + 1].p_vec);
      lam_new[i] = pi.head<2>();
    }
    du[n] = 0.0;
  }

  // Slack, soft-slack and dual steps from the primal step.
  void RecoverSteps(double mu) {
    const double rho = penalty;
    for (int i = 0; i <= n; ++i) {
      ForRows(i, [&](auto rc, int k) FASP_ALWAYS_INLINE {
        constexpr int r = decltype(rc)::value;
        constexpr int j = kVar[r];
        const double dzc = kSign[r] * (j == 0 ? dv[i] : (j == 1 ? da[i] : du[i]));
        // Same iterate and μ as the last Assemble: its cached reciprocals.
        const double is = inv_s[k];
        const double sig = sigma[k];
        if constexpr (r < kSoftRows) {
          const double it = inv_t[k];
          const double sigt = sigma_t[k];
          const double res = mu * is + mu * it - rho;
          dt[k] = (res - sig * dzc) * inv_sum[k];
          ds[k] = dzc + dt[k];
          dz[k] = mu * it - z[k] - sigt * dt[k];
        } else {
          dt[k] = 0.0;
          ds[k] = dzc;
        }
        dy[k] = mu * is - y[k] - sig * ds[k];
      });
    }
  }

  // The barrier function φ_μ = base − μ·logs without the dynamics penalty, in two parts
  // so that a point's value can be kept across a change of μ: base = cost + ρ Σ t,
  // logs = Σ log of the slacks. False outside the interior.
  struct BarrierParts {
    double base = 0.0;
    double logs = 0.0;
    double At(double mu) const { return base - mu * logs; }
  };
  bool Barrier(const std::vector<double>& vv, const std::vector<double>& aa, const std::vector<double>& uu,
               const std::vector<double>& ss, const std::vector<double>& tv, BarrierParts* parts) const {
    double phi = Cost(vv, aa, uu);
    const double rho = penalty;
    double logs = 0.0;
    for (int i = 0; i <= n; ++i) {
      // One log per node of the product of its (at most 10) slacks: each lies in
      // (1e-30, 1e4) in practice, far from the double range.
      double prod = 1.0;
      bool inside = true;
      ForRows(i, [&](auto rc, int k) FASP_ALWAYS_INLINE {
        constexpr int r = decltype(rc)::value;
        inside = inside && ss[k] > 0.0;
        prod *= ss[k];
        if constexpr (r < kSoftRows) {
          inside = inside && tv[k] > 0.0;
          phi += rho * tv[k];
          prod *= tv[k];
        }
      });
      if (!inside) return false;
      logs += std::log(prod);
    }
    parts->base = phi;
    parts->logs = logs;
    return true;
  }

  // KKT errors at the current (linearised) iterate, complementarity against μ = 0.
  Errors KktErrors() const {
    const MpcWeights& w = p->weights;
    const double h = p->step_m;
    const double rho = penalty;
    const double wj = 2.0 * w.jerk / h;
    double stat = 0.0, stat_t = 0.0, comp = 0.0, viol = 0.0, dual_sum = 0.0, dyn = 0.0;
    double sigma_max = 0.0, xmax = 1.0;
    int dual_count = 0;
    const bool stalled = last_step < 1e-7;
    for (int i = 0; i <= n; ++i) {
      Vec3 gr = Vec3::Zero();
      xmax = std::max(xmax, std::abs(v[i]));
      if (i >= 1) {
        gr(0) += 2.0 * w.speed * h * (v[i] - p->ref_speed_mps[i]);
        gr(0) -= lam[i - 1](0);
        gr(1) -= lam[i - 1](1);
      }
      if (i < n) {
        double f, g1, c2;
        Comfort(i, a[i], &f, &g1, &c2);
        gr(1) += g1;
        gr(2) += 2.0 * w.input * h * u[i];
        if (i >= 1) gr(2) += wj * (u[i] - u[i - 1]);
        if (i + 1 < n) gr(2) -= wj * (u[i + 1] - u[i]);
        const Stage& g = st[i];
        gr(0) += g.a(0, 0) * lam[i](0) + g.a(1, 0) * lam[i](1);
        gr(1) += g.a(0, 1) * lam[i](0) + g.a(1, 1) * lam[i](1);
        gr(2) += g.bu(0) * lam[i](0) + g.bu(1) * lam[i](1);
        dual_sum += std::abs(lam[i](0)) + std::abs(lam[i](1));
        dual_count += 2;
        dyn = std::max({dyn, std::abs(g.f(0) - v[i + 1]), std::abs(g.f(1) - a[i + 1])});
      }
      ForRows(i, [&](auto rc, int k) FASP_ALWAYS_INLINE {
        constexpr int r = decltype(rc)::value;
        gr(kVar[r]) -= y[k] * kSign[r];
        if (stalled) sigma_max = std::max(sigma_max, y[k] / s[k]);  // used below only
        comp = std::max(comp, s[k] * y[k]);
        dual_sum += y[k];
        ++dual_count;
        if constexpr (r < kSoftRows) {
          // ρ − y − ζ = 0, relative to ρ (ζ ≈ ρ carries ρ's rounding); divided by ρ once
          // below (division by ρ > 0 is monotone, so the max is the same number).
          stat_t = std::max(stat_t, std::abs(rho - y[k] - z[k]));
          comp = std::max(comp, t[k] * z[k]);
          viol = std::max(viol, t[k] - s[k]);
        }
      });
      if (i >= 1) stat = std::max({stat, std::abs(gr(0)), std::abs(gr(1))});
      if (i < n) stat = std::max(stat, std::abs(gr(2)));
    }
    // Rounding floor of the stationarity once the iterate has stopped moving: F is
    // evaluated to ≈ 1e-15 and active bounds have σ = y/s ~ y²/μ (Ipopt stops on a
    // "tiny step" in the same situation).
    if (stalled) stat = std::max(0.0, stat - 10.0 * sigma_max * std::max(dyn, 4e-16 * xmax));
    stat_t /= rho;
    Errors er;
    er.scale = std::max(100.0, dual_sum / std::max(1, dual_count)) / 100.0;
    er.stationarity = std::max(stat / er.scale, stat_t);
    er.dynamics = dyn;
    er.complementarity = comp / er.scale;
    er.violation = std::max(0.0, viol);
    return er;
  }

  // max |s y − μ| (and t ζ − μ), scaled.
  double ComplementarityError(double mu, double scale) const {
    double c = 0.0;
    for (int i = 0; i <= n; ++i) {
      ForRows(i, [&](auto rc, int k) FASP_ALWAYS_INLINE {
        c = std::max(c, std::abs(s[k] * y[k] - mu));
        if constexpr (decltype(rc)::value < kSoftRows) c = std::max(c, std::abs(t[k] * z[k] - mu));
      });
    }
    return c / scale;
  }

  void Setup(const MpcProblem& pr) {
    p = &pr;
    rk = internal::MakeRk4Constants(pr.lag_s, pr.step_m);
    Allocate(pr.intervals);
    for (int i = 0; i <= n; ++i) {
      // |u| <= g m with m_lower = 0 has an empty interior; a relaxation of 1e-9 m/s²
      // (Ipopt relaxes bounds by 1e-8 relative by default) keeps the iteration defined.
      gm[i] = std::max(pr.gravity_mps2 * pr.mu_lower[i], 1e-9);
      cc[i] = pr.gravity_mps2 * pr.mu_lower[i] - pr.comfort_accel_mps2;
      inv_c2[i] = cc[i] > 0.0 ? 1.0 / (cc[i] * cc[i]) : 0.0;
      amax[i] = std::max(pr.comfort_accel_mps2, pr.gravity_mps2 * pr.mu_lower[i]);
      double b = pr.max_speed_mps[i];
      if (pr.terminal == TerminalKind::kTailBound && i == n) {
        const double sq = pr.terminal_speed_sq_bound;
        // V_N² <= b with b < 0 is infeasible; any bound below V_min represents it.
        b = std::min(b, sq >= 0.0 ? std::sqrt(sq) : pr.min_speed_mps - 1.0);
      }
      if (pr.terminal == TerminalKind::kInHorizonStop && i == pr.stop_node)
        b = std::min(b, pr.stop_speed_mps);
      ub[i] = b;
      for (int r = 0; r < kRows; ++r) on[Idx(i, r)] = (r <= kSpeedUpper) ? (i >= 1) : (i < n);
    }
  }

  // Initial point: primal from the warm start or the cold rollout, pushed into the
  // interior; slacks, soft slacks and duals on the central path of mu0.
  void Initialize(const MpcSolution* warm, double mu0) {
    const MpcProblem& pr = *p;
    v[0] = pr.initial_speed_mps;
    a[0] = pr.initial_accel_mps2;
    const double push = warm ? opt.warm_start_push : 1e-2;
    if (warm) {
      for (int i = 1; i <= n; ++i) {
        v[i] = warm->speed_mps[i];
        a[i] = warm->accel_mps2[i];
      }
      for (int i = 0; i < n; ++i) u[i] = warm->command_mps2[i];
    } else {
      for (int i = 0; i < n; ++i) {
        u[i] = std::clamp(pr.drag_per_m * v[i] * v[i], -gm[i], gm[i]);
        double vn, an;
        internal::Rk4(pr.drag_per_m, pr.lag_s, pr.step_m, v[i], a[i], u[i], &vn, &an);
        if (!std::isfinite(vn) || !std::isfinite(an)) {
          vn = v[i];
          an = 0.0;
        }
        v[i + 1] = std::clamp(vn, pr.min_speed_mps, std::max(ub[i + 1], pr.min_speed_mps));
        a[i + 1] = i + 1 < n ? std::clamp(an, -amax[i + 1], amax[i + 1]) : an;
      }
    }
    auto clamp_in = [push](double x, double lo, double hi) {
      if (hi - lo <= 0.0) return 0.5 * (lo + hi);
      const double pl = std::min(push * std::max(1.0, std::abs(lo)), 0.49 * (hi - lo));
      const double ph = std::min(push * std::max(1.0, std::abs(hi)), 0.49 * (hi - lo));
      return std::clamp(x, lo + pl, hi - ph);
    };
    for (int i = 1; i <= n; ++i) v[i] = clamp_in(v[i], pr.min_speed_mps, ub[i]);
    for (int i = 1; i < n; ++i) a[i] = clamp_in(a[i], -amax[i], amax[i]);
    for (int i = 0; i < n; ++i) u[i] = clamp_in(u[i], -gm[i], gm[i]);
    const double rho = penalty;
    for (int i = 0; i <= n; ++i) {
      ForRows(i, [&](auto rc, int k) FASP_ALWAYS_INLINE {
        constexpr int r = decltype(rc)::value;
        const double hv = H(i, r, v, a, u);
        if constexpr (r < kSoftRows) {
          t[k] = std::max(mu0 / rho, push - hv);
          s[k] = hv + t[k];
          z[k] = mu0 / t[k];
        } else {
          t[k] = 0.0;
          s[k] = std::max(hv, 1e-12);
        }
        y[k] = mu0 / s[k];
        inv_s[k] = 1.0 / s[k];
        if constexpr (r < kSoftRows) inv_t[k] = 1.0 / t[k];
      });
    }
    for (int i = 0; i < n; ++i) lam[i].setZero();
    if (warm && WarmDualsUsable(*warm)) {
      // Dual warm start: λ as given; y, ζ from the warm start clipped to [1, 1e4] times the
      // central value μ0/s (μ0/t) of the new slacks: rows inactive before start centred,
      // and an active row's large multiplier does not make s·y so far from μ0 that the
      // first steps are spent re-centring (1e4: measured on the closed-loop sequences,
      // median 4 → 3 Newton steps with the push below; 1e2 or no clip were worse).
      const double* m = warm->multipliers.data();
      for (int i = 0; i <= n; ++i) {
        const double* d = m + static_cast<std::size_t>(i) * kDualsPerNode;
        if (i < n) lam[i] << d[0], d[1];
        ForRows(i, [&](auto rc, int k) FASP_ALWAYS_INLINE {
          constexpr int r = decltype(rc)::value;
          y[k] = std::clamp(d[2 + r], mu0 / s[k], kWarmDualSpread * mu0 / s[k]);
          if constexpr (r < kSoftRows)
            z[k] = std::clamp(d[2 + kRows + r], mu0 / t[k], kWarmDualSpread * mu0 / t[k]);
        });
      }
    }
  }

  bool WarmDualsUsable(const MpcSolution& w) const {
    if (w.multipliers_backend != kBackendName || w.multipliers_per_node != kDualsPerNode ||
        w.multipliers.size() != static_cast<std::size_t>(n + 1) * kDualsPerNode)
      return false;
    // x·0 is NaN exactly for a non-finite x, so the sum is NaN iff some entry is not
    // finite (one pass without a branch per entry).
    double zero = 0.0;
    for (double x : w.multipliers) zero += x * 0.0;
    return zero == 0.0;
  }

  SolveStatus Run(const MpcProblem& pr, const MpcSolution* warm, int* iterations) {
    Setup(pr);
    const double mu0 = warm ? opt.initial_barrier_warm : opt.initial_barrier_cold;
    Initialize(warm, mu0);
    double mu = mu0;
    const double mu_min = opt.tolerance / 10.0;
    double nu = 1.0;
    last_step = kInf;
    delta_last = 0.0;  // a solve depends on its inputs only, not on earlier solves
    int it = 0, ls_fail = 0;
    SolveStatus status = SolveStatus::kIterationLimit;
    if (!Linearize()) {
      *iterations = 0;
      return SolveStatus::kNonFinite;
    }
    const MpcWeights& w = pr.weights;
    const double h = pr.step_m;
    const double wj = 2.0 * w.jerk / h;
    const double rho = penalty;
    BarrierParts parts, trial_parts;  // φ_μ of the current point and of a trial
    bool have_parts = false;
    // KKT errors of the current point, kept for the exit (not evaluated twice).
    Errors er_now;
    bool er_current = false;
    for (;; ++it) {
      const Errors er = KktErrors();
      er_now = er;
      er_current = true;
      if (!std::isfinite(er.stationarity) || !std::isfinite(er.dynamics) ||
          !std::isfinite(er.complementarity)) {
        status = SolveStatus::kNonFinite;
        break;
      }
      if (opt.print_level > 0)
        std::fprintf(stderr, "it %d mu %.2e stat %.2e dyn %.2e comp %.2e scale %.2e viol %.2e\n", it, mu,
                     er.stationarity, er.dynamics, er.complementarity, er.scale, er.violation);
      if (std::max({er.stationarity, er.dynamics, er.complementarity}) <= opt.tolerance) {
        status =
            er.violation > opt.infeasibility_tolerance ? SolveStatus::kInfeasible : SolveStatus::kSuccess;
        break;
      }
      if (it >= iteration_budget || OutOfTime()) break;
      // Barrier update, possibly several times.
      // (ComplementarityError, a pass over every row, only once the other two are small.)
      while (mu > mu_min && std::max(er.stationarity, er.dynamics) <= 10.0 * mu &&
             ComplementarityError(mu, er.scale) <= 10.0 * mu)
        mu = std::max(mu_min, std::min(0.2 * mu, mu * mu));
      // Newton step with inertia correction.
      Assemble(mu);
      double delta = 0.0;
      if (!Riccati(0.0)) {
        delta = delta_last == 0.0 ? 1e-4 : std::max(1e-20, delta_last / 3.0);
        bool ok = false;
        while (!(ok = Riccati(delta)) && delta < 1e40) delta *= (delta_last == 0.0 ? 100.0 : 8.0);
        if (!ok) {
          status = SolveStatus::kFailure;
          break;
        }
        delta_last = delta;
      }
      Forward();
      RecoverSteps(mu);
      // Fraction to boundary.
      const double tau = std::max(0.99, 1.0 - mu);
      double ap = 1.0, ad = 1.0;
      // Off rows hold zero steps (never written), so every row can be scanned; a sum of
      // the steps is finite iff each one is (short of an overflow to ±inf, which is then
      // reported as non-finite too).
      double step_sum = 0.0;
      for (int i = 0; i <= n; ++i) step_sum += dv[i] + da[i] + du[i];
      for (int i = 0; i <= n; ++i) {
        const int k0 = Idx(i, 0);
        for (int k = k0; k < k0 + kRows; ++k) {
          step_sum += ds[k] + dy[k];
          if (ds[k] < 0.0) ap = std::min(ap, -tau * s[k] / ds[k]);
          if (dy[k] < 0.0) ad = std::min(ad, -tau * y[k] / dy[k]);
        }
        for (int k = k0; k < k0 + kSoftRows; ++k) {
          step_sum += dt[k] + dz[k];
          if (dt[k] < 0.0) ap = std::min(ap, -tau * t[k] / dt[k]);
          if (dz[k] < 0.0) ad = std::min(ad, -tau * z[k] / dz[k]);
        }
      }
      const bool finite = std::isfinite(step_sum);
      if (!finite) {
        status = SolveStatus::kNonFinite;
        break;
      }
      // ℓ1 merit function and its directional derivative along the step.
      double lam_max = 0.0;
      for (int i = 0; i < n; ++i) lam_max = std::max(lam_max, lam_new[i].cwiseAbs().maxCoeff());
      nu = lam_max + 1.0;  // exact-penalty threshold for this step (not monotone)
      double c1 = 0.0;
      for (int i = 0; i < n; ++i) c1 += std::abs(st[i].res(0)) + std::abs(st[i].res(1));
      // φ_μ at the current point: kept from the accepted trial of the last step (the same
      // point and the same arithmetic), computed only when there is none.
      if (!have_parts) have_parts = Barrier(v, a, u, s, t, &parts);
      const double phi0 = (have_parts ? parts.At(mu) : kInf) + nu * c1;
      double dphi = -nu * c1;
      for (int i = 0; i <= n; ++i) {
        if (i >= 1) dphi += 2.0 * w.speed * h * (v[i] - pr.ref_speed_mps[i]) * dv[i];
        if (i < n) {
          double f, g1, c2;
          Comfort(i, a[i], &f, &g1, &c2);
          double gu = 2.0 * w.input * h * u[i];
          if (i >= 1) gu += wj * (u[i] - u[i - 1]);
          if (i + 1 < n) gu -= wj * (u[i + 1] - u[i]);
          dphi += gu * du[i] + g1 * da[i];
        }
        ForRows(i, [&](auto rc, int k) FASP_ALWAYS_INLINE {
          dphi -= mu * ds[k] * inv_s[k];
          if constexpr (decltype(rc)::value < kSoftRows) dphi += (rho - mu * inv_t[k]) * dt[k];
        });
      }
      auto trial = [&](double al) {
        vt[0] = v[0];
        at[0] = a[0];
        for (int i = 1; i <= n; ++i) {
          vt[i] = v[i] + al * dv[i];
          at[i] = a[i] + al * da[i];
        }
        for (int i = 0; i < n; ++i) ut[i] = u[i] + al * du[i];
        for (int i = 0; i <= n; ++i) {
          ForRows(i, [&](auto rc, int k) FASP_ALWAYS_INLINE {
            s_try[k] = s[k] + al * ds[k];
            if constexpr (decltype(rc)::value < kSoftRows) t_try[k] = t[k] + al * dt[k];
          });
        }
      };
      double rel = 0.0;
      for (int i = 0; i <= n; ++i) {
        rel = std::max(rel, std::abs(dv[i]) / (1.0 + std::abs(v[i])));
        rel = std::max(rel, std::abs(da[i]) / (1.0 + std::abs(a[i])));
        rel = std::max(rel, std::abs(du[i]) / (1.0 + std::abs(u[i])));
      }
      // Backtracking, unless the step changes the merit function only at its rounding
      // level (the primal iterate barely moves, or the predicted change is below the
      // merit's precision): then Armijo cannot judge it and the full step is taken
      // (Ipopt's "tiny step" rule).
      double alpha = ap;
      bool accepted = rel * ap <= 1e-9 || std::abs(dphi) * ap <= 1e-12 * (1.0 + std::abs(phi0));
      have_parts = false;  // unless an evaluated trial is accepted below
      // The first trial point (the full fraction-to-boundary step, accepted in nearly every
      // step of a warm solve) is linearised while its dynamics residual is evaluated
      // (the same F, bit for bit): once accepted it needs no Linearize of its own.
      bool trial_linearized = false;
      if (accepted) trial(alpha);
      for (int k = 0; k < 40 && !accepted; ++k) {
        trial(alpha);
        double tc1 = 0.0;
        double phi = kInf;
        const bool dyn_ok = k == 0 ? LinearizeAt(vt, at, ut, &st_try, &tc1) : DynamicsL1(vt, at, ut, &tc1);
        if (dyn_ok && Barrier(vt, at, ut, s_try, t_try, &trial_parts)) phi = trial_parts.At(mu) + nu * tc1;
        if (std::isfinite(phi) &&
            phi <= phi0 + 1e-4 * alpha * std::min(dphi, 0.0) + 10.0 * kEps * std::abs(phi0)) {
          accepted = true;
          parts = trial_parts;
          have_parts = true;
          trial_linearized = k == 0;
          break;
        }
        alpha *= 0.5;
        if (alpha < 1e-12) break;
      }
      if (!accepted) {
        // No acceptable step: take a short one anyway (stays interior); give up after a
        // few in a row.
        if (++ls_fail > 5) {
          status = SolveStatus::kFailure;
          break;
        }
        alpha = std::min(ap, 1e-3);
        trial(alpha);
      } else {
        ls_fail = 0;
      }
      if (opt.print_level > 1)
        std::fprintf(stderr, "  alpha %.3e ap %.3e ad %.3e delta %.1e accepted %d\n", alpha, ap, ad, delta,
                     accepted);
      last_step = alpha * rel;
      std::swap(v, vt);
      std::swap(a, at);
      std::swap(u, ut);
      const double kappa = 1e10, inv_kappa = 1e-10;
      // s and t advance by their own steps (see the file comment): the trial slacks become
      // the iterate (rows a node lacks are zero in both).
      std::swap(s, s_try);
      std::swap(t, t_try);
      for (int i = 0; i <= n; ++i) {
        ForRows(i, [&](auto rc, int k) FASP_ALWAYS_INLINE {
          // Duals kept within [1/κ, κ] × μ/s (Ipopt's κ_Σ safeguard), with 1/s (1/t)
          // kept for the next Assemble.
          const double is = 1.0 / s[k];
          inv_s[k] = is;
          const double ms = mu * is;
          y[k] = std::clamp(y[k] + ad * dy[k], ms * inv_kappa, kappa * ms);
          if constexpr (decltype(rc)::value < kSoftRows) {
            const double it = 1.0 / t[k];
            inv_t[k] = it;
            const double mt = mu * it;
            z[k] = std::clamp(z[k] + ad * dz[k], mt * inv_kappa, kappa * mt);
          }
        });
      }
      for (int i = 0; i < n; ++i) lam[i] += alpha * (lam_new[i] - lam[i]);
      er_current = false;
      if (trial_linearized) {
        std::swap(st, st_try);  // F finite there: the trial's φ was
      } else if (!Linearize()) {
        status = SolveStatus::kNonFinite;
        break;
      }
    }
    *iterations = it;
    const Errors er = er_current ? er_now : KktErrors();
    last_dyn = er.dynamics;
    last_viol = er.violation;
    // No convergence and still violating the state constraints although violation costs
    // ρ per unit: no feasible point was found (Ipopt's "restoration failed").
    if ((status == SolveStatus::kIterationLimit || status == SolveStatus::kFailure) && !time_exceeded &&
        er.violation > 1e3 * opt.infeasibility_tolerance)
      status = SolveStatus::kInfeasible;
    return status;
  }

  void Export(MpcSolution* sol) {
    sol->multipliers_backend = kBackendName;
    sol->multipliers_per_node = kDualsPerNode;
    sol->multipliers.resize(static_cast<std::size_t>(n + 1) * kDualsPerNode);
    for (int i = 0; i <= n; ++i) {
      double* d = sol->multipliers.data() + static_cast<std::size_t>(i) * kDualsPerNode;
      d[0] = i < n ? lam[i](0) : 0.0;
      d[1] = i < n ? lam[i](1) : 0.0;
      for (int r = 0; r < kRows; ++r) {
        const int k = Idx(i, r);
        d[2 + r] = on[k] ? y[k] : 0.0;
        if (r < kSoftRows) d[2 + kRows + r] = on[k] ? z[k] : 0.0;
      }
    }
    for (int i = 0; i <= n; ++i) {
      sol->speed_mps[i] = v[i];
      sol->accel_mps2[i] = a[i];
      mult.speed_upper_bound[i] = ub[i];
      mult.speed_lower[i] = i >= 1 ? y[Idx(i, kSpeedLower)] : 0.0;
      mult.speed_upper[i] = i >= 1 ? y[Idx(i, kSpeedUpper)] : 0.0;
    }
    for (int i = 0; i < n; ++i) {
      sol->command_mps2[i] = u[i];
      sol->slack[i] = Slack(i, a[i]);
      mult.dynamics_speed[i] = lam[i](0);
      mult.dynamics_accel[i] = lam[i](1);
      mult.accel_upper[i] = y[Idx(i, kAccelUpper)];
      mult.accel_lower[i] = y[Idx(i, kAccelLower)];
      mult.command_lower[i] = y[Idx(i, kCommandLower)];
      mult.command_upper[i] = y[Idx(i, kCommandUpper)];
      mult.accel_bound[i] = amax[i];
    }
  }
};

FastSolver::FastSolver(const FastSolverOptions& options) {
  options.Validate();
  impl_ = std::make_unique<Impl>(options);
}

FastSolver::~FastSolver() = default;

const FastSolverMultipliers& FastSolver::multipliers() const {
  return impl_->mult;
}
double FastSolver::last_dynamics_residual() const {
  return impl_->last_dyn;
}
double FastSolver::last_violation() const {
  return impl_->last_viol;
}

void FastSolver::Solve(const MpcProblem& problem, const MpcSolution* warm_start, MpcSolution* solution) {
  const auto t0 = std::chrono::steady_clock::now();
  problem.Validate();
  const auto nn = static_cast<std::size_t>(problem.intervals);
  solution->speed_mps.resize(nn + 1);
  solution->accel_mps2.resize(nn + 1);
  solution->command_mps2.resize(nn);
  solution->slack.resize(nn);
  solution->iterations = 0;
  auto finish = [&](SolveStatus status) {
    solution->status = status;
    solution->raw_status = static_cast<int>(status);
    solution->solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  if (!ProblemFinite(problem)) {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    for (auto* x : {&solution->speed_mps, &solution->accel_mps2, &solution->command_mps2, &solution->slack})
      std::fill(x->begin(), x->end(), nan);
    solution->objective = nan;
    solution->multipliers.clear();
    solution->multipliers_per_node = 0;
    solution->multipliers_backend.clear();
    finish(SolveStatus::kNonFinite);
    return;
  }
  const bool warm_ok = warm_start != nullptr && warm_start->speed_mps.size() == nn + 1 &&
                       warm_start->accel_mps2.size() == nn + 1 && warm_start->command_mps2.size() == nn &&
                       Finite(warm_start->speed_mps) && Finite(warm_start->accel_mps2) &&
                       Finite(warm_start->command_mps2);
  // Exact penalty: ρ must exceed the multipliers of the softened constraints, which grow
  // as the terminal bound approaches the edge of feasibility (the largest seen at a
  // solved closed-loop problem is ~5e3 against ρ = 1e6). A plan that still violates them
  // only slightly (< 1e-3) is retried once with ρ × 1e4 before kInfeasible is reported;
  // iterations add up.
  int iterations = 0;
  impl_->penalty = impl_->opt.violation_penalty;
  impl_->iteration_budget = impl_->opt.max_iterations;
  impl_->wall_start = t0;
  impl_->cpu_mark = -1.0;
  impl_->time_exceeded = false;
  SolveStatus status = impl_->Run(problem, warm_ok ? warm_start : nullptr, &iterations);
  if (status == SolveStatus::kInfeasible && impl_->last_viol < 1e-3 &&
      iterations < impl_->opt.max_iterations && !impl_->time_exceeded) {
    impl_->penalty *= 1e4;
    impl_->iteration_budget = impl_->opt.max_iterations - iterations;
    int more = 0;
    status = impl_->Run(problem, warm_ok ? warm_start : nullptr, &more);
    iterations += more;
  }
  impl_->Export(solution);
  solution->iterations = iterations;
  solution->objective = Objective(problem, solution->speed_mps, solution->command_mps2, solution->slack);
  if (status == SolveStatus::kSuccess && !std::isfinite(solution->objective))
    status = SolveStatus::kNonFinite;
  finish(status);
}

std::unique_ptr<MpcSolver> MakeFastSolver(const FastSolverOptions& options) {
  return std::make_unique<FastSolver>(options);
}

}  // namespace fasp::controller
