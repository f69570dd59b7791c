// `fasp risk`: friction work over [S, S+L] ahead of the ego (22)-(23), the stopping risk
// at speed V (19)-(25) and the largest speed meeting risk ε (26).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "gp/friction_field.h"
#include "gp/stopping_risk.h"
#include "sim/scenario/scenario.h"

namespace fasp::app {

Action RegisterRisk(CLI::App& app) {
  struct Args {
    std::string scenario;
    double speed_kph = 0.0;
    double distance_m = 0.0;
    double target_speed_kph = 5.0;  // V_f = 5 km/h (§IX)
    std::optional<double> risk;
    double ego_m = 0.0;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "risk", "Stopping risk at a speed over a distance, and the largest speed meeting a risk (eqs. 19-26)");
  cmd->add_option("--scenario", args->scenario, "Scenario file (TOML)")->required();
  cmd->add_option("--speed-kph", args->speed_kph, "Speed V0 [km/h]")
      ->required()
      ->check(CLI::Range(0.0, 400.0));
  cmd->add_option("--distance-m", args->distance_m, "Available stopping distance L [m]")
      ->required()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--target-speed-kph", args->target_speed_kph, "Target speed V_f [km/h] (default 5, §IX)")
      ->check(CLI::Range(0.0, 400.0));
  cmd->add_option("--risk", args->risk, "Risk ε in (0, 1) for the safe speed (default: controller.risk)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--ego-m", args->ego_m, "Ego position S [m]; the interval is [S, S+L]");
  cmd->add_flag("--json", args->json, "Print one JSON object");

  return [args]() {
    sim::ScenarioSet set = sim::LoadScenarioFile(args->scenario, ScenarioReadOptions());
    const sim::Scenario& s = set.base;
    double risk = args->risk.value_or(s.controller.risk);
    if (!(risk >= sim::kMinRisk && risk < 1.0)) throw UsageError(RiskRangeMessage(risk));
    gp::FrictionField field(s.friction);
    const double v0 = args->speed_kph / 3.6;
    const double vf = args->target_speed_kph / 3.6;
    gp::WorkStats w = field.Work(args->ego_m, args->ego_m + args->distance_m, args->ego_m);
    double p = gp::StoppingRisk(w, v0, vf);
    std::optional<double> vmax = gp::MaxSafeSpeed(w, vf, risk);
    if (args->json) {
      nlohmann::json j;
      j["work_mean_J_per_kg"] = w.mean_J_per_kg;
      j["work_std_J_per_kg"] = w.std_J_per_kg;
      j["stopping_risk"] = p;
      j["max_speed_kph"] = vmax ? nlohmann::json(*vmax * 3.6) : nlohmann::json(nullptr);
      std::cout << j.dump() << '\n';
      return 0;
    }
    std::printf("scenario        %s\n", s.name.c_str());
    std::printf("interval        [%.2f, %.2f] m (ego at %.2f m)\n", args->ego_m,
                args->ego_m + args->distance_m, args->ego_m);
    std::printf("friction work   mean %10.4f J/kg   std %10.4f J/kg\n", w.mean_J_per_kg, w.std_J_per_kg);
    std::printf("stopping risk   P(V(L) > %.1f km/h) at %.1f km/h = %.6g\n", args->target_speed_kph,
                args->speed_kph, p);
    if (vmax) {
      std::printf("safe speed      %.3f km/h at risk %.4g\n", *vmax * 3.6, risk);
    } else {
      std::printf("safe speed      infeasible at risk %.4g (right side of (26) <= V_f^2)\n", risk);
    }
    return 0;
  };
}

}  // namespace fasp::app
