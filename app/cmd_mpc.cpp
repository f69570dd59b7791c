// `fasp mpc`: one supervisor update + MPC solve (40) at a given state, printing the plan.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "controller/mpc_problem.h"
#include "controller/supervisor.h"
#include "gp/friction_field.h"
#include "sim/scenario/scenario.h"

namespace fasp::app {

Action RegisterMpc(CLI::App& app) {
  struct Args {
    std::string scenario;
    double ego_m = 0.0;
    double speed_kph = 0.0;
    double accel_mps2 = 0.0;
    std::optional<double> risk;
    std::optional<double> obstacle_m;
    std::optional<double> lead_m;
    std::optional<double> lead_speed_kph;
    std::string solver;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("mpc", "One chance-constrained MPC solve (eq. 40) at a given state");
  cmd->add_option("--scenario", args->scenario, "Scenario file (TOML)")->required();
  cmd->add_option("--ego-m", args->ego_m, "Ego position S [m]")->required();
  cmd->add_option("--speed-kph", args->speed_kph, "Ego speed [km/h]")
      ->required()
      ->check(CLI::Range(0.0, 400.0));
  cmd->add_option("--accel-mps2", args->accel_mps2, "Acceleration state a_v [m/s^2] (default 0)")
      ->check(CLI::Range(-20.0, 20.0));
  cmd->add_option("--risk", args->risk, "Risk α_T in (0, 1) (default: controller.risk)")
      ->check(CLI::Range(0.0, 1.0));
  auto* obs =
      cmd->add_option("--obstacle-m", args->obstacle_m, "Stationary obstacle position [m] (AEB, eq. 27)");
  auto* lead = cmd->add_option("--lead-m", args->lead_m, "Lead vehicle position [m] (ACC, eqs. 28-29)");
  auto* lead_v = cmd->add_option("--lead-speed-kph", args->lead_speed_kph, "Lead vehicle speed [km/h]")
                     ->check(CLI::Range(0.0, 400.0));
  lead->needs(lead_v);
  lead_v->needs(lead);
  obs->excludes(lead);
  AddSolverOption(cmd, &args->solver, "MPC solver backend (default: controller.solver)");
  cmd->add_flag("--json", args->json, "Print one JSON object");

  return [args]() {
    sim::ScenarioSet set = sim::LoadScenarioFile(args->scenario, ScenarioReadOptions());
    sim::Scenario s = set.base;
    if (args->risk) {
      if (!(*args->risk >= sim::kMinRisk && *args->risk < 1.0))
        throw UsageError(RiskRangeMessage(*args->risk));
      s.controller.risk = *args->risk;
    }
    if (!args->solver.empty()) s.solver = args->solver;
    gp::FrictionField field(s.friction);
    controller::Supervisor sup(s.controller, field, controller::MakeSolver(s.solver));
    controller::StoppingRequirement req;
    if (args->obstacle_m) {
      req.kind = controller::StoppingRequirement::Kind::kObstacle;
      req.obstacle_m = *args->obstacle_m;
    } else if (args->lead_m) {
      req.kind = controller::StoppingRequirement::Kind::kLead;
      req.lead_position_m = *args->lead_m;
      req.lead_speed_mps = *args->lead_speed_kph / 3.6;
    } else {
      req.kind = controller::StoppingRequirement::Kind::kConstantDistance;
      req.distance_m = s.aeb.cruise_stopping_distance_m;
    }
    controller::EgoState ego{args->ego_m, args->speed_kph / 3.6, args->accel_mps2};
    const controller::ControlOutput& out = sup.Update(ego, req);
    const controller::MpcProblem& p = sup.problem();
    const controller::MpcSolution& sol = sup.plan();

    // The plan: the solver's when it solved; else the deterministic full-braking rollout of
    // the prediction model (what the supervisor applies).
    const int n = p.intervals;
    std::vector<double> v(n + 1), a(n + 1), u(n), e(n, 0.0);
    const bool have_plan = out.solved && !out.fallback && sol.speed_mps.size() == static_cast<size_t>(n + 1);
    if (have_plan) {
      v = sol.speed_mps;
      a = sol.accel_mps2;
      u = sol.command_mps2;
      e = sol.slack;
    } else {
      v[0] = p.initial_speed_mps;
      a[0] = p.initial_accel_mps2;
      for (int i = 0; i < n; ++i) {
        u[i] = -p.gravity_mps2 * p.mu_lower[i];
        controller::Rk4Step(p, std::max(v[i], p.min_speed_mps), a[i], u[i], &v[i + 1], &a[i + 1]);
      }
    }
    std::string status = (out.solved || out.skipped_infeasible)
                             ? std::string(controller::ToString(out.status))
                             : "not_solved_full_braking";
    const double solve_ms = out.solved ? sol.solve_time_s * 1e3 : 0.0;
    const int iterations = out.solved ? sol.iterations : 0;

    if (args->json) {
      nlohmann::ordered_json j;
      j["status"] = status;
      j["solve_time_ms"] = solve_ms;
      j["iterations"] = iterations;
      j["available_distance_m"] = out.available_distance_m;
      j["mode"] = std::string(controller::ToString(out.mode));
      if (out.tail.active) {
        nlohmann::ordered_json t;
        t["from_m"] = out.tail.from_m;
        t["to_m"] = out.tail.to_m;
        t["work_mean_J_per_kg"] = out.tail.work.mean_J_per_kg;
        t["work_std_J_per_kg"] = out.tail.work.std_J_per_kg;
        t["terminal_speed_bound_mps"] = std::isfinite(out.tail.terminal_speed_bound_mps)
                                            ? nlohmann::ordered_json(out.tail.terminal_speed_bound_mps)
                                            : nlohmann::ordered_json(nullptr);
        j["tail"] = t;
      } else {
        j["tail"] = nullptr;
      }
      j["nodes"] = nlohmann::ordered_json::array();
      for (int i = 0; i <= n; ++i) {
        nlohmann::ordered_json node;
        node["s_m"] = args->ego_m + i * p.step_m;
        node["speed_mps"] = v[i];
        node["accel_mps2"] = a[i];
        node["command_mps2"] = i < n ? nlohmann::ordered_json(u[i]) : nlohmann::ordered_json(nullptr);
        node["slack"] = i < n ? nlohmann::ordered_json(e[i]) : nlohmann::ordered_json(nullptr);
        j["nodes"].push_back(node);
      }
      std::cout << j.dump(2) << '\n';
      return 0;
    }
    std::printf("status      %s (%d iterations, %.3f ms, solver %s)\n", status.c_str(), iterations, solve_ms,
                s.solver.c_str());
    std::printf("mode        %s\n", std::string(controller::ToString(out.mode)).c_str());
    std::printf("S*_eff      %.3f m\n", out.available_distance_m);
    if (out.tail.active) {
      std::printf("tail        [%.2f, %.2f] m   W mean %.3f J/kg  std %.3f J/kg   V_N <= %.4f m/s\n",
                  out.tail.from_m, out.tail.to_m, out.tail.work.mean_J_per_kg, out.tail.work.std_J_per_kg,
                  out.tail.terminal_speed_bound_mps);
    }
    std::printf("command     %.4f m/s^2%s\n", out.command_mps2,
                out.fallback ? "  (fallback: full braking)" : "");
    std::printf("\n%8s %10s %10s %12s %12s %8s %9s\n", "s [m]", "V [km/h]", "V [m/s]", "a_v [m/s2]",
                "a_vd [m/s2]", "slack", "m_lower");
    for (int i = 0; i <= n; ++i) {
      if (i < n) {
        std::printf("%8.2f %10.3f %10.4f %12.4f %12.4f %8.4f %9.4f\n", args->ego_m + i * p.step_m, v[i] * 3.6,
                    v[i], a[i], u[i], e[i], p.mu_lower[i]);
      } else {
        std::printf("%8.2f %10.3f %10.4f %12.4f %12s %8s %9.4f\n", args->ego_m + i * p.step_m, v[i] * 3.6,
                    v[i], a[i], "-", "-", p.mu_lower[i]);
      }
    }
    return 0;
  };
}

}  // namespace fasp::app
