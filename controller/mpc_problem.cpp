// MpcProblem (40): sizing, validation, the RK4 step over δs of the spatial dynamics (6)
// with f from (3), and the objective (40a), all independent of any solver.
#include "controller/mpc_problem.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "controller/rk4_internal.h"

namespace fasp::controller {
namespace {

[[noreturn]] void Bad(const std::string& field, double value, const std::string& range) {
  std::ostringstream os;
  os << "MpcProblem." << field << " = " << value << " is invalid (allowed: " << range << ")";
  throw std::invalid_argument(os.str());
}

}  // namespace

void MpcProblem::Resize(int n) {
  if (n < 2) Bad("intervals", n, ">= 2");
  intervals = n;
  const auto size = static_cast<std::size_t>(n) + 1;
  ref_speed_mps.resize(size);
  max_speed_mps.resize(size);
  mu_lower.resize(size);
}

// Structural checks throw; non-finite per-node data is left to the solver, which reports
// it as SolveStatus::kNonFinite (a numerical outcome, ARCHITECTURE.md "Errors"). Range
// checks are written so that NaN passes them.
void MpcProblem::Validate() const {
  if (intervals < 2) Bad("intervals", intervals, ">= 2");
  if (!(step_m > 0.0) || !std::isfinite(step_m)) Bad("step_m", step_m, "> 0, finite");
  if (!(gravity_mps2 > 0.0)) Bad("gravity_mps2", gravity_mps2, "> 0");
  if (drag_per_m < 0.0) Bad("drag_per_m", drag_per_m, ">= 0");
  if (!(lag_s > 0.0)) Bad("lag_s", lag_s, "> 0");
  if (!(comfort_accel_mps2 > 0.0)) Bad("comfort_accel_mps2", comfort_accel_mps2, "> 0");
  if (!(min_speed_mps > 0.0)) Bad("min_speed_mps", min_speed_mps, "> 0");
  if (weights.speed < 0.0) Bad("weights.speed", weights.speed, ">= 0");
  if (weights.input < 0.0) Bad("weights.input", weights.input, ">= 0");
  if (weights.slack < 0.0) Bad("weights.slack", weights.slack, ">= 0");
  if (weights.jerk < 0.0) Bad("weights.jerk", weights.jerk, ">= 0");
  if (initial_speed_mps <= 0.0) Bad("initial_speed_mps", initial_speed_mps, "> 0");
  const auto size = static_cast<std::size_t>(intervals) + 1;
  if (ref_speed_mps.size() != size)
    Bad("ref_speed_mps.size()", static_cast<double>(ref_speed_mps.size()), "intervals + 1");
  if (max_speed_mps.size() != size)
    Bad("max_speed_mps.size()", static_cast<double>(max_speed_mps.size()), "intervals + 1");
  if (mu_lower.size() != size) Bad("mu_lower.size()", static_cast<double>(mu_lower.size()), "intervals + 1");
  for (std::size_t i = 0; i < size; ++i) {
    if (max_speed_mps[i] < min_speed_mps)
      Bad("max_speed_mps[" + std::to_string(i) + "]", max_speed_mps[i], ">= min_speed_mps");
    if (mu_lower[i] < 0.0) Bad("mu_lower[" + std::to_string(i) + "]", mu_lower[i], ">= 0");
  }
  if (terminal == TerminalKind::kInHorizonStop) {
    if (stop_node < 1 || stop_node > intervals) Bad("stop_node", stop_node, "1..intervals");
    if (stop_speed_mps <= 0.0) Bad("stop_speed_mps", stop_speed_mps, "> 0");
  }
}

double MinStableLagS(double step, double speed) {
  return step / (kRk4StabilityLimit * speed);
}

void Rk4Step(const MpcProblem& problem, double v, double a, double u, double* v_next, double* a_next) {
  internal::Rk4(problem.drag_per_m, problem.lag_s, problem.step_m, v, a, u, v_next, a_next);
}

double Objective(const MpcProblem& problem, const std::vector<double>& speed_mps,
                 const std::vector<double>& command_mps2, const std::vector<double>& slack) {
  const int n = problem.intervals;
  const double ds = problem.step_m;
  const MpcWeights& w = problem.weights;
  double j = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double e = speed_mps[i] - problem.ref_speed_mps[i];
    j += w.speed * e * e * ds;
  }
  for (int i = 0; i < n; ++i) {
    j += (w.slack * slack[i] * slack[i] + w.input * command_mps2[i] * command_mps2[i]) * ds;
  }
  for (int i = 0; i + 1 < n; ++i) {
    const double du = command_mps2[i + 1] - command_mps2[i];
    j += w.jerk * du * du / ds;
  }
  return j;
}

}  // namespace fasp::controller
