// `fasp rare-event`: the hit probability of a scenario's controller on its road at
// probabilities far below 1/N, by cross-entropy importance sampling of the road's standard
// normal inputs (sim/studies/rare_event.h), or by plain Monte Carlo through the same machinery.
#include <cstdio>
#include <iostream>
#include <optional>

#include "app/commands.h"
#include "dist/mpi_context.h"
#include "results/atomic_file.h"
#include "results/rare_event_file.h"
#include "sim/batch/monte_carlo.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/rare_event.h"

namespace fasp::app {
namespace {

std::string Sci(double p) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3g", p);
  return buf;
}

std::string EstimateText(const results::ProbabilityEstimate& e) {
  std::string t = Sci(e.p) + " [" + Sci(e.lo) + ", " + Sci(e.hi) + "]";
  if (e.relative_error) t += " (relative error " + Sci(100.0 * *e.relative_error) + " %)";
  return t;
}

void PrintBrief(const results::RareEventSummary& s, const std::string& dir) {
  std::printf("%s at risk %s (%s): hit probability %s\n", s.batch.name.c_str(), Sci(s.batch.risk).c_str(),
              s.method.c_str(), EstimateText(s.hit).c_str());
  std::printf("  friction hits %s, controller hits %s; friction events %s\n",
              EstimateText(s.friction_hit).c_str(), EstimateText(s.controller_hit).c_str(),
              EstimateText(s.friction_event).c_str());
  std::printf("  %d runs (%zu levels, final %d), effective sample size %.1f%s; results in %s\n", s.runs,
              s.levels.size(), s.runs_final, s.hit.effective_sample_size,
              s.converged ? "" : "; the levels never reached a hit: not resolved", dir.c_str());
}

}  // namespace

Action RegisterRareEvent(CLI::App& app) {
  struct Args {
    std::string scenario, out, method = "ce-is", solver, braking_model;
    std::optional<int> runs;
    std::optional<std::uint64_t> seed;
    std::vector<double> risks;
    int jobs = 0;
    int level_runs = sim::RareEventOptions{}.level_runs;
    int windows = sim::RareEventOptions{}.windows;
    double defensive = sim::RareEventOptions{}.defensive;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "rare-event",
      "Hit probability far below 1/runs: cross-entropy importance sampling of the road's inputs");
  cmd->add_option("--scenario", args->scenario,
                  "Scenario file (TOML; a [[sweep]] estimates each combination into DIR/<label>/)")
      ->required();
  cmd->add_option("--out", args->out,
                  "Output directory: rare_event.json, runs.csv (created if its parent exists)")
      ->required();
  cmd->add_option("--runs", args->runs, "Runs of the final, estimating stage (default 4000; mc: every run)")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--seed", args->seed,
                  "Base seed (default: monte_carlo.seed); the final stage uses it as fasp mc does");
  cmd->add_option("--jobs", args->jobs, JobsHelp())->check(CLI::Range(0, 1024));
  cmd->add_option("--method", args->method,
                  "ce-is (cross-entropy importance sampling) or mc (plain Monte Carlo)")
      ->check(CLI::IsMember(sim::RareEventMethodNames()));
  cmd->add_option("--level-runs", args->level_runs, "Runs per cross-entropy level (default 1000)")
      ->check(CLI::Range(10, 10000000));
  cmd->add_option("--windows", args->windows,
                  "Windows of the braking stretch whose friction work the proposal shifts (1-16)")
      ->check(CLI::Range(1, 16));
  cmd->add_option("--defensive", args->defensive,
                  "Share of nominal draws in the final stage, in [0, 1) (default 0.05)")
      ->check(CLI::Range(0.0, 0.999));
  cmd->add_option(
         "--risk", args->risks,
         "Prescribed risk α (controller.risk); a list (1e-2,1e-3,...) estimates each into DIR/<risk>/ and "
         "writes DIR/table.csv|json (a [[sweep]] is then not expanded)")
      ->delimiter(',');
  AddSolverOption(cmd, &args->solver, "MPC solver backend (default: controller.solver)");
  AddBrakingModelOption(cmd, &args->braking_model);
  cmd->add_flag("--json", args->json, "Print rare_event.json");
  AddMpiFooter(cmd);

  return [args]() {
    sim::ScenarioSet set = sim::LoadScenarioFile(args->scenario, ScenarioReadOptions());
    // The estimates: each --risk on the base scenario, else each combination of a sweep.
    std::vector<std::pair<std::string, sim::Scenario>> jobs;
    for (double risk : args->risks) {
      if (!(risk >= sim::kMinRisk && risk < 1.0)) throw UsageError(RiskRangeMessage(risk));
      sim::Scenario sc = set.base;
      sc.controller.risk = risk;
      char label[32];
      std::snprintf(label, sizeof label, "risk %.0e", risk);
      jobs.emplace_back(label, sc);
    }
    if (jobs.empty()) {
      for (const sim::Scenario& c : set.combinations)
        jobs.emplace_back(c.label.empty() ? c.name : c.label, c);
    }
    for (auto& [label, sc] : jobs) {
      if (!args->solver.empty()) sc.solver = args->solver;
      if (!args->braking_model.empty())
        controller::ParseBrakingModel(args->braking_model, &sc.controller.braking_model);
    }
    if (dist::IsRoot()) results::RequireOutputDir(args->out, true);
    const std::filesystem::path out(args->out);
    std::vector<results::RareEventTableRow> table;
    for (auto& [label, sc] : jobs) {
      sim::RareEventOptions o;
      o.method = *sim::ParseRareEventMethod(args->method);
      if (o.method == sim::RareEventMethod::kMonteCarlo) o.runs = sc.monte_carlo.runs;
      o.runs = args->runs.value_or(o.runs);
      o.level_runs = args->level_runs;
      o.windows = args->windows;
      o.defensive = args->defensive;
      o.seed = args->seed.value_or(sc.monte_carlo.seed);
      sim::McOptions batch;
      batch.jobs = args->jobs;
      batch.progress_label = jobs.size() > 1 ? label : sc.name;
      sim::RareEventRun run;
      try {
        run = sim::RunRareEvent(sc, o, batch);
      } catch (const sim::RareEventInterrupted&) {
        if (dist::IsRoot())
          std::cerr << "fasp: interrupted; the finished estimates are in " << args->out << "\n";
        return 130;
      }
      if (!dist::IsRoot()) continue;
      const std::string slug = jobs.size() > 1 ? sim::Slug(label) : std::string();
      const std::filesystem::path dir = slug.empty() ? out : out / slug;
      results::WriteRareEventFolder(dir, run.summary, run.rows);
      if (args->json && jobs.size() == 1) std::cout << results::ToJson(run.summary).dump(2) << '\n';
      if (!args->json) PrintBrief(run.summary, dir.string());
      table.push_back({label, slug, std::move(run.summary)});
    }
    if (!dist::IsRoot()) return 0;
    if (jobs.size() > 1) {
      const std::string name = std::filesystem::path(args->scenario).stem().string();
      results::WriteRareEventTable(out, name, table);
      if (args->json) std::cout << results::RareEventTableJson(name, table).dump(2) << '\n';
    }
    for (const auto& row : table) {
      if (row.summary.runs_final == 0) return 1;
    }
    return 0;
  };
}

}  // namespace fasp::app
