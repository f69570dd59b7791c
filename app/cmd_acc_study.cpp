// `fasp acc-study`: the ACC roads of one or more suite folders under several lead models
// (acc.lead_friction, default "upper" and "shared_road"), hit rate against the prescribed
// risk and the following distance (docs/acc_shared_road.md): acc_study.csv/json and
// acc_study.png.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "app/acc_study_points.h"
#include "app/assets_dir.h"
#include "app/commands.h"
#include "dist/mpi_context.h"
#include "render/acc_study_figure.h"
#include "results/atomic_file.h"
#include "sim/studies/acc_study.h"
#include "sim/studies/calibration.h"

namespace fasp::app {

std::vector<render::AccStudyPoint> AccStudyPoints(const std::vector<sim::AccStudyRow>& rows) {
  std::vector<render::AccStudyPoint> out;
  for (const sim::AccStudyRow& r : rows) {
    render::AccStudyPoint p;
    p.road = r.road;
    p.model = r.lead_friction;
    p.risk = r.risk;
    p.hit_rate = r.hit_rate;
    p.ci95_low = r.ci95_low;
    p.ci95_high = r.ci95_high;
    p.hits = r.hits;
    p.runs = r.runs;
    p.pre_braking_gap_m = r.pre_braking_gap_m;
    p.cruise_time_gap_s = r.cruise_time_gap_s;
    out.push_back(p);
  }
  return out;
}

Action RegisterAccStudy(CLI::App& app) {
  struct Args {
    std::vector<std::string> suites = {DefaultAssetsDir() + "/calibration",
                                       DefaultAssetsDir() + "/acc_roads"};
    std::string models = "upper,shared_road";
    int runs = 1000;
    std::uint64_t seed = 1;
    int jobs = 0;
    std::string out;
    std::string solver;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "acc-study",
      "ACC lead models on the ACC roads of suite folders: hit rate against risk and following distance");
  cmd->add_option("--suite", args->suites, "Folders of road files (*.toml; the ACC ones are run)")
      ->capture_default_str();
  cmd->add_option("--models", args->models, "Lead models, comma-separated (upper, mean, shared_road)")
      ->capture_default_str();
  cmd->add_option("--runs", args->runs, "Runs per road, risk and model")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Base seed")->capture_default_str();
  cmd->add_option("--jobs", args->jobs, JobsHelp())->check(CLI::Range(0, 1024));
  cmd->add_option("--out", args->out, "Output directory (created if its parent exists)")->required();
  AddSolverOption(cmd, &args->solver, "Override controller.solver");
  AddMpiFooter(cmd);

  return [args]() {
    sim::AccStudyOptions o;
    o.lead_models.clear();
    std::stringstream list(args->models);
    for (std::string name; std::getline(list, name, ',');) {
      if (name == "upper") {
        o.lead_models.push_back(controller::LeadFriction::kUpper);
      } else if (name == "mean") {
        o.lead_models.push_back(controller::LeadFriction::kMean);
      } else if (name == "shared_road") {
        o.lead_models.push_back(controller::LeadFriction::kSharedRoad);
      } else {
        throw UsageError("--models: '" + name + "' is not a lead model (allowed: upper, mean, shared_road)");
      }
    }
    if (o.lead_models.empty()) throw UsageError("--models: no lead model given");
    if (dist::IsRoot()) results::RequireOutputDir(args->out, true);
    std::vector<std::filesystem::path> files;
    for (const std::string& suite : args->suites) {
      for (const auto& f : sim::SuiteFiles(suite)) files.push_back(f);
    }
    o.mc.runs = args->runs;
    o.mc.seed = args->seed;
    o.mc.jobs = args->jobs;
    o.solver = args->solver;
    bool interrupted = false;
    const std::vector<sim::AccStudyRow> rows = sim::RunAccStudy(files, o, args->out, &interrupted);
    if (interrupted) {
      if (dist::IsRoot())
        std::cerr << "fasp: interrupted; the batches finished so far are in " << args->out << "\n";
      return 130;
    }
    if (!dist::IsRoot()) return 0;
    if (rows.empty()) throw UsageError("no ACC road (scenario.mode = \"acc\") in the suite folders");
    render::DrawAccStudyFigure(AccStudyPoints(rows), "ACC lead models: hit rate against risk",
                               std::filesystem::path(args->out) / "acc_study.png");
    std::printf("%-32s %-12s %-10s %6s %9s %17s %8s %9s %9s  %s\n", "road", "lead", "risk", "runs",
                "hit rate", "95 % CI", "tol.", "gap [m]", "tgap [s]", "verdict");
    int holding = 0;
    for (const sim::AccStudyRow& r : rows) {
      holding += r.holds ? 1 : 0;
      std::printf("%-32s %-12s %-10s %6ld %8.2f%% %7.2f–%6.2f%% %7.2f%% %9.2f %9.3f  %s\n", r.road.c_str(),
                  r.lead_friction.c_str(), r.label.c_str(), r.runs, 100 * r.hit_rate, 100 * r.ci95_low,
                  100 * r.ci95_high, 100 * r.upper_tolerance, r.pre_braking_gap_m, r.cruise_time_gap_s,
                  !r.holds ? "ABOVE RISK" : (r.at_least_0_3_alpha ? "holds" : "holds, < 0.3 α"));
    }
    std::printf("%d of %zu rows keep hit rate <= risk + 3 sigma; table: %s/acc_study.csv\n", holding,
                rows.size(), args->out.c_str());
    return 0;
  };
}

}  // namespace fasp::app
