// The structure-exploiting backend for the MPC problem (40) (paper §IV, §VII-D): a
// primal–dual interior-point method on the NLP whose Newton systems are solved by a
// Riccati recursion over the N stages (see fast_solver.cpp for the design).
#pragma once

#include <memory>
#include <vector>

#include "controller/mpc_solver.h"

namespace fasp::controller {

/// Options of the fast backend. None of them is given by the paper (it uses CasADi +
/// IPOPT, §IX); all are assumptions chosen for problem (40) at the paper's scale.
struct FastSolverOptions {
  /// Convergence tolerance on the (scaled) KKT error: stationarity, dynamics residual
  /// and complementarity. > 0.
  double tolerance = 1e-9;
  /// Iteration limit: Newton steps per Solve (the penalty retry included); reaching it
  /// gives kIterationLimit. >= 1.
  int max_iterations = 150;
  /// Time budget per Solve [s], checked once per Newton step: the solve ends with
  /// kIterationLimit once its wall time exceeds the budget and it has then used another
  /// max_solve_time_s of the calling thread's CPU time (so preemption on a loaded machine
  /// never ends a solve, and the CPU clock, a system call, is not read in a normal solve).
  /// A safety net: a warm solve takes ~20–30 µs and 150 steps ~1.5 ms, so the default is
  /// never reached by a healthy problem and results stay independent of load and --jobs.
  /// > 0.
  double max_solve_time_s = 0.05;
  /// Initial barrier parameter without / with a warm start. > 0.
  double initial_barrier_cold = 1e-1;
  double initial_barrier_warm = 1e-5;
  /// Distance a warm-started primal point is pushed into its bounds (relative to
  /// max(1, |bound|)); the cold start uses 1e-2. With the dual warm start a small push
  /// keeps the point where the previous solve left it (1e-8: median 3 Newton steps on
  /// the closed-loop sequences, 1e-5 gave 4). > 0.
  double warm_start_push = 1e-8;
  /// Exact ℓ1 penalty on the violation of the state constraints (40c), (40d), (40f).
  /// They are softened only to detect infeasibility: a converged plan whose violation
  /// exceeds `infeasibility_tolerance` is reported as kInfeasible. Must exceed the
  /// largest multiplier of these constraints at any feasible optimum. > 0.
  double violation_penalty = 1e6;
  /// Largest state-constraint violation accepted as feasible [m/s or m/s²]. > 0.
  double infeasibility_tolerance = 1e-7;
  /// Iteration log on stderr: 0 = silent, 1 = KKT errors per iteration, 2 = also steps.
  int print_level = 0;

  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// Multipliers of the last solve, for checking the KKT conditions. The backend solves
/// (40) with the comfort slack eliminated: for W_a >= 0 the best ε_i for a given a_i is
/// ε_i = max(0, (|a_i| − a_cmax)/c_i), c_i = g m_i − a_cmax (or 0 when c_i <= 0), so
/// (40d) with 0 <= ε_i <= 1 becomes |a_i| <= a_max,i = max(a_cmax, g m_i) and the cost
/// W_a ε_i² δs becomes W_a δs (max(0, |a_i| − a_cmax)/c_i)² (a C¹ function of a_i).
/// Sign convention: the Lagrangian of this equivalent problem is
///   L = J + Σ_i λ_i · (F(x_i, u_i) − x_{i+1}) − Σ_k y_k h_k(x, u)
/// with every inequality written h_k >= 0 and y_k >= 0:
///   speed_lower_i:   V_i − V_min                       (i = 1..N)
///   speed_upper_i:   V_ub,i − V_i, V_ub,i = V_max,i, lowered at node N to
///                    sqrt(terminal_speed_sq_bound) (kTailBound) or at stop_node to
///                    stop_speed_mps (kInHorizonStop)    (i = 1..N)
///   accel_upper_i:   a_max,i − a_i,  accel_lower_i: a_i + a_max,i   (i = 0..N-1)
///   command_lower_i: u_i + g m_i,    command_upper_i: g m_i − u_i   (i = 0..N-1)
/// Speed vectors have size N+1 (entry 0 unused, zero); the others size N.
struct FastSolverMultipliers {
  std::vector<double> dynamics_speed, dynamics_accel;  // λ_i, size N (row i: stage i)
  std::vector<double> speed_lower, speed_upper;
  std::vector<double> accel_upper, accel_lower;
  std::vector<double> command_lower, command_upper;
  /// V_ub,i (size N+1) and a_max,i (size N) used above.
  std::vector<double> speed_upper_bound;
  std::vector<double> accel_bound;
};

/// The fast backend (name() == "fast"). Allocates on the first solve for a given N and
/// not again while N is unchanged.
class FastSolver final : public MpcSolver {
 public:
  explicit FastSolver(const FastSolverOptions& options = {});
  ~FastSolver() override;
  FastSolver(const FastSolver&) = delete;
  FastSolver& operator=(const FastSolver&) = delete;

  std::string_view name() const override { return "fast"; }
  void Solve(const MpcProblem& problem, const MpcSolution* warm_start, MpcSolution* solution) override;

  /// Multipliers at the point returned by the last Solve.
  const FastSolverMultipliers& multipliers() const;
  /// Largest dynamics residual |F(x_i,u_i) − x_{i+1}| and largest state-constraint
  /// violation at the point returned by the last Solve.
  double last_dynamics_residual() const;
  double last_violation() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The fast backend as an MpcSolver. Throws std::invalid_argument for bad options.
std::unique_ptr<MpcSolver> MakeFastSolver(const FastSolverOptions& options = {});

}  // namespace fasp::controller
