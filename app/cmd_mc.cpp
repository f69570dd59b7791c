// `fasp mc`: a Monte Carlo batch of a scenario, or of every combination of its [[sweep]]
// (then DIR/<label>/ per combination and DIR/table.csv, DIR/table.json, DIR/table_timing.json).
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <thread>

#include "app/commands.h"
#include "dist/mpi_context.h"
#include "results/atomic_file.h"
#include "results/shard.h"
#include "results/sweep_table.h"
#include "sim/batch/monte_carlo.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/estimation_study.h"

namespace fasp::app {
namespace {

// Failed runs (an exception inside a run) do not stop the batch; say so on stderr.
// Returns false when every run of the summary failed.
bool ReportFailedRuns(const results::McSummary& sm, const std::string& where) {
  if (sm.runs_failed == 0) return true;
  std::fprintf(stderr, "fasp: warning: %s: %lld run(s) failed and are left out of the statistics",
               where.c_str(), static_cast<long long>(sm.runs_failed));
  if (!sm.failed_runs.empty()) {
    std::fprintf(stderr, " (first: run %d: %s)", sm.failed_runs[0].run_index,
                 sm.failed_runs[0].error.c_str());
  }
  std::fprintf(stderr, "; see failed_runs in summary.json and status in runs.csv\n");
  return sm.runs > 0;
}

// "i/n" with 0 <= i < n.
std::pair<int, int> ParseShard(const std::string& text) {
  const std::size_t slash = text.find('/');
  auto bad = [&]() { return UsageError("--shard " + text + ": expected i/n with 0 <= i < n (e.g. 0/4)"); };
  if (slash == std::string::npos) throw bad();
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 7 &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(a) || !digits(b)) throw bad();
  const int i = std::stoi(a), n = std::stoi(b);
  if (n < 1 || i >= n) throw bad();
  return {i, n};
}

// Fault injection for the MPI test (tests/mpi): with FASP_TEST_KILL_RANK=r and
// FASP_TEST_KILL_AT_RUN=k, rank r kills itself (SIGKILL, as a node that dies) when it is
// about to start a run with index >= k, once rank 0 has written a checkpoint (so that the
// test sees the checkpoint survive). Only under MPI with more than one rank.
void InjectFaultsForTests(const std::string& out, sim::McOptions* o) {
  const char* rank = std::getenv("FASP_TEST_KILL_RANK");
  const char* run = std::getenv("FASP_TEST_KILL_AT_RUN");
  if (!rank || !run || dist::Size() < 2 || std::atoi(rank) != dist::Rank()) return;
  const int k = std::atoi(run);
  const std::filesystem::path checkpoint = std::filesystem::path(out) / "runs.partial.csv";
  o->before_run = [k, checkpoint](int i) {
    if (i < k) return;
    for (int n = 0; n < 600 && !std::filesystem::exists(checkpoint); ++n) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ::raise(SIGKILL);
  };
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
    std::string shard;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("mc", "Monte Carlo batch (and sweeps): hit rate against the prescribed risk");
  cmd->add_option("--scenario", args->scenario, "Scenario file (TOML; [[sweep]] expands into a table)")
      ->required();
  cmd->add_option("--runs", args->runs, "Runs per scenario (default: monte_carlo.runs)")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--seed", args->seed, "Base seed (default: monte_carlo.seed)");
  cmd->add_option("--jobs", args->jobs, JobsHelp())->check(CLI::Range(0, 1024));
  cmd->add_option("--out", args->out, "Output directory (created if its parent exists)")->required();
  AddSolverOption(cmd, &args->solver, "MPC solver backend (default: controller.solver)");
  AddBrakingModelOption(cmd, &args->braking_model);
  cmd->add_flag("--resume", args->resume, "Continue an interrupted batch from its checkpoint");
  cmd->add_flag("--json", args->json, "Print the summary (or the table) as JSON");
  AddMpiFooter(cmd);
  cmd->add_option("--shard", args->shard,
                  "i/n: run only the i-th of n deterministic slices of every batch into --out (merge the n "
                  "folders with `fasp merge`)");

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
    if (dist::IsRoot()) {
      std::string caveat = sim::EstimationBrakingCaveat(set.base);
      for (const sim::Scenario& c : set.combinations) {
        if (caveat.empty()) caveat = sim::EstimationBrakingCaveat(c);
      }
      if (!caveat.empty())
        std::fprintf(stderr, "fasp: warning: %s: %s\n", args->scenario.c_str(), caveat.c_str());
    }
    // Only rank 0 writes (under MPI the other ranks may not even see its file system).
    if (dist::IsRoot()) results::RequireOutputDir(args->out, true);
    sim::McOptions o;
    o.resumable = true;
    o.runs = args->runs.value_or(set.base.monte_carlo.runs);
    o.seed = args->seed.value_or(set.base.monte_carlo.seed);
    o.jobs = args->jobs;
    o.resume = args->resume;
    if (!args->shard.empty()) {
      const auto [index, count] = ParseShard(args->shard);
      o.shard_index = index;
      o.shard_count = count;
    }
    InjectFaultsForTests(args->out, &o);
    const bool root = dist::IsRoot();
    if (set.axes.empty()) {
      sim::McResult r = sim::RunMonteCarlo(set.base, o, args->out);
      if (!root) return r.interrupted ? 130 : 0;
      if (o.shard_count > 1 && !r.interrupted) {
        sim::WriteShardManifest(set.base, o, args->out);
        std::printf("shard %d/%d: runs %d-%d of %d into %s (merge all %d with `fasp merge`)\n", o.shard_index,
                    o.shard_count, results::SliceOf(o.runs, o.shard_index, o.shard_count).begin,
                    results::SliceOf(o.runs, o.shard_index, o.shard_count).end - 1, o.runs, args->out.c_str(),
                    o.shard_count);
        return 0;
      }
      if (r.interrupted) {
        std::cerr << "fasp: interrupted; checkpoint in " << args->out
                  << "/runs.partial.csv (continue with --resume)\n";
        return 130;
      }
      if (!ReportFailedRuns(r.summary, set.base.name)) {
        std::cerr << "fasp: failure: every run failed; results in " << args->out << "\n";
        return 1;
      }
      if (args->json) {
        std::cout << results::ToJson(r.summary).dump(2) << '\n';
      } else {
        std::printf("%s\n%s; results in %s\n", r.summary.BriefReport().c_str(),
                    r.timing.BriefReport().c_str(), args->out.c_str());
      }
      return 0;
    }
    results::SweepTable table;
    std::string name = std::filesystem::path(args->scenario).stem().string();
    if (!sim::RunSweep(set, o, args->out, name, &table)) {
      if (root) std::cerr << "fasp: interrupted; rerun with --resume to continue\n";
      return 130;
    }
    if (!root) return 0;
    if (o.shard_count > 1) {
      std::printf("shard %d/%d of %zu batches into %s (merge all %d with `fasp merge`)\n", o.shard_index,
                  o.shard_count, table.rows.size(), args->out.c_str(), o.shard_count);
      return 0;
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
