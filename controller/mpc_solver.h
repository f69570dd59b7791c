// The solver interface for MpcProblem (40): swappable backends (Ipopt, fast).
// Numerical outcomes are a status, never an exception (ARCHITECTURE.md "Errors").
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "controller/mpc_problem.h"

namespace fasp::controller {

enum class SolveStatus {
  kSuccess,
  kInfeasible,      // locally infeasible / restoration failed
  kIterationLimit,  // iteration or time limit
  kNonFinite,       // NaN/Inf in the problem data or iterates
  kFailure,         // any other solver failure
};

/// "solved", "infeasible", "iteration_limit", "non_finite", "failure".
std::string_view ToString(SolveStatus status);

struct MpcSolution {
  SolveStatus status = SolveStatus::kFailure;
  /// The backend's own status code (e.g. Ipopt's ApplicationReturnStatus / SolverReturn).
  int raw_status = 0;
  int iterations = -1;
  double solve_time_s = -1.0;
  double objective = 0.0;
  /// Size N+1.
  std::vector<double> speed_mps;
  std::vector<double> accel_mps2;
  /// Size N.
  std::vector<double> command_mps2;
  std::vector<double> slack;
  /// Multipliers of the plan for a dual warm start, node-major: `multipliers_per_node`
  /// values for each of the N+1 nodes, in a layout owned by the backend named
  /// `multipliers_backend` (empty: none). A backend fills them with its plan and starts
  /// its duals from a warm start that carries its own layout (others are ignored, as is
  /// a size mismatch); ShiftSolution shifts them with the nodes. A caller that builds a
  /// warm start by interpolation may interpolate them linearly per node, or clear them.
  std::vector<double> multipliers;
  int multipliers_per_node = 0;
  std::string multipliers_backend;

  bool ok() const { return status == SolveStatus::kSuccess; }
};

class MpcSolver {
 public:
  virtual ~MpcSolver() = default;
  virtual std::string_view name() const = 0;
  /// Solves `problem`; `warm_start` (may be null) is a previous solution already shifted
  /// by the caller, or any guess of the same size. Writes into `*solution` (whose vectors
  /// are reused, so a steady-state solve does not allocate).
  virtual void Solve(const MpcProblem& problem, const MpcSolution* warm_start, MpcSolution* solution) = 0;
};

/// The backend of that name in kSolverBackends (solver_factory.h), with its default options;
/// throws std::invalid_argument for an unknown name (the message lists the known ones).
std::unique_ptr<MpcSolver> MakeSolver(std::string_view name);

/// Shifts a solution one node forward in place (x_i <- x_{i+1}, last repeated; the
/// multipliers node by node), for warm starts.
void ShiftSolution(MpcSolution* solution);

/// The warm start for the next closed-loop update on `problem`, `distance_m` (>= 0, below
/// the plan's horizon) after `plan` was computed: node j of *warm is `plan` linearly
/// interpolated at the fractional node index f_j = d + j (N_plan − d)/N with
/// d = distance_m/δs — node 0 where the vehicle now is, node N at the plan's last node
/// (where the terminal constraint (40f) sits) — commands and slacks held beyond their
/// last entry (N and δs from `problem`). The multipliers are interpolated the same way,
/// node by node in the plan's layout, and keep its backend name, so a backend can
/// warm-start its duals as well. What the supervisor passes to the solver. *warm's
/// vectors are reused (no allocation once sized); warm must not be plan. Throws
/// std::invalid_argument when the plan's vectors have inconsistent sizes.
void ShiftWarmStart(const MpcProblem& problem, const MpcSolution& plan, double distance_m, MpcSolution* warm);

}  // namespace fasp::controller
