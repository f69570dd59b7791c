// Every registered MPC backend; the conformance suite (mpc_conformance_test.cpp) runs
// once per name. A new backend appends its name here and a case to MakeBackend.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include "controller/fast_solver.h"
#include "controller/ipopt_solver.h"
#include "controller/mpc_solver.h"

namespace fasp::controller::testing {

inline constexpr std::string_view kBackends[] = {"ipopt", "fast"};

/// The budget every backend offers: Newton/IPM iterations and time per solve [s].
struct SolveBudget {
  int max_iterations = 0;
  double max_time_s = 0.0;
};

/// Backend `name` with the given budget (other options at their defaults).
inline std::unique_ptr<MpcSolver> MakeBackend(std::string_view name, const SolveBudget& b) {
  if (name == "fast") {
    FastSolverOptions o;
    o.max_iterations = b.max_iterations;
    o.max_solve_time_s = b.max_time_s;
    return MakeFastSolver(o);
  }
  if (name == "ipopt") {
    IpoptOptions o;
    o.max_iterations = b.max_iterations;
    o.max_cpu_time_s = b.max_time_s;
    return MakeIpoptSolver(o);
  }
  throw std::invalid_argument("MakeBackend: no budget mapping for \"" + std::string(name) + "\"");
}

}  // namespace fasp::controller::testing
