// `fasp gp`: the friction field ahead of the ego on a grid as CSV: posterior mean,
// planning standard deviation (camera inflation (11)-(12) included) and bounds (37)-(38).
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "app/commands.h"
#include "gp/friction_field.h"
#include "results/atomic_file.h"
#include "sim/scenario/scenario.h"

namespace fasp::app {

Action RegisterGp(CLI::App& app) {
  struct Args {
    std::string scenario;
    double ego_m = 0.0;
    double to_m = 100.0;
    double step_m = 1.0;
    std::optional<double> risk;
    std::string csv;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("gp", "Friction field ahead of the ego on a grid, as CSV (eqs. 8-16, 37-38)");
  cmd->add_option("--scenario", args->scenario, "Scenario file (TOML)")->required();
  cmd->add_option("--ego-m", args->ego_m, "Ego position S [m] (camera confidence counts from here)");
  cmd->add_option("--to-m", args->to_m, "Distance ahead of the ego to cover [m] (default 100)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--step-m", args->step_m, "Grid step [m] (default 1)")->check(CLI::PositiveNumber);
  cmd->add_option("--risk", args->risk, "Risk for the bounds (default: controller.risk)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--csv", args->csv, "Output CSV file")->required();

  return [args]() {
    sim::ScenarioSet set = sim::LoadScenarioFile(args->scenario, ScenarioReadOptions());
    const sim::Scenario& s = set.base;
    double risk = args->risk.value_or(s.controller.risk);
    if (!(risk >= sim::kMinRisk && risk < 1.0)) throw UsageError(RiskRangeMessage(risk));
    std::filesystem::path out(args->csv);
    std::filesystem::path dir = out.parent_path().empty() ? std::filesystem::path(".") : out.parent_path();
    results::RequireOutputDir(dir, false);
    if (args->to_m / args->step_m > 1e7) throw UsageError("--to-m / --step-m gives more than 1e7 rows");
    gp::FrictionField field(s.friction);
    std::ostringstream csv;
    csv << "s_m,mean,std,lower,upper\n";
    const long n = static_cast<long>(std::floor(args->to_m / args->step_m + 1e-9));
    char line[256];
    for (long i = 0; i <= n; ++i) {
      double sm = args->ego_m + i * args->step_m;
      double mean = field.PosteriorMean(sm, args->ego_m);
      double sd = field.PosteriorStd(sm, args->ego_m);
      std::snprintf(line, sizeof line, "%.6f,%.9f,%.9f,%.9f,%.9f\n", sm, mean, sd,
                    field.Lower(sm, args->ego_m, risk), field.Upper(sm, args->ego_m, risk));
      csv << line;
    }
    results::WriteFileAtomic(out, csv.str());
    return 0;
  };
}

}  // namespace fasp::app
