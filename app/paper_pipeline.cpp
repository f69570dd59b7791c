// `fasp paper` / `fasp figures` wiring (see paper_pipeline.h).
#include "app/paper_pipeline.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "app/acc_study_points.h"
#include "app/build_info.h"
#include "app/paper_rare_event.h"
#include "app/paper_sensitivity.h"
#include "dist/mpi_context.h"
#include "gp/friction_field.h"
#include "render/acc_study_figure.h"
#include "render/calibration_suite_figure.h"
#include "render/estimation_figure.h"
#include "render/paper_figures.h"
#include "render/video_frames.h"
#include "render/video_mp4.h"
#include "reports/report.h"
#include "results/atomic_file.h"
#include "results/json_file.h"
#include "results/mc_summary.h"
#include "results/run_record.h"
#include "scene/builders.h"
#include "sim/batch/monte_carlo.h"
#include "sim/run/closed_loop.h"
#include "sim/run/run_log_io.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/acc_study.h"
#include "sim/studies/calibration.h"
#include "sim/studies/friction_survey.h"

namespace fasp::app {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

sim::ScenarioSet LoadTableScenarios(const PaperOptions& o, const std::string& file) {
  sim::ScenarioSet set = sim::LoadScenarioFile(o.assets_dir / "scenarios" / file);
  if (!o.solver.empty()) {
    set.base.solver = o.solver;
    for (auto& c : set.combinations) c.solver = o.solver;
  }
  return set;
}

/// A row of a table: its scenario (from the sweep file as run) and runs.
struct RowRef {
  sim::Scenario scenario;
  std::string table, label;
  std::vector<results::RunRecord> runs;
};

RowRef FindRow(const PaperOptions& o, const std::string& table, const std::string& file,
               const std::string& label) {
  sim::ScenarioSet set = LoadTableScenarios(o, file);
  for (const auto& c : set.combinations) {
    if (c.label == label) {
      RowRef r{c, table, label, results::ReadRunsCsv(o.out_dir / table / sim::Slug(label) / "runs.csv")};
      return r;
    }
  }
  throw std::runtime_error(file + ": no sweep row labelled \"" + label + "\"");
}

/// The first run with hit == want (or the first run when there is none).
int PickRun(const RowRef& row, bool want_hit) {
  for (const auto& r : row.runs) {
    if (r.status == results::RunStatus::kOk && r.metrics.hit == want_hit) return r.run_index;
  }
  return row.runs.empty() ? 0 : row.runs.front().run_index;
}

bool HasRunWith(const RowRef& row, bool want_hit) {
  for (const auto& r : row.runs) {
    if (r.status == results::RunStatus::kOk && r.metrics.hit == want_hit) return true;
  }
  return false;
}

sim::RunLog Replay(const PaperOptions& o, const sim::Scenario& s, int run_index) {
  gp::FrictionField field(s.friction);
  sim::ClosedLoop loop(s, field);
  return loop.Run(sim::MixSeed(o.seed, static_cast<std::uint64_t>(run_index)), run_index, {});
}

Json Source(const RowRef& row, std::uint64_t seed, int run_index) {
  Json j;
  j["table"] = row.table;
  j["row"] = row.label;
  j["seed"] = seed;
  j["run_index"] = run_index;
  return j;
}

std::string Kph(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f km/h", v * 3.6);
  return buf;
}

std::string NowUtc() {
  std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

}  // namespace

bool RunTable(const PaperOptions& o, const std::string& table, const std::string& scenario_file) {
  sim::ScenarioSet set = LoadTableScenarios(o, scenario_file);
  if (dist::IsRoot()) fs::create_directories(o.out_dir / table);
  sim::McOptions mc;
  mc.runs = o.runs;
  mc.seed = o.seed;
  mc.jobs = o.jobs;
  mc.reuse = o.reuse;
  mc.reuse_whole_batch = o.reuse_whole_batches;
  return sim::RunSweep(set, mc, o.out_dir / table, table);
}

void MakeFigures(const PaperOptions& o) {
  const fs::path dir = o.out_dir / "figures";
  fs::create_directories(dir);
  Json list = Json::array();
  auto add = [&](const std::string& file, const std::string& title, const std::string& caption, Json source) {
    Json f;
    f["file"] = file;
    f["title"] = title;
    f["caption"] = caption;
    f["source"] = std::move(source);
    list.push_back(f);
  };

  // Fig. 2 — synthetic ABS braking survey (the paper's test-track data are not public).
  {
    sim::SurveyOptions so;
    sim::SurveyResult survey = sim::RunFrictionSurvey(so);
    render::DrawGpRegressionFigure(scene::BuildGpRegressionScene(survey), dir / "fig2_gp_regression.png");
    Json src;
    src["generator"] = "sim::RunFrictionSurvey";
    src["seed"] = so.seed;
    add("fig2_gp_regression.png", "Fig. 2 — GP regression on ABS braking friction data",
        "Matérn-3/2 GP regression with a double-sigmoid prior mean (prior bounds ±0.1) on friction "
        "estimated from ABS braking, averaged over 5 m bins. The paper's Hällered test-track data are not "
        "public: these data come from our own vehicle plant braking with ABS from 100 km/h over a known "
        "friction profile (0.9 → 0.5 → 0.9), with accelerometer noise.",
        src);
  }

  // Fig. 3 — a failed AEB run at 10 % risk.
  {
    RowRef row = FindRow(o, "table1", "table1_aeb_risk.toml", "risk 10 %");
    const bool have_hit = HasRunWith(row, true);
    const int k = PickRun(row, true);
    sim::RunLog log = Replay(o, row.scenario, k);
    render::DrawAebRunFigure(scene::BuildAebRunScene(log, row.scenario), dir / "fig3_aeb_run.png");
    add("fig3_aeb_run.png", "Fig. 3 — AEB run at 10 % risk",
        std::string(have_hit ? "A failed (hit) AEB run" : "An AEB run (no hit occurred in this batch)") +
            " at risk 10 %: (a) velocity with the safe speed envelope, the terminal target and the MPC "
            "predictions every 10 m; (b) friction (true, bound used, envelopes); (c) acceleration command "
            "and "
            "actual. True friction of this run " +
            std::to_string(log.metrics.true_mu_mean).substr(0, 5) + ", pre-braking speed " +
            Kph(log.metrics.pre_braking_speed_mps) + ".",
        Source(row, o.seed, k));
  }

  // Fig. 4 — an ACC run (a successful stop) of the first Table II row.
  {
    RowRef row = FindRow(o, "table2", "table2_acc_factors.toml", "camera 100 % · not occluded · lead upper");
    const int k = PickRun(row, false);
    sim::RunLog log = Replay(o, row.scenario, k);
    render::DrawAccRunFigure(scene::BuildAccRunScene(log, row.scenario), dir / "fig4_acc_run.png");
    add("fig4_acc_run.png", "Fig. 4 — ACC run across the snow → ice transition",
        "ACC behind a braking lead (camera 100 %, not occluded, m_lead = upper bound): (a) true friction, GP "
        "posterior envelopes and camera confidence at five positions; (b) ego (blue) and lead (red) at the "
        "same "
        "positions, force and velocity arrows.",
        Source(row, o.seed, k));
  }

  // Calibration and distributions from Table I.
  {
    sim::ScenarioSet set = LoadTableScenarios(o, "table1_aeb_risk.toml");
    std::vector<render::CalibrationPoint> pts;
    for (const auto& c : set.combinations) {
      const results::McSummary s =
          results::ReadMcSummary(o.out_dir / "table1" / sim::Slug(c.label) / "summary.json");
      render::CalibrationPoint p;
      p.risk = s.risk;
      p.hits = s.hits;
      p.runs = s.runs;
      p.ci95_low = s.hit_rate_ci95.lo;
      p.ci95_high = s.hit_rate_ci95.hi;
      pts.push_back(p);
    }
    render::DrawCalibrationFigure(pts, "Table I — AEB damp asphalt, spatially uniform friction",
                                  dir / "mc_calibration.png");
    Json src;
    src["table"] = "table1";
    src["seed"] = o.seed;
    src["runs_per_row"] = o.runs;
    add("mc_calibration.png", "Hit rate against prescribed risk (Table I)",
        "Empirical hit rate of the CC-MPC against the prescribed risk α_T, with Wilson 95 % intervals, and "
        "the "
        "identity line. Points below the line are conservative.",
        src);

    RowRef row = FindRow(o, "table1", "table1_aeb_risk.toml", "risk 10 %");
    std::vector<double> pre, impact;
    for (const auto& r : row.runs) {
      if (r.status != results::RunStatus::kOk) continue;
      if (std::isfinite(r.metrics.pre_braking_speed_mps))
        pre.push_back(r.metrics.pre_braking_speed_mps * 3.6);
      if (r.metrics.hit && std::isfinite(r.metrics.impact_speed_mps))
        impact.push_back(r.metrics.impact_speed_mps * 3.6);
    }
    render::DrawDistributionsFigure(pre, impact, "Table I, risk 10 %", dir / "mc_distributions.png");
    Json src2;
    src2["table"] = "table1";
    src2["row"] = "risk 10 %";
    src2["seed"] = o.seed;
    add("mc_distributions.png", "Pre-braking and impact speed distributions (risk 10 %)",
        "Histograms over the batch at risk 10 %: pre-braking speed at 50 m (all runs) and impact speed at 80 "
        "m "
        "(hits only).",
        src2);
  }
  // The ACC lead-model figure (docs/acc_shared_road.md) from the acc_shared_road stage.
  if (fs::exists(o.out_dir / "acc_shared_road" / "acc_study.json")) {
    const std::vector<sim::AccStudyRow> rows =
        sim::AccStudyRowsFromJson(results::ReadJsonFile(o.out_dir / "acc_shared_road" / "acc_study.json"));
    if (!rows.empty()) {
      long upper_runs = 0, shared_runs = 0;
      for (const auto& r : rows) (r.lead_friction == "upper" ? upper_runs : shared_runs) = r.runs;
      render::DrawAccStudyFigure(AccStudyPoints(rows), "ACC lead models on the suite's ACC roads",
                                 dir / "acc_shared_road.png");
      Json src;
      src["stage"] = "acc_shared_road";
      src["seed"] = o.seed;
      src["runs_per_row_upper"] = upper_runs;
      src["runs_per_row_shared_road"] = shared_runs;
      add("acc_shared_road.png", "ACC lead models: upper bound (38) against the shared-road constraint",
          "The ACC roads of the calibration suite at each prescribed risk, m_lead = upper bound (squares, "
          "dashed; " +
              std::to_string(upper_runs) +
              " runs per point, the calibration batches) against the shared-road "
              "chance constraint over the gap (circles, solid; " +
              std::to_string(shared_runs) +
              " runs per point, a smoke check): (a) hit rate with Wilson 95 % intervals, identity, tolerance "
              "α + 3σ and 0.3 α; (b) mean gap and (c) mean time gap gap / V_ego when the lead starts "
              "braking. "
              "Full size: `fasp acc-study --runs 1000` (docs/acc_shared_road.md).",
          src);
    }
  }
  // Closed-loop friction estimation (docs/estimation.md): prior and posterior
  // bands along the road with the observations at four moments of one run, computed here.
  // Two roads: Table I entered at 40 km/h (slip slope of the acceleration informs the
  // uniform road before braking) and the calibration road with the ice patch at 70–76 m
  // (ABS observations across the hard steps while braking).
  {
    struct Case {
      fs::path file;
      std::string label, png, title, caption;
    };
    const std::vector<Case> cases = {
        {o.assets_dir / "estimation" / "table1_from_40kph.toml", "risk 10 %", "estimation_table1_40kph.png",
         "Closed-loop estimation — Table I entered at 40 km/h (risk 10 %)",
         "Run 0 with estimation on: the prior bounds (37)-(38) at risk 10 % (grey), the posterior bounds "
         "(blue) "
         "and mean, the true friction and the ego position at four moments; the slip-slope observations of "
         "the "
         "acceleration (±2 noise_std) inform the whole spatially uniform road before braking starts at 50 "
         "m."},
        {o.assets_dir / "calibration" / "aeb_07_matern15_ice_patch_before_stop.toml", "risk 10 %",
         "estimation_ice_patch.png", "Closed-loop estimation — ice patch at 70–76 m (risk 10 %)",
         "Run 0 of the calibration road with an ice patch before the stop point, estimation on: ABS "
         "observations "
         "(±2 noise_std; bins that straddle a step state the envelope step as noise) narrow the posterior "
         "around "
         "the car as it brakes; ahead of the observations the posterior returns to the prior (ℓ = 15 m)."},
    };
    for (const Case& c : cases) {
      sim::ScenarioSet set = sim::LoadScenarioFile(c.file);
      std::optional<sim::Scenario> row;
      for (const auto& s : set.combinations) {
        if (s.label.size() >= c.label.size() &&
            s.label.compare(s.label.size() - c.label.size(), c.label.size(), c.label) == 0)
          row = s;
      }
      if (!row) throw std::runtime_error(c.file.string() + ": no sweep row labelled \"" + c.label + "\"");
      if (!o.solver.empty()) row->solver = o.solver;
      row->estimation.enabled = true;
      const sim::RunLog log = Replay(o, *row, 0);
      const double from = row->initial_position_m - 5.0, to = row->aeb.stop_at_m + 40.0;
      render::DrawEstimationFigure(scene::BuildEstimationScene(log, *row, 4, from, to, c.title), dir / c.png);
      Json src;
      src["scenario"] = c.file.filename().string();
      src["row"] = c.label;
      src["seed"] = o.seed;
      src["run_index"] = 0;
      src["estimation"] = true;
      add(c.png, c.title, c.caption, src);
    }
  }
  results::WriteFileAtomic(dir / "figures.json", list.dump(2) + "\n");
}

void MakeFrames(const PaperOptions& o) {
  struct Pick {
    std::string name, table, file, label;
    bool hit;
  };
  std::vector<Pick> picks = {
      {"aeb_hit", "table1", "table1_aeb_risk.toml", "risk 10 %", true},
      {"aeb_safe", "table1", "table1_aeb_risk.toml", "risk 10 %", false},
      {"acc_hit", "table2", "table2_acc_factors.toml", "camera 100 % · not occluded · lead upper", true},
      {"acc_safe", "table2", "table2_acc_factors.toml", "camera 100 % · not occluded · lead upper", false},
  };
  for (Pick& p : picks) {
    RowRef row = FindRow(o, p.table, p.file, p.label);
    if (!HasRunWith(row, p.hit) && p.hit && p.table == "table2") {
      // No hit with the upper bound in this batch: take one from the optimistic lead assumption.
      p.label = "camera 100 % · not occluded · lead mean";
      row = FindRow(o, p.table, p.file, p.label);
    }
    if (!HasRunWith(row, p.hit)) continue;
    const int k = PickRun(row, p.hit);
    sim::RunLog log = Replay(o, row.scenario, k);
    const fs::path dir = o.out_dir / "frames" / p.name;
    fs::create_directories(dir);
    render::FrameOptions fo;
    fo.fps = o.fps;
    fo.jobs = o.jobs;
    // The H.264 video of the sequence, streamed while the frames render;
    // without ffmpeg the frames remain.
    std::string video;
    if (render::FfmpegAvailable()) {
      video = "video.mp4";
      fo.video = dir / video;
    } else {
      std::fprintf(stderr,
                   "fasp paper: ffmpeg is not installed: no video for frames/%s (apt-get install ffmpeg)\n",
                   p.name.c_str());
    }
    int count = render::WriteRunFrames(scene::RunFrameSource(log, row.scenario), dir, fo);
    Json j;
    j["title"] = std::string(p.table == "table1" ? "AEB" : "ACC") + (p.hit ? " — a hit" : " — a safe run") +
                 " (" + p.label + ")";
    j["caption"] = std::string("Run ") + std::to_string(k) + " of " + p.table + " row \"" + p.label +
                   "\": " + (log.metrics.hit ? "hit" : "no hit") + ", true friction mean " +
                   std::to_string(log.metrics.true_mu_mean).substr(0, 5) + ".";
    j["fps"] = fo.fps;
    j["count"] = count;
    j["width"] = fo.width_px;
    j["height"] = fo.height_px;
    if (!video.empty()) j["video"] = video;
    j["source"] = Source(row, o.seed, k);
    results::WriteFileAtomic(dir / "frames.json", j.dump(2) + "\n");
  }
}

int RunPaper(const PaperOptions& options) {
  sim::RunCache reused_batches;
  PaperOptions o = options;
  if (dist::Size() == 1) o.reuse = &reused_batches;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  if (dist::IsRoot()) results::RequireOutputDir(o.out_dir, true);
  Json stages = Json::array();
  // runs_per_row: of the stage's Monte Carlo batches (recorded in provenance.json; a batch
  // taken whole from an earlier stage may have the job's count), 0 = not a Monte Carlo stage.
  auto stage = [&](const std::string& name, auto&& fn, int runs_per_row = 0) {
    const auto s0 = Clock::now();
    if (dist::IsRoot()) std::fprintf(stderr, "fasp paper: %s ...\n", name.c_str());
    bool ok = fn();
    double wall = std::chrono::duration<double>(Clock::now() - s0).count();
    Json st;
    st["name"] = name;
    st["wall_time_s"] = wall;
    if (runs_per_row > 0) st["runs_per_row"] = runs_per_row;
    stages.push_back(st);
    if (dist::IsRoot()) std::fprintf(stderr, "fasp paper: %s done in %.1f s\n", name.c_str(), wall);
    return ok;
  };
  if (!stage(
          "table1", [&] { return RunTable(o, "table1", "table1_aeb_risk.toml"); }, o.runs))
    return 130;
  if (!stage(
          "table2", [&] { return RunTable(o, "table2", "table2_acc_factors.toml"); }, o.runs))
    return 130;
  if (!stage(
          "table4", [&] { return RunTable(o, "table4", "table4_acc_baseline.toml"); }, o.runs))
    return 130;
  // The readings of the RSS baseline (41)-(44) as labelled rows (fewer runs per
  // row: sensitivity rows), and the sensitivity to the parameters the paper does not give
  // (few runs per point).
  PaperOptions readings = o;
  readings.runs = std::max(1, std::min(o.readings_runs, o.runs));
  readings.reuse_whole_batches = true;  // Table IV's own reading: Table IV's batch, whole
  if (!stage(
          "table4_rss_readings",
          [&] { return RunTable(readings, "table4_rss_readings", "table4_rss_readings.toml"); },
          readings.runs))
    return 130;
  if (!stage(
          "sensitivity", [&] { return RunSensitivity(o); }, SensitivityRunsPerPoint(o.runs)))
    return 130;
  // The calibration suite (hit rate against risk on many roads), timed apart.
  const int calibration_runs = std::min(o.calibration_runs, o.runs);
  if (calibration_runs > 0) {
    auto suite = [&](const char* folder, std::optional<controller::BrakingModel> model) {
      sim::CalibrationOptions co;
      co.mc.runs = calibration_runs;
      co.mc.seed = o.seed;
      co.mc.jobs = o.jobs;
      // Kept for the ACC lead-model figure, whose upper side these batches are.
      co.mc.reuse = o.reuse;
      co.solver = o.solver;
      co.braking_model = model;
      const sim::CalibrationResult r =
          // The suite without its regression roads (long roads; `fasp calibrate` runs them).
          sim::RunCalibration(sim::SuiteFiles(o.assets_dir / "calibration", false), co, o.out_dir / folder);
      if (r.interrupted) return false;
      if (!dist::IsRoot()) return true;
      render::DrawCalibrationSuiteFigure(scene::BuildCalibrationSuitePoints(r.rows),
                                         "Calibration across roads", o.out_dir / folder / "calibration.png");
      return true;
    };
    if (!stage(
            "calibration", [&] { return suite("calibration", std::nullopt); }, calibration_runs))
      return 130;
    if (o.calibration_paper &&
        !stage(
            "calibration_paper", [&] { return suite("calibration_paper", controller::BrakingModel::kPaper); },
            calibration_runs))
      return 130;
  }
  // ACC under the shared-road lead model (docs/acc_shared_road.md): Table II's factors, and
  // the suite's ACC roads under both lead models (the upper batches are the calibration
  // stage's, taken whole).
  const int shared_road_runs = std::min(o.shared_road_runs, o.runs);
  const int shared_road_figure_runs = std::min(o.shared_road_figure_runs, o.runs);
  if (shared_road_runs > 0) {
    PaperOptions shared = o;
    shared.runs = shared_road_runs;
    if (!stage(
            "table2_shared_road",
            [&] { return RunTable(shared, "table2_shared_road", "table2_acc_shared_road.toml"); },
            shared_road_runs))
      return 130;
  }
  if (shared_road_runs > 0 && shared_road_figure_runs > 0) {
    if (!stage(
            "acc_shared_road",
            [&] {
              sim::AccStudyOptions so;
              so.mc.runs = shared_road_figure_runs;
              so.mc.seed = o.seed;
              so.mc.jobs = o.jobs;
              so.mc.reuse = o.reuse;
              so.mc.reuse_whole_batch = true;
              so.solver = o.solver;
              if (dist::IsRoot()) fs::create_directories(o.out_dir / "acc_shared_road");
              bool interrupted = false;
              sim::RunAccStudy(sim::SuiteFiles(o.assets_dir / "calibration", false), so,
                               o.out_dir / "acc_shared_road", &interrupted);
              return !interrupted;
            },
            shared_road_figure_runs))
      return 130;
  }
  if (o.rare_event_runs > 0 && !stage(
                                   "rare_event", [&] { return RunLowRisk(o); }, o.rare_event_runs))
    return 130;
  // Under MPI the other ranks' part ends with the last Monte Carlo stage: figures, frames
  // and the report are rank 0's (they replay single runs).
  if (!dist::IsRoot()) return 0;
  stage("figures", [&] {
    MakeFigures(o);
    return true;
  });
  if (o.frames) {
    stage("frames", [&] {
      MakeFrames(o);
      return true;
    });
  }
  auto write_provenance = [&]() {
    Json p;
    p["fasp_version"] = BuildVersion();
    p["git_commit"] = BuildGitCommit();
    p["date_utc"] = NowUtc();
    char host[256] = {0};
    ::gethostname(host, sizeof host - 1);
    p["machine"] = {{"cores", std::max(1u, std::thread::hardware_concurrency())}, {"hostname", host}};
    if (dist::Size() > 1) p["mpi_ranks"] = dist::Size();
    p["seed"] = o.seed;
    p["runs_per_row"] = o.runs;
    p["solver"] = o.solver.empty() ? "scenario default" : o.solver;
    p["command"] = o.command_line;
    p["stages"] = stages;
    // Batches taken from an identical earlier batch of this job instead of being run again.
    if (o.reuse != nullptr) p["batches_reused"] = o.reuse->hits();
    p["wall_time_s"] = std::chrono::duration<double>(Clock::now() - t0).count();
    results::WriteFileAtomic(o.out_dir / "provenance.json", p.dump(2) + "\n");
  };
  write_provenance();
  stage("report", [&] {
    reports::ReportOptions ro;
    ro.title = "fasp — reproduction of Karyotakis et al.";
    ro.paper_tables_file = o.assets_dir / "paper" / "tables.json";
    ro.baseline_dir = o.baseline_dir;
    reports::BuildReport(o.out_dir, o.out_dir, ro);
    return true;
  });
  write_provenance();  // with the report stage's time
  // Rebuild so the report shows the final provenance (cheap), with the verdicts in the forms
  // CI systems read (from the same files: no run of its own).
  reports::ReportOptions ro;
  ro.title = "fasp — reproduction of Karyotakis et al.";
  ro.paper_tables_file = o.assets_dir / "paper" / "tables.json";
  ro.baseline_dir = o.baseline_dir;
  ro.markdown_file = o.out_dir / "summary.md";
  ro.junit_file = o.out_dir / "verdicts.xml";
  reports::BuildReport(o.out_dir, o.out_dir, ro);
  std::cout << (fs::absolute(o.out_dir) / "index.html").string() << '\n';
  return 0;
}

}  // namespace fasp::app
