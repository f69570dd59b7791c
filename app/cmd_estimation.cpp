// `fasp estimation`: the closed-loop friction estimation study
// (docs/estimation.md). For every scenario (a file's [[sweep]] rows, or every file of a
// calibration suite) the same Monte Carlo runs with estimation off (the paper's planner)
// and on, paired on the same true road: hit rate, pre-braking speed or gap, time to the
// stop point, observations per run, and the posterior scored against each run's true road
// (sampled or measured: RMSE ahead, z spread, settling travel; sim::TruthScore);
// estimation.md and estimation.json in --out, and the posterior-band figure of one run of the
// first scenario (posterior_bands.png).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "render/estimation_figure.h"
#include "results/atomic_file.h"
#include "scene/builders.h"
#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/calibration.h"
#include "sim/studies/estimation_study.h"

namespace fasp::app {
namespace {

std::string Fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

nlohmann::ordered_json ArmJson(const sim::StudyArm& a) {
  auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  };
  return {{"runs", a.runs},
          {"hits", a.hits},
          {"hit_rate", a.hit_rate},
          {"hit_rate_se", a.hit_rate_se},
          {"friction_hits", a.friction_hits},
          {"pre_braking_speed_mps", num(a.pre_braking_speed_mps)},
          {"pre_braking_gap_m", num(a.pre_braking_gap_m)},
          {"stop_time_s", num(a.stop_time_s)},
          {"friction_bound", num(a.friction_bound)},
          {"observations_per_run", a.observations},
          {"abs_observations_per_run", a.abs_observations},
          {"slip_observations_per_run", a.slip_observations},
          {"abs_z_mean", num(a.abs_z_mean)},
          {"abs_z_rms", num(a.abs_z_rms)},
          {"slip_z_mean", num(a.slip_z_mean)},
          {"slip_z_rms", num(a.slip_z_rms)},
          {"fallback_steps", a.fallback_steps}};
}

nlohmann::ordered_json ScoreJson(const sim::TruthScore& t, const sim::TruthScoreOptions& o) {
  auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  };
  return {{"ahead_m", o.ahead_m},
          {"step_m", o.step_m},
          {"threshold", o.threshold},
          {"moments", t.moments},
          {"points", t.points},
          {"prior_rmse", num(t.prior_rmse)},
          {"posterior_rmse", num(t.posterior_rmse)},
          {"z_mean", num(t.z_mean)},
          {"z_std", num(t.z_std)},
          {"settled_runs", t.settled_runs},
          {"settle_distance_median_m", num(t.settle_distance_median_m)}};
}

}  // namespace

Action RegisterEstimation(CLI::App& app) {
  struct Args {
    std::vector<std::string> scenarios;
    std::string suite;
    int runs = 200;
    std::uint64_t seed = 1;
    int jobs = 0;
    std::string out;
    std::string braking_model;
    int figure_run = 0;
    sim::TruthScoreOptions score;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "estimation", "Closed-loop friction estimation study: the same runs with and without estimation");
  cmd->add_option("--scenario", args->scenarios, "Scenario file(s) (TOML; [[sweep]] rows each become a row)");
  cmd->add_option("--suite", args->suite, "A folder of scenario files (e.g. assets/calibration)");
  cmd->add_option("--runs", args->runs, "Runs per row and arm")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Base seed (run k: MixSeed(seed, k), as fasp mc)")
      ->capture_default_str();
  cmd->add_option("--jobs", args->jobs, "Worker threads (default: all cores)")->check(CLI::Range(0, 1024));
  cmd->add_option("--out", args->out, "Output directory (created if its parent exists)")->required();
  AddBrakingModelOption(cmd, &args->braking_model);
  cmd->add_option("--figure-run", args->figure_run, "Run index of the posterior-band figure (first row)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();

  cmd->add_option("--score-ahead", args->score.ahead_m,
                  "Truth score: the road ahead of the ego scored at each moment [m] (1 m spacing)")
      ->check(CLI::Range(1.0, 1e4))
      ->capture_default_str();
  cmd->add_option("--score-step", args->score.step_m,
                  "Truth score: a moment every this much of the ego's travel [m]")
      ->check(CLI::Range(0.01, 1e4))
      ->capture_default_str();
  cmd->add_option("--score-threshold", args->score.threshold,
                  "Truth score: the RMS error of the posterior mean ahead below which it counts as settled")
      ->check(CLI::Range(1e-6, 10.0))
      ->capture_default_str();

  return [args]() {
    std::vector<std::filesystem::path> files;
    for (const std::string& f : args->scenarios) files.emplace_back(f);
    if (!args->suite.empty()) {
      for (const auto& f : sim::SuiteFiles(args->suite)) files.push_back(f);
    }
    if (files.empty()) throw UsageError("fasp estimation: give --scenario FILE or --suite DIR");
    results::RequireOutputDir(args->out, true);
    std::vector<sim::Scenario> rows;
    bool warned = false;  // the estimation/braking caveat, once
    for (const auto& f : files) {
      sim::ScenarioSet set = sim::LoadScenarioFile(f, ScenarioReadOptions());
      for (sim::Scenario s : set.combinations) {
        if (!args->braking_model.empty())
          controller::ParseBrakingModel(args->braking_model, &s.controller.braking_model);
        sim::Scenario on = s;
        on.estimation.enabled = true;
        if (const std::string caveat = sim::EstimationBrakingCaveat(on); !caveat.empty() && !warned) {
          std::fprintf(stderr, "fasp: warning: %s: %s\n", f.string().c_str(), caveat.c_str());
          warned = true;
        }
        if (s.label.empty())
          s.label = s.name;
        else
          s.label = s.name + " · " + s.label;
        rows.push_back(std::move(s));
      }
    }
    std::ostringstream md;
    md << "| row | α | runs | hit off | hit on | on ≤ α + 3σ | pre-braking off | on | Δ (paired) | stop time "
          "off [s] | on | Δt (paired) | obs/run (ABS, slip) | z ABS mean/rms | z slip mean/rms | friction "
          "hits off/on | truth | RMSE ahead prior → posterior | z ahead mean/sd | settled (median travel) "
          "|\n";
    md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    nlohmann::ordered_json j = nlohmann::ordered_json::array();
    int holds = 0;
    for (const sim::Scenario& s : rows) {
      const sim::StudyRow r = sim::RunEstimationStudy(s, args->runs, args->seed, args->jobs, args->score);
      const sim::TruthScore& sc = r.score;
      const bool aeb = s.mode == sim::Mode::kAeb;
      const double mc = std::sqrt(r.risk * (1.0 - r.risk) / r.on.runs);
      const bool hold = r.on.hit_rate <= r.risk + 3.0 * mc;
      holds += hold ? 1 : 0;
      const double unit = aeb ? 3.6 : 1.0;
      const char* f = aeb ? "%.1f km/h" : "%.1f m";
      const double pb_off = aeb ? r.off.pre_braking_speed_mps : r.off.pre_braking_gap_m;
      const double pb_on = aeb ? r.on.pre_braking_speed_mps : r.on.pre_braking_gap_m;
      md << "| " << r.label << " | " << Fmt("%.3g", r.risk) << " | " << r.on.runs << " | "
         << Fmt("%.1f %%", 100 * r.off.hit_rate) << " | " << Fmt("%.1f %%", 100 * r.on.hit_rate) << " ± "
         << Fmt("%.1f", 100 * r.on.hit_rate_se) << " | " << (hold ? "yes" : "**no**") << " | "
         << Fmt(f, unit * pb_off) << " | " << Fmt(f, unit * pb_on) << " | "
         << Fmt("%+.2f", unit * r.paired_diff) << " ± " << Fmt("%.2f", unit * r.paired_diff_se) << " | "
         << Fmt("%.2f", r.off.stop_time_s) << " | " << Fmt("%.2f", r.on.stop_time_s) << " | "
         << Fmt("%+.3f", r.paired_time_diff) << " ± " << Fmt("%.3f", r.paired_time_diff_se) << " | "
         << Fmt("%.1f", r.on.observations) << " (" << Fmt("%.1f", r.on.abs_observations) << ", "
         << Fmt("%.1f", r.on.slip_observations) << ") | " << Fmt("%+.2f", r.on.abs_z_mean) << " / "
         << Fmt("%.2f", r.on.abs_z_rms) << " | " << Fmt("%+.2f", r.on.slip_z_mean) << " / "
         << Fmt("%.2f", r.on.slip_z_rms) << " | " << r.off.friction_hits << "/" << r.on.friction_hits << " | "
         << r.truth << " | " << Fmt("%.4f", sc.prior_rmse) << " → " << Fmt("%.4f", sc.posterior_rmse) << " | "
         << Fmt("%+.2f", sc.z_mean) << " / " << Fmt("%.2f", sc.z_std) << " | " << sc.settled_runs << "/"
         << r.on.runs << " (" << Fmt("%.0f m", sc.settle_distance_median_m) << ") |\n";
      j.push_back(
          {{"row", r.label},
           {"risk", r.risk},
           {"off", ArmJson(r.off)},
           {"on", ArmJson(r.on)},
           {"on_holds_risk_3sigma", hold},
           {"paired_pre_braking_diff",
            std::isfinite(r.paired_diff) ? nlohmann::ordered_json(r.paired_diff) : nullptr},
           {"paired_pre_braking_diff_se",
            std::isfinite(r.paired_diff_se) ? nlohmann::ordered_json(r.paired_diff_se) : nullptr},
           {"paired_stop_time_diff_s",
            std::isfinite(r.paired_time_diff) ? nlohmann::ordered_json(r.paired_time_diff) : nullptr},
           {"paired_stop_time_diff_se_s",
            std::isfinite(r.paired_time_diff_se) ? nlohmann::ordered_json(r.paired_time_diff_se) : nullptr},
           {"truth", r.truth},
           {"truth_score", ScoreJson(sc, args->score)}});
      std::printf(
          "%-60s α=%-6.3g hit off %5.1f%%  on %5.1f%% (±%.1f) %s  pre-braking %s -> %s  stop %.2f -> %.2f s  "
          "obs %.1f (ABS %.1f z %s/%s, slip %.1f z %s/%s)  truth %s: RMSE ahead %s -> %s, z %s/%s, settled "
          "%d/%d (%s)\n",
          r.label.c_str(), r.risk, 100 * r.off.hit_rate, 100 * r.on.hit_rate, 100 * r.on.hit_rate_se,
          hold ? "holds" : "ABOVE", Fmt(f, unit * pb_off).c_str(), Fmt(f, unit * pb_on).c_str(),
          r.off.stop_time_s, r.on.stop_time_s, r.on.observations, r.on.abs_observations,
          Fmt("%+.2f", r.on.abs_z_mean).c_str(), Fmt("%.2f", r.on.abs_z_rms).c_str(), r.on.slip_observations,
          Fmt("%+.2f", r.on.slip_z_mean).c_str(), Fmt("%.2f", r.on.slip_z_rms).c_str(), r.truth.c_str(),
          Fmt("%.4f", sc.prior_rmse).c_str(), Fmt("%.4f", sc.posterior_rmse).c_str(),
          Fmt("%+.2f", sc.z_mean).c_str(), Fmt("%.2f", sc.z_std).c_str(), sc.settled_runs, r.on.runs,
          Fmt("%.0f m", sc.settle_distance_median_m).c_str());
      std::fflush(stdout);
    }
    md << "\n"
       << holds << " of " << rows.size() << " rows keep the hit rate with estimation <= α + 3 σ_MC.\n";
    const std::filesystem::path out(args->out);
    results::WriteFileAtomic(out / "estimation.md", md.str());
    results::WriteFileAtomic(out / "estimation.json", j.dump(2) + "\n");

    // The figure: one run of the first row with estimation on.
    sim::Scenario s = rows.front();
    s.estimation.enabled = true;
    const gp::FrictionField field(s.friction);
    sim::ClosedLoop loop(s, field);
    const std::uint64_t seed = sim::MixSeed(args->seed, static_cast<std::uint64_t>(args->figure_run));
    const sim::RunLog log = loop.Run(seed, args->figure_run, sim::RunOptions{});
    const double from = s.initial_position_m - 5.0;
    const double to = s.mode == sim::Mode::kAeb ? s.aeb.stop_at_m + 40.0 : s.initial_position_m + 300.0;
    char title[256];
    std::snprintf(title, sizeof title, "%s, run %d: prior and posterior bounds (risk %.3g) as the run goes",
                  s.label.c_str(), args->figure_run, s.controller.risk);
    const scene::EstimationScene plot = scene::BuildEstimationScene(log, s, 4, from, to, title);
    render::DrawEstimationFigure(plot, out / "posterior_bands.png");
    std::printf("%d of %zu rows hold; %s/estimation.md, estimation.json, posterior_bands.png\n", holds,
                rows.size(), args->out.c_str());
    return 0;
  };
}

}  // namespace fasp::app
