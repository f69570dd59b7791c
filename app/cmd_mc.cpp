// `fasp mc`: a Monte Carlo batch of a scenario, or of every combination of its [[sweep]]
// (then DIR/<label>/ per combination and DIR/table.csv, DIR/table.json, DIR/table_timing.json).
#include <cstdio>
#include <iostream>
#include <optional>
#include <thread>

#include "app/commands.h"
#include "results/atomic_file.h"
#include "results/sweep_table.h"
#include "sim/monte_carlo.h"
#include "sim/scenario.h"

namespace fasp::app {
namespace {

// Failed runs (an exception inside a run) do not stop the batch; say so on stderr.
// Returns false when every run of the summary failed.
bool ReportFailedRuns(const results::McSummary& sm, const std::string& where) {
  if (sm.runs_failed == 0) return true;
  std::fprintf(stderr, "fasp: warning: %s: %lld run(s) failed and are left out of the statistics", where.c_str(),
               static_cast<long long>(sm.runs_failed));
  if (!sm.failed_runs.empty()) {
    std::fprintf(stderr, " (first: run %d: %s)", sm.failed_runs[0].run_index, sm.failed_runs[0].error.c_str());
  }
  std::fprintf(stderr, "; see failed_runs in summary.json and status in runs.csv\n");
  return sm.runs > 0;
}

}  // namespace

Action RegisterMc(CLI::App& app) {
  struct Args {
    std::string scenario;
    std::optional<int> runs;
    std::optional<std::uint64_t> seed;
    int jobs = 0;
    std::string out;
    std::string solver;
    std::string braking_model;
    bool resume = false;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("mc", "Monte Carlo batch (and sweeps): hit rate against the prescribed risk");
  cmd->add_option("--scenario", args->scenario, "Scenario file (TOML; [[sweep]] expands into a table)")->required();
  cmd->add_option("--runs", args->runs, "Runs per scenario (default: monte_carlo.runs)")->check(CLI::Range(1, 100000000));
  cmd->add_option("--seed", args->seed, "Base seed (default: monte_carlo.seed)");
  cmd->add_option("--jobs", args->jobs, "Worker threads (default: all cores)")->check(CLI::Range(0, 1024));
  cmd->add_option("--out", args->out, "Output directory (created if its parent exists)")->required();
  cmd->add_option("--solver", args->solver, "MPC solver backend (default: controller.solver)")
      ->check(CLI::IsMember({"ipopt", "fast"}));
  cmd->add_option("--braking-model", args->braking_model,
                  "Override controller.braking_model (paper, abs, pointwise_tail, pointwise_tail_abs, whole_stop)")
      ->check(CLI::IsMember({"paper", "abs", "pointwise_tail", "pointwise_tail_abs", "whole_stop"}));
  cmd->add_flag("--resume", args->resume, "Continue an interrupted batch from its checkpoint");
  cmd->add_flag("--json", args->json, "Print the summary (or the table) as JSON");

  return [args]() {
    sim::ScenarioSet set = sim::LoadScenarioFile(args->scenario, ScenarioReadOptions());
    if (!args->solver.empty()) {
      set.base.solver = args->solver;
      for (sim::Scenario& c : set.combinations) c.solver = args->solver;
    }
    if (!args->braking_model.empty()) {
      controller::BrakingModel model{};
      controller::ParseBrakingModel(args->braking_model, &model);
      set.base.controller.braking_model = model;
      for (sim::Scenario& c : set.combinations) c.controller.braking_model = model;
    }
    results::RequireOutputDir(args->out, true);
    sim::McOptions o;
    o.runs = args->runs.value_or(set.base.monte_carlo.runs);
    o.seed = args->seed.value_or(set.base.monte_carlo.seed);
    o.jobs = args->jobs;
    o.resume = args->resume;
    if (set.axes.empty()) {
      sim::McResult r = sim::RunMonteCarlo(set.base, o, args->out);
      if (r.interrupted) {
        std::cerr << "fasp: interrupted; checkpoint in " << args->out << "/runs.partial.csv (continue with --resume)\n";
        return 130;
      }
      if (!ReportFailedRuns(r.summary, set.base.name)) {
        std::cerr << "fasp: failure: every run failed; results in " << args->out << "\n";
        return 1;
      }
      if (args->json) {
        std::cout << results::ToJson(r.summary).dump(2) << '\n';
      } else {
        std::printf("%s\n%s; results in %s\n", r.summary.BriefReport().c_str(), r.timing.BriefReport().c_str(),
                    args->out.c_str());
      }
      return 0;
    }
    results::SweepTable table;
    std::string name = std::filesystem::path(args->scenario).stem().string();
    if (!sim::RunSweep(set, o, args->out, name, &table)) {
      std::cerr << "fasp: interrupted; rerun with --resume to continue\n";
      return 130;
    }
    bool any_completed = false;
    for (const results::SweepRow& row : table.rows) {
      any_completed = ReportFailedRuns(row.summary, row.label) || any_completed;
    }
    if (!any_completed) {
      std::cerr << "fasp: failure: every run of every row failed; results in " << args->out << "\n";
      return 1;
    }
    if (args->json) {
      std::cout << results::ToJson(table).dump(2) << '\n';
      return 0;
    }
    std::fputs(table.BriefReport().c_str(), stdout);
    std::printf("table: %s/table.csv\n", args->out.c_str());
    return 0;
  };
}

}  // namespace fasp::app
