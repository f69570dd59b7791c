// Solver registry (MakeSolver), SolveStatus names and the warm-start shift of
// mpc_solver.h.
#include <stdexcept>
#include <string>

#include "controller/fast_solver.h"
#include "controller/ipopt_solver.h"
#include "controller/mpc_solver.h"

namespace fasp::controller {

std::string_view ToString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kSuccess: return "solved";
    case SolveStatus::kInfeasible: return "infeasible";
    case SolveStatus::kIterationLimit: return "iteration_limit";
    case SolveStatus::kNonFinite: return "non_finite";
    case SolveStatus::kFailure: return "failure";
  }
  return "failure";
}

std::unique_ptr<MpcSolver> MakeSolver(std::string_view name) {
  if (name == "ipopt") return MakeIpoptSolver();
  if (name == "fast") return MakeFastSolver();
  // Further backends register here, one line each.
  throw std::invalid_argument("unknown MPC solver \"" + std::string(name) +
                              "\" (allowed: \"ipopt\", \"fast\")");
}

void ShiftSolution(MpcSolution* s) {
  auto shift = [](std::vector<double>& v) {
    if (v.size() < 2) return;
    for (std::size_t i = 0; i + 1 < v.size(); ++i) v[i] = v[i + 1];
  };
  shift(s->speed_mps);
  shift(s->accel_mps2);
  shift(s->command_mps2);
  shift(s->slack);
  const int k = s->multipliers_per_node;
  if (k > 0 && s->multipliers.size() % static_cast<std::size_t>(k) == 0 &&
      s->multipliers.size() >= 2 * static_cast<std::size_t>(k)) {
    const std::size_t kk = static_cast<std::size_t>(k);
    for (std::size_t i = 0; i + kk < s->multipliers.size(); ++i)
      s->multipliers[i] = s->multipliers[i + kk];
  }
}

}  // namespace fasp::controller
