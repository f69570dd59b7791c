// `fasp paper` and `fasp figures`: the paper reproduction and the figure set (`fasp report`
// is app/cmd_report.cpp).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <thread>

#include "app/assets_dir.h"
#include "app/commands.h"
#include "app/paper_pipeline.h"
#include "dist/mpi_context.h"
#include "reports/report.h"
#include "results/atomic_file.h"

namespace fasp::app {
namespace {

void AddCommon(CLI::App* cmd, PaperOptions* o, std::string* assets) {
  cmd->add_option("--seed", o->seed, "Base seed (default 1)");
  cmd->add_option("--jobs", o->jobs, "Worker threads (default: all cores)")->check(CLI::Range(0, 1024));
  AddSolverOption(cmd, &o->solver, "MPC solver backend (default: each scenario's controller.solver)");
  cmd->add_option("--assets", *assets,
                  "Assets folder with scenarios/ and paper/ (default: FASP_ASSETS_DIR, else "
                  "share/fasp/assets beside the executable)");
}

}  // namespace

Action RegisterPaper(CLI::App& app) {
  auto o = std::make_shared<PaperOptions>();
  auto out = std::make_shared<std::string>("out/paper");
  auto assets = std::make_shared<std::string>(DefaultAssetsDir());
  auto no_frames = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "paper",
      "Reproduce the paper: Tables I, II, IV (Monte Carlo), figures, video frames and the HTML report");
  cmd->add_option("--runs", o->runs, "Runs per table row (default 1000, as in the paper)")
      ->check(CLI::Range(1, 10000000));
  cmd->add_option("--out", *out, "Output directory (default out/paper)");
  cmd->add_option("--fps", o->fps, "Frames per second of simulated time for the video frames (default 25)")
      ->check(CLI::Range(1.0, 240.0));
  cmd->add_flag("--no-frames", *no_frames, "Skip the video-frame sequences");
  cmd->add_option(
         "--calibration-runs", o->calibration_runs,
         "Runs per road and risk of the calibration suite (default 30, capped at --runs; 0 skips it)")
      ->check(CLI::Range(0, 10000000));
  cmd->add_option("--readings-runs", o->readings_runs,
                  "Runs per row of the RSS-baseline readings table (default 200, capped at --runs)")
      ->check(CLI::Range(1, 10000000));
  cmd->add_option(
         "--rare-event-runs", o->rare_event_runs,
         "Final runs of each low-risk estimate (α = 1e-3 and 1e-6 on a Matérn AEB road; default 150, "
         "capped at max(100, --runs); 0 skips them)")
      ->check(CLI::Range(0, 10000000));
  cmd->add_option(
         "--shared-road-runs", o->shared_road_runs,
         "Runs per row of Table II under the shared-road lead model (default 50, capped at --runs; 0 skips "
         "it and its figure)")
      ->check(CLI::Range(0, 10000000));
  cmd->add_option(
         "--shared-road-figure-runs", o->shared_road_figure_runs,
         "Runs per point of the shared-road side of the ACC lead-model figure (default 25, capped at --runs; "
         "0 skips the figure)")
      ->check(CLI::Range(0, 10000000));
  cmd->add_flag("--calibration-paper", o->calibration_paper,
                "Also run the calibration suite under the paper's literal braking scheme, beside ours");
  cmd->add_option("--baseline", o->baseline_dir,
                  "A previous `fasp paper` output: the report flags rows that changed beyond MC error");
  AddCommon(cmd, o.get(), assets.get());
  cmd->get_option("--jobs")->description(JobsHelp());
  AddMpiFooter(cmd);
  return [o, out, assets, no_frames]() {
    o->out_dir = *out;
    o->assets_dir = *assets;
    o->frames = !*no_frames;
    o->command_line = "fasp paper --runs " + std::to_string(o->runs) + " --seed " + std::to_string(o->seed) +
                      " --calibration-runs " + std::to_string(std::min(o->calibration_runs, o->runs)) +
                      " --readings-runs " + std::to_string(std::min(o->readings_runs, o->runs)) +
                      " --rare-event-runs " + std::to_string(o->rare_event_runs) + " --shared-road-runs " +
                      std::to_string(std::min(o->shared_road_runs, o->runs)) + " --shared-road-figure-runs " +
                      std::to_string(std::min(o->shared_road_figure_runs, o->runs)) + " --out " + *out;
    if (!o->baseline_dir.empty() && !std::filesystem::is_directory(o->baseline_dir)) {
      throw UsageError("--baseline " + o->baseline_dir.string() + ": not a folder");
    }
    std::error_code same_ec;
    if (!o->baseline_dir.empty() && std::filesystem::equivalent(o->baseline_dir, *out, same_ec)) {
      throw UsageError("--baseline " + o->baseline_dir.string() +
                       ": is the --out folder, which the run overwrites");
    }
    if (!std::filesystem::is_directory(o->assets_dir / "scenarios")) {
      throw UsageError(o->assets_dir.string() + ": no scenarios/ folder (use --assets)");
    }
    if (dist::IsRoot() && o->out_dir.has_parent_path())
      std::filesystem::create_directories(o->out_dir.parent_path());
    return RunPaper(*o);
  };
}

Action RegisterFigures(CLI::App& app) {
  auto o = std::make_shared<PaperOptions>();
  auto out = std::make_shared<std::string>();
  auto from = std::make_shared<std::string>();
  auto assets = std::make_shared<std::string>(DefaultAssetsDir());
  o->runs = 200;
  CLI::App* cmd = app.add_subcommand(
      "figures", "The paper's figure set (Figs. 2-4, calibration, distributions) from our own runs");
  cmd->add_option("--out", *out, "Output directory (figures go to DIR/figures)")->required();
  cmd->add_option("--from", *from,
                  "A `fasp paper` output folder whose table1/ and table2/ to use (default: run them here)");
  cmd->add_option("--runs", o->runs, "Runs per row when the tables are run here (default 200)")
      ->check(CLI::Range(1, 10000000));
  AddCommon(cmd, o.get(), assets.get());
  return [o, out, from, assets]() {
    o->assets_dir = *assets;
    results::RequireOutputDir(*out, true);
    if (!from->empty()) {
      o->out_dir = *from;
      for (const char* t : {"table1", "table2"}) {
        if (!std::filesystem::is_directory(o->out_dir / t)) {
          throw UsageError(*from + ": has no " + t + "/ (run `fasp paper` first, or omit --from)");
        }
      }
      // Figures read the tables from --from and are written under --out.
      PaperOptions read = *o;
      MakeFigures(read);
      if (std::filesystem::absolute(*out) != std::filesystem::absolute(*from)) {
        std::filesystem::create_directories(std::filesystem::path(*out) / "figures");
        std::filesystem::copy(
            o->out_dir / "figures", std::filesystem::path(*out) / "figures",
            std::filesystem::copy_options::overwrite_existing | std::filesystem::copy_options::recursive);
      }
    } else {
      o->out_dir = *out;
      if (!RunTable(*o, "table1", "table1_aeb_risk.toml")) return 130;
      if (!RunTable(*o, "table2", "table2_acc_factors.toml")) return 130;
      MakeFigures(*o);
    }
    std::cout << (std::filesystem::path(*out) / "figures").string() << '\n';
    return 0;
  };
}

}  // namespace fasp::app
