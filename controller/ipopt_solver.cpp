// Ipopt backend for the MPC problem (40): owns one IpoptApplication (created and
// initialised once) and the TNLP adapter, maps Ipopt's ApplicationReturnStatus to
// SolveStatus and keeps the raw code.
#include "controller/ipopt_solver.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpUtils.hpp>

#include "controller/ipopt_tnlp_internal.h"
#include "controller/mpc_nlp_internal.h"

namespace fasp::controller {
namespace {

[[noreturn]] void Bad(const std::string& field, double value, const std::string& range) {
  std::ostringstream os;
  os << "IpoptOptions." << field << " = " << value << " is invalid (allowed: " << range << ")";
  throw std::invalid_argument(os.str());
}

SolveStatus MapStatus(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
      return SolveStatus::kSuccess;
    case Ipopt::Infeasible_Problem_Detected:
    case Ipopt::Restoration_Failed:
      return SolveStatus::kInfeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
      return SolveStatus::kIterationLimit;
    case Ipopt::Invalid_Number_Detected:
      return SolveStatus::kNonFinite;
    default:
      return SolveStatus::kFailure;
  }
}

bool ProblemDataFinite(const MpcProblem& p) {
  auto finite = [](const std::vector<double>& v) {
    for (double x : v)
      if (!std::isfinite(x)) return false;
    return true;
  };
  if (!std::isfinite(p.initial_speed_mps) || !std::isfinite(p.initial_accel_mps2)) return false;
  if (!finite(p.ref_speed_mps) || !finite(p.max_speed_mps) || !finite(p.mu_lower)) return false;
  if (p.terminal == TerminalKind::kTailBound && !std::isfinite(p.terminal_speed_sq_bound)) return false;
  if (p.terminal == TerminalKind::kInHorizonStop && !std::isfinite(p.stop_speed_mps)) return false;
  return true;
}

bool SolutionFinite(const MpcSolution& s) {
  for (const auto* v : {&s.speed_mps, &s.accel_mps2, &s.command_mps2, &s.slack})
    for (double x : *v)
      if (!std::isfinite(x)) return false;
  return std::isfinite(s.objective);
}

bool WarmStartUsable(const MpcSolution* w, int n) {
  if (w == nullptr) return false;
  const auto nn = static_cast<std::size_t>(n);
  if (w->speed_mps.size() != nn + 1 || w->accel_mps2.size() != nn + 1 || w->command_mps2.size() != nn ||
      w->slack.size() != nn)
    return false;
  for (const auto* v : {&w->speed_mps, &w->accel_mps2, &w->command_mps2, &w->slack})
    for (double x : *v)
      if (!std::isfinite(x)) return false;
  return true;
}

// Debian's Ipopt links the sequential MUMPS (libdmumps_seq), whose fake-MPI layer keeps
// global state: two MUMPS instances used from different threads at once crash (seen as
// SIGSEGV in a 2-job Monte Carlo). Every call that can reach MUMPS — initialisation,
// solves, destruction — holds this process-wide lock, so the Ipopt backend is safe with
// any --jobs (its solves are serialised; the fast backend has no such limit).
std::mutex& MumpsMutex() {
  static std::mutex m;
  return m;
}

class IpoptMpcSolver final : public MpcSolver {
 public:
  ~IpoptMpcSolver() override {
    std::lock_guard<std::mutex> lock(MumpsMutex());
    tnlp_ = nullptr;
    app_ = nullptr;
  }

  explicit IpoptMpcSolver(const IpoptOptions& o)
      : app_(new Ipopt::IpoptApplication()), tnlp_(new internal::MpcTnlp(&nlp_)) {
    o.Validate();
    reoptimize_ = o.reuse_structure;
    max_cpu_time_s_ = o.max_cpu_time_s;
    warm_duals_ = o.warm_start_duals;
    warm_mu_init_ = o.warm_start_mu_init;
    cold_mu_init_ = o.mu_init;
    Ipopt::SmartPtr<Ipopt::OptionsList> opt = app_->Options();
    opt->SetNumericValue("tol", o.tolerance);
    opt->SetNumericValue("constr_viol_tol", o.constraint_tolerance);
    opt->SetNumericValue("acceptable_tol", o.acceptable_tolerance);
    opt->SetIntegerValue("acceptable_iter", o.acceptable_iterations);
    opt->SetNumericValue("acceptable_constr_viol_tol", o.acceptable_constraint_tolerance);
    opt->SetIntegerValue("max_iter", o.max_iterations);
    opt->SetNumericValue("max_cpu_time", o.max_cpu_time_s);
    opt->SetStringValue("linear_solver", o.linear_solver);
    opt->SetStringValue("mu_strategy", o.mu_strategy);
    opt->SetNumericValue("mu_init", o.mu_init);
    opt->SetStringValue("mu_oracle", o.mu_oracle);
    opt->SetIntegerValue("quality_function_max_section_steps", o.quality_function_max_section_steps);
    opt->SetNumericValue("constr_mult_init_max", o.constraint_multiplier_init_max);
    opt->SetNumericValue("bound_push", o.bound_push);
    opt->SetNumericValue("bound_frac", o.bound_frac);
    opt->SetNumericValue("bound_relax_factor", o.bound_relax_factor);
    opt->SetIntegerValue("mumps_mem_percent", o.mumps_mem_percent);
    opt->SetIntegerValue("mumps_pivot_order", o.mumps_pivot_order);
    opt->SetIntegerValue("mumps_scaling", o.mumps_scaling);
    opt->SetIntegerValue("mumps_permuting_scaling", o.mumps_permuting_scaling);
    opt->SetIntegerValue("print_level", o.print_level);
    opt->SetStringValue("sb", "yes");
    opt->SetStringValue("print_timing_statistics", "no");
    opt->SetStringValue("print_user_options", "no");
    opt->SetStringValue("hessian_approximation", "exact");
    opt->SetNumericValue("warm_start_bound_push", o.warm_start_bound_push);
    opt->SetNumericValue("warm_start_bound_frac", o.warm_start_bound_push);
    opt->SetNumericValue("warm_start_slack_bound_push", o.warm_start_bound_push);
    opt->SetNumericValue("warm_start_slack_bound_frac", o.warm_start_bound_push);
    opt->SetNumericValue("warm_start_mult_bound_push", o.warm_start_bound_push);
    // Initialise without reading an ipopt.opt file from the working directory.
    std::istringstream no_file;
    std::lock_guard<std::mutex> lock(MumpsMutex());
    if (app_->Initialize(no_file) != Ipopt::Solve_Succeeded)
      throw std::runtime_error("Ipopt initialisation failed (check IpoptOptions)");
  }

  std::string_view name() const override { return "ipopt"; }

  struct StructureKey {
    int intervals = 0;
    TerminalKind terminal = TerminalKind::kNone;
    int stop_node = 0;
    bool operator==(const StructureKey&) const = default;
  };

  void Solve(const MpcProblem& problem, const MpcSolution* warm_start, MpcSolution* solution) override {
    problem.Validate();
    const auto t0 = std::chrono::steady_clock::now();
    const int n = problem.intervals;
    solution->iterations = 0;
    solution->raw_status = 0;
    if (!ProblemDataFinite(problem)) {
      const auto nn = static_cast<std::size_t>(n);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      solution->speed_mps.assign(nn + 1, nan);
      solution->accel_mps2.assign(nn + 1, nan);
      solution->command_mps2.assign(nn, nan);
      solution->slack.assign(nn, nan);
      solution->objective = nan;
      solution->status = SolveStatus::kNonFinite;
      solution->raw_status = static_cast<int>(Ipopt::Invalid_Number_Detected);
      solution->solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return;
    }
    nlp_.Setup(problem);
    tnlp_->Prepare();
    double* x0 = tnlp_->start().data();
    if (WarmStartUsable(warm_start, n)) {
      nlp_.Pack(warm_start->speed_mps, warm_start->accel_mps2, warm_start->command_mps2, warm_start->slack,
                x0);
    } else {
      nlp_.DefaultStart(x0);
    }
    // Same sparsity as the previous solve: ReOptimizeTNLP keeps Ipopt's NLP and
    // algorithm objects, including MUMPS's symbolic analysis.
    const StructureKey key{n, problem.terminal,
                           problem.terminal == TerminalKind::kInHorizonStop ? problem.stop_node : 0};
    // Precaution: Ipopt's TNLPAdapter removes fixed variables (equal bounds) when it builds
    // its spaces, so a reused structure is only taken when no variable is fixed now or in
    // the previous solve. (On Ipopt 3.11.9 the conformance test with changing fixed inputs
    // passes with or without this guard.)
    bool any_fixed = false;
    for (int i = 0; i < n; ++i) {
      if (problem.mu_lower[i] == 0.0 || problem.max_speed_mps[i + 1] == problem.min_speed_mps)
        any_fixed = true;
    }
    // A solve without a usable warm start starts afresh (OptimizeTNLP), so its result never
    // depends on what this solver solved before (determinism across runs sharing a solver).
    const bool warm_usable = WarmStartUsable(warm_start, n);
    const bool reuse =
        reoptimize_ && have_structure_ && key == structure_ && !any_fixed && !previous_fixed_ && warm_usable;
    previous_fixed_ = any_fixed;
    // Ipopt 3.11 measures max_cpu_time from the IpoptData created by OptimizeTNLP, which
    // ReOptimizeTNLP keeps: re-base the limit so that it applies per solve.
    if (!reuse) cpu_start_ = Ipopt::CpuTime();
    app_->Options()->SetNumericValue("max_cpu_time", (Ipopt::CpuTime() - cpu_start_) + max_cpu_time_s_);
    const bool duals = warm_duals_ && reuse && duals_valid_;
    tnlp_->set_use_duals(duals);
    app_->Options()->SetStringValue("warm_start_init_point", duals ? "yes" : "no");
    app_->Options()->SetNumericValue("mu_init", duals ? warm_mu_init_ : cold_mu_init_);
    Ipopt::ApplicationReturnStatus raw;
    {
      std::lock_guard<std::mutex> lock(MumpsMutex());
      raw = reuse ? app_->ReOptimizeTNLP(tnlp_) : app_->OptimizeTNLP(tnlp_);
    }
    structure_ = key;
    have_structure_ = true;
    solution->raw_status = static_cast<int>(raw);
    solution->status = MapStatus(raw);
    duals_valid_ = solution->status == SolveStatus::kSuccess && tnlp_->finalized();
    Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app_->Statistics();
    solution->iterations = Ipopt::IsValid(stats) ? stats->IterationCount() : 0;
    if (tnlp_->finalized()) {
      nlp_.Unpack(tnlp_->result().data(), &solution->speed_mps, &solution->accel_mps2,
                  &solution->command_mps2, &solution->slack);
      // Recomputed from the returned plan (Ipopt's value belongs to its internal iterate).
      solution->objective = Objective(problem, solution->speed_mps, solution->command_mps2, solution->slack);
    } else {
      nlp_.Unpack(x0, &solution->speed_mps, &solution->accel_mps2, &solution->command_mps2, &solution->slack);
      solution->objective = std::numeric_limits<double>::quiet_NaN();
      if (solution->status == SolveStatus::kSuccess) solution->status = SolveStatus::kFailure;
    }
    if (solution->status == SolveStatus::kSuccess && !SolutionFinite(*solution))
      solution->status = SolveStatus::kNonFinite;
    solution->solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

 private:
  internal::MpcNlp nlp_;
  bool reoptimize_ = true;
  double max_cpu_time_s_ = 1.0;
  double cpu_start_ = 0.0;
  bool have_structure_ = false;
  bool previous_fixed_ = false;
  bool warm_duals_ = false;
  bool duals_valid_ = false;
  double warm_mu_init_ = 1e-8;
  double cold_mu_init_ = 1e-2;
  StructureKey structure_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
  Ipopt::SmartPtr<internal::MpcTnlp> tnlp_;
};

}  // namespace

void IpoptOptions::Validate() const {
  if (!(tolerance > 0.0)) Bad("tolerance", tolerance, "> 0");
  if (!(constraint_tolerance > 0.0)) Bad("constraint_tolerance", constraint_tolerance, "> 0");
  if (!(acceptable_tolerance > 0.0)) Bad("acceptable_tolerance", acceptable_tolerance, "> 0");
  if (acceptable_iterations < 0) Bad("acceptable_iterations", acceptable_iterations, ">= 0");
  if (!(acceptable_constraint_tolerance > 0.0))
    Bad("acceptable_constraint_tolerance", acceptable_constraint_tolerance, "> 0");
  if (max_iterations < 1) Bad("max_iterations", max_iterations, ">= 1");
  if (!(max_cpu_time_s > 0.0)) Bad("max_cpu_time_s", max_cpu_time_s, "> 0");
  if (linear_solver.empty())
    throw std::invalid_argument("IpoptOptions.linear_solver is empty (allowed: e.g. \"mumps\")");
  if (mu_strategy != "monotone" && mu_strategy != "adaptive")
    throw std::invalid_argument("IpoptOptions.mu_strategy = \"" + mu_strategy +
                                "\" is invalid (allowed: \"monotone\", \"adaptive\")");
  if (mu_oracle != "quality-function" && mu_oracle != "probing" && mu_oracle != "loqo")
    throw std::invalid_argument("IpoptOptions.mu_oracle = \"" + mu_oracle +
                                "\" is invalid (allowed: \"quality-function\", \"probing\", "
                                "\"loqo\")");
  if (quality_function_max_section_steps < 0)
    Bad("quality_function_max_section_steps", quality_function_max_section_steps, ">= 0");
  if (!(constraint_multiplier_init_max >= 0.0))
    Bad("constraint_multiplier_init_max", constraint_multiplier_init_max, ">= 0");
  if (!(mu_init > 0.0)) Bad("mu_init", mu_init, "> 0");
  if (!(warm_start_mu_init > 0.0)) Bad("warm_start_mu_init", warm_start_mu_init, "> 0");
  if (!(warm_start_bound_push > 0.0 && warm_start_bound_push <= 0.5))
    Bad("warm_start_bound_push", warm_start_bound_push, "(0, 0.5]");
  if (!(bound_push > 0.0)) Bad("bound_push", bound_push, "> 0");
  if (!(bound_frac > 0.0 && bound_frac <= 0.5)) Bad("bound_frac", bound_frac, "(0, 0.5]");
  if (!(bound_relax_factor >= 0.0)) Bad("bound_relax_factor", bound_relax_factor, ">= 0");
  if (mumps_mem_percent < 1) Bad("mumps_mem_percent", mumps_mem_percent, ">= 1");
  if (mumps_pivot_order < 0 || mumps_pivot_order > 7) Bad("mumps_pivot_order", mumps_pivot_order, "0..7");
  if (mumps_scaling < -2 || mumps_scaling > 77) Bad("mumps_scaling", mumps_scaling, "-2..77");
  if (mumps_permuting_scaling < 0 || mumps_permuting_scaling > 7)
    Bad("mumps_permuting_scaling", mumps_permuting_scaling, "0..7");
  if (print_level < 0 || print_level > 12) Bad("print_level", print_level, "0..12");
}

std::unique_ptr<MpcSolver> MakeIpoptSolver(const IpoptOptions& options) {
  return std::make_unique<IpoptMpcSolver>(options);
}

}  // namespace fasp::controller
