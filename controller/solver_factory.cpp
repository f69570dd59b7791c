// Solver registry (solver_factory.h, MakeSolver), SolveStatus names and the warm-start
// shift of mpc_solver.h.
#include "controller/solver_factory.h"

#include <stdexcept>
#include <string>

#include "controller/fast_solver.h"
#include "controller/ipopt_solver.h"
#include "controller/mpc_solver.h"

namespace fasp::controller {

std::string_view ToString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kSuccess:
      return "solved";
    case SolveStatus::kInfeasible:
      return "infeasible";
    case SolveStatus::kIterationLimit:
      return "iteration_limit";
    case SolveStatus::kNonFinite:
      return "non_finite";
    case SolveStatus::kFailure:
      return "failure";
  }
  return "failure";
}

std::string_view ToString(SolverBackend backend) {
  for (const SolverBackendName& b : kSolverBackends) {
    if (b.backend == backend) return b.name;
  }
  return "unknown";
}

bool ParseSolverBackend(std::string_view name, SolverBackend* backend) {
  for (const SolverBackendName& b : kSolverBackends) {
    if (b.name == name) {
      *backend = b.backend;
      return true;
    }
  }
  return false;
}

std::vector<std::string> SolverNames() {
  std::vector<std::string> names;
  for (const SolverBackendName& b : kSolverBackends) names.emplace_back(b.name);
  return names;
}

std::unique_ptr<MpcSolver> MakeSolver(SolverBackend backend) {
  switch (backend) {
    case SolverBackend::kIpopt:
      return MakeIpoptSolver();
    case SolverBackend::kFast:
      return MakeFastSolver();
  }
  throw std::invalid_argument("MakeSolver: not a SolverBackend");
}

std::unique_ptr<MpcSolver> MakeSolver(std::string_view name) {
  SolverBackend backend;
  if (ParseSolverBackend(name, &backend)) return MakeSolver(backend);
  std::string allowed;
  for (const SolverBackendName& b : kSolverBackends) {
    allowed += (allowed.empty() ? "\"" : ", \"") + std::string(b.name) + "\"";
  }
  throw std::invalid_argument("unknown MPC solver \"" + std::string(name) + "\" (allowed: " + allowed + ")");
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
    for (std::size_t i = 0; i + kk < s->multipliers.size(); ++i) s->multipliers[i] = s->multipliers[i + kk];
  }
}

void ShiftWarmStart(const MpcProblem& problem, const MpcSolution& plan, double distance_m,
                    MpcSolution* warm) {
  const int n = problem.intervals;
  const auto n1 = static_cast<std::size_t>(n) + 1;
  warm->speed_mps.resize(n1);
  warm->accel_mps2.resize(n1);
  warm->command_mps2.resize(n1 - 1);
  warm->slack.resize(n1 - 1);
  const int last = static_cast<int>(plan.speed_mps.size()) - 1;  // the plan's node N
  if (last < 1 || plan.accel_mps2.size() != plan.speed_mps.size() ||
      plan.command_mps2.size() != static_cast<std::size_t>(last) ||
      plan.slack.size() != static_cast<std::size_t>(last))
    throw std::invalid_argument("ShiftWarmStart: plan has inconsistent sizes");
  const double offset = distance_m / problem.step_m;
  // Node j of the warm start takes the plan at fractional node index
  //   f_j = offset + j (last − offset)/N:
  // node 0 where the vehicle now is, node N at the plan's last node, where the terminal
  // constraint (40f) still sits, linearly in between. (A plain shift f_j = j + offset,
  // holding the last node beyond the plan, leaves the terminal structure 1-2 nodes early
  // and costs the fast backend more Newton steps per solve, as does continuing the plan
  // beyond its end by the model with its last command held; docs/build_and_speed_notes.md.)
  const double last_f = static_cast<double>(last);
  const double scale = (last_f - offset) / n;
  auto map = [offset, scale](std::size_t j) { return offset + static_cast<double>(j) * scale; };
  // Linear interpolation of node values x[0..size−1] at fractional index f, held beyond
  // the last.
  auto at = [](const std::vector<double>& x, double f) {
    const int top = static_cast<int>(x.size()) - 1;
    if (f <= 0.0) return x[0];
    if (f >= top) return x[static_cast<std::size_t>(top)];
    const int i = static_cast<int>(f);
    const double w = f - i;
    return (1.0 - w) * x[i] + w * x[i + 1];
  };
  for (int j = 0; j <= n; ++j) {
    const double f = map(static_cast<std::size_t>(j));
    warm->speed_mps[j] = at(plan.speed_mps, f);
    warm->accel_mps2[j] = at(plan.accel_mps2, f);
    if (j < n) {
      warm->command_mps2[j] = at(plan.command_mps2, f);
      warm->slack[j] = at(plan.slack, f);
    }
  }
  const int k = plan.multipliers_per_node;
  const auto nodes = static_cast<std::size_t>(last) + 1;
  if (k > 0 && plan.multipliers.size() == nodes * static_cast<std::size_t>(k)) {
    const auto kk = static_cast<std::size_t>(k);
    warm->multipliers.resize(n1 * kk);
    for (std::size_t j = 0; j < n1; ++j) {
      const double f = map(j);
      const int i = f <= 0.0 ? 0 : (f >= last ? last : static_cast<int>(f));
      const double w = (f <= 0.0 || f >= last) ? 0.0 : f - i;
      const double* lo = plan.multipliers.data() + static_cast<std::size_t>(i) * kk;
      const double* hi = i < last ? lo + kk : lo;
      double* out = warm->multipliers.data() + j * kk;
      for (std::size_t m = 0; m < kk; ++m) out[m] = (1.0 - w) * lo[m] + w * hi[m];
    }
    warm->multipliers_per_node = k;
    warm->multipliers_backend = plan.multipliers_backend;
  } else {
    warm->multipliers.clear();
    warm->multipliers_per_node = 0;
    warm->multipliers_backend.clear();
  }
}

}  // namespace fasp::controller
