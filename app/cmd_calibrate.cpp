// `fasp calibrate`: the calibration suite — every road of a suite folder at every
// risk it sweeps, hit rate against the prescribed risk, with the verdict per row, a table
// (calibration.csv/json) and a figure (calibration.png).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <unistd.h>

#include "app/assets_dir.h"
#include "app/build_info.h"
#include "app/commands.h"
#include "dist/mpi_context.h"
#include "render/calibration_suite_figure.h"
#include "results/atomic_file.h"
#include "scene/builders.h"
#include "sim/studies/calibration.h"
#include "sim/studies/random_roads.h"

namespace fasp::app {

Action RegisterCalibrate(CLI::App& app) {
  struct Args {
    std::string suite = DefaultAssetsDir() + "/calibration";
    int runs = 1000;
    std::uint64_t seed = 1;
    int jobs = 0;
    std::string out;
    std::string solver;
    std::string braking_model;
    bool json = false;
    bool resume = false;
    int random_roads = 0;
    std::uint64_t road_seed = 1;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("calibrate", "Calibration suite: hit rate against prescribed risk on many roads");
  CLI::Option* suite =
      cmd->add_option("--suite", args->suite, "Folder of road files (*.toml, each sweeping controller.risk)")
          ->capture_default_str();
  cmd->add_option(
         "--random-roads", args->random_roads,
         "Instead of a suite folder: K random roads (AEB/ACC, uniform/Matern, steps, patches, camera), "
         "written to OUT/roads/ and run")
      ->check(CLI::Range(1, 100000))
      ->excludes(suite);
  cmd->add_option("--road-seed", args->road_seed, "Seed of the random roads (with --random-roads)")
      ->capture_default_str();
  cmd->add_option("--runs", args->runs, "Runs per road and risk")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Base seed")->capture_default_str();
  cmd->add_option("--jobs", args->jobs, JobsHelp())->check(CLI::Range(0, 1024));
  cmd->add_option("--out", args->out, "Output directory (created if its parent exists)")->required();
  AddSolverOption(cmd, &args->solver, "Override controller.solver");
  AddBrakingModelOption(cmd, &args->braking_model);
  cmd->add_flag("--json", args->json, "Print calibration.json");
  cmd->add_flag(
      "--resume", args->resume,
      "Continue an interrupted suite: finished rows are read from OUT, the interrupted one continues "
      "from its checkpoint (the same command and options as before)");
  AddMpiFooter(cmd);

  return [args]() {
    if (dist::IsRoot()) results::RequireOutputDir(args->out, true);
    std::string suite_dir = args->suite;
    // Under MPI a rank need not see rank 0's file system: every rank writes the same roads
    // (drawn deterministically) itself, rank 0 into OUT/roads/, the others into a private
    // temporary folder removed when the command ends.
    struct RemoveAtExit {
      std::filesystem::path dir;
      ~RemoveAtExit() {
        std::error_code ec;
        if (!dir.empty()) std::filesystem::remove_all(dir, ec);
      }
    } private_roads;
    if (args->random_roads > 0) {
      if (dist::IsRoot()) {
        suite_dir = (std::filesystem::path(args->out) / "roads").string();
      } else {
        private_roads.dir =
            std::filesystem::temp_directory_path() /
            ("fasp-roads-" + std::to_string(::getpid()) + "-rank" + std::to_string(dist::Rank()));
        suite_dir = private_roads.dir.string();
      }
      std::filesystem::create_directories(suite_dir);
      for (const sim::RandomRoad& road : sim::GenerateRandomRoads(args->random_roads, args->road_seed)) {
        results::WriteFileAtomic(std::filesystem::path(suite_dir) / (road.stem + ".toml"),
                                 sim::RandomRoadToml(road, args->road_seed));
      }
    }
    const auto files = sim::SuiteFiles(suite_dir);
    sim::CalibrationOptions o;
    o.mc.runs = args->runs;
    o.mc.seed = args->seed;
    o.mc.jobs = args->jobs;
    o.mc.resume = args->resume;
    o.mc.resumable = true;
    // Fault injection for the --resume test (tests/app): with FASP_TEST_INTERRUPT_AT_RUN=k the
    // k-th run the suite starts (counted over all batches; use --jobs 1) raises SIGINT, as a
    // user's Ctrl-C would.
    if (const char* k = std::getenv("FASP_TEST_INTERRUPT_AT_RUN")) {
      auto started = std::make_shared<std::atomic<long>>(0);
      const long at = std::atol(k);
      o.mc.before_run = [started, at](int) {
        if (started->fetch_add(1) + 1 == at) std::raise(SIGINT);
      };
    }
    // What a --resume must match: the build and every option that changes a result.
    o.resume_identity = std::string("fasp ") + BuildGitCommit() + "; " +
                        (args->random_roads > 0
                             ? "random roads " + std::to_string(args->random_roads) + " seed " +
                                   std::to_string(args->road_seed)
                             : "suite " + std::filesystem::absolute(suite_dir).lexically_normal().string()) +
                        "; runs " + std::to_string(args->runs) + "; seed " + std::to_string(args->seed) +
                        "; solver " + (args->solver.empty() ? "(files)" : args->solver) + "; braking model " +
                        (args->braking_model.empty() ? "(files)" : args->braking_model);
    o.solver = args->solver;
    if (!args->braking_model.empty()) {
      controller::BrakingModel m{};
      controller::ParseBrakingModel(args->braking_model, &m);
      o.braking_model = m;
    }
    const sim::CalibrationResult r = sim::RunCalibration(files, o, args->out);
    if (r.interrupted) {
      if (dist::IsRoot()) {
        std::cerr
            << "fasp: interrupted; the rows finished so far and a checkpoint of the interrupted one are in "
            << args->out << " (continue with the same command and --resume)\n";
      }
      return 130;
    }
    if (!dist::IsRoot()) return 0;  // under MPI rank 0 writes and prints
    render::DrawCalibrationSuiteFigure(scene::BuildCalibrationSuitePoints(r.rows), "Calibration across roads",
                                       std::filesystem::path(args->out) / "calibration.png");
    if (args->json) {
      std::cout << sim::CalibrationJson(r.rows).dump(2) << '\n';
      return 0;
    }
    int holding = 0;
    std::printf("%-44s %-10s %6s %9s %17s %8s %8s %9s  %s\n", "road", "risk", "runs", "hit rate", "95 % CI",
                "friction", "control.", "pre-brk", "verdict");
    for (const sim::CalibrationRow& row : r.rows) {
      holding += row.holds ? 1 : 0;
      std::printf("%-44s %-10s %6ld %8.2f%% %7.2f–%6.2f%% %8ld %8ld %9.2f  %s\n", row.road.c_str(),
                  row.label.c_str(), row.runs, 100 * row.hit_rate, 100 * row.ci95_low, 100 * row.ci95_high,
                  row.hits_friction, row.hits_controller, row.pre_braking,
                  !row.holds ? "ABOVE RISK" : (row.too_conservative ? "holds, conservative" : "holds"));
    }
    std::printf(
        "%d of %zu rows keep hit rate <= risk + 3 sigma; wall time %.1f s; table: %s/calibration.csv\n",
        holding, r.rows.size(), r.wall_time_s, args->out.c_str());
    return 0;
  };
}

}  // namespace fasp::app
