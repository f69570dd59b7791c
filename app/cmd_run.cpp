// `fasp run`: one closed-loop run (run k of the batch with seed S, exactly), its metrics,
// and with --out its log (log.csv, control.csv, summary.json).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>

#include "app/commands.h"
#include "gp/friction_field.h"
#include "render/video_frames.h"
#include "render/video_mp4.h"
#include "results/atomic_file.h"
#include "scene/builders.h"
#include "sim/batch/monte_carlo.h"
#include "sim/run/closed_loop.h"
#include "sim/run/run_log_io.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/estimation_study.h"

namespace fasp::app {

Action RegisterRun(CLI::App& app) {
  struct Args {
    std::string scenario;
    std::optional<std::uint64_t> seed;
    int run_index = 0;
    std::string out;
    std::string solver;
    bool json = false;
    std::string frames;
    double fps = 30.0;
    int jobs = 0;
    std::string video;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("run", "One closed-loop run (run k of a Monte Carlo batch, exactly)");
  cmd->add_option("--scenario", args->scenario, "Scenario file (TOML, without [[sweep]])")->required();
  cmd->add_option("--seed", args->seed, "Base seed of the batch (default: monte_carlo.seed)");
  cmd->add_option("--run-index", args->run_index, "Run index k (default 0)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", args->out, "Write log.csv, control.csv and summary.json into this directory");
  AddSolverOption(cmd, &args->solver, "MPC solver backend (default: controller.solver)");
  cmd->add_flag("--json", args->json, "Print the run summary as JSON");
  cmd->add_option("--frames", args->frames,
                  "Write video frames frame_00000.png ... (1280x720) into this directory");
  cmd->add_option("--fps", args->fps, "Frames per second of simulated time (default 30)")
      ->check(CLI::Range(1.0, 240.0));
  cmd->add_option("--jobs", args->jobs, "Frame rendering threads (default: all cores)")
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--video", args->video,
                  "Write an H.264 MP4 of the frames (ffmpeg), with or without --frames");

  return [args]() {
    sim::ScenarioSet set = sim::LoadScenarioFile(args->scenario, ScenarioReadOptions());
    if (!set.axes.empty()) {
      throw UsageError(args->scenario +
                       ": declares [[sweep]]; `fasp run` takes a single scenario (use `fasp mc`)");
    }
    sim::Scenario s = set.base;
    if (!args->solver.empty()) s.solver = args->solver;
    if (const std::string caveat = sim::EstimationBrakingCaveat(s); !caveat.empty()) {
      std::fprintf(stderr, "fasp: warning: %s: %s\n", args->scenario.c_str(), caveat.c_str());
    }
    if (!args->out.empty()) results::RequireOutputDir(args->out, true);
    if (!args->frames.empty()) results::RequireOutputDir(args->frames, true);
    if (!args->video.empty()) {
      const std::filesystem::path v(args->video);
      const std::filesystem::path vdir = v.has_parent_path() ? v.parent_path() : std::filesystem::path(".");
      if (!std::filesystem::is_directory(vdir)) {
        throw UsageError("--video " + args->video + ": folder " + vdir.string() + " does not exist");
      }
      if (!render::FfmpegAvailable()) {
        throw UsageError("--video: the ffmpeg program is not installed (Debian: apt-get install ffmpeg)");
      }
    }
    const std::uint64_t base = args->seed.value_or(s.monte_carlo.seed);
    const std::uint64_t seed = sim::MixSeed(base, static_cast<std::uint64_t>(args->run_index));
    gp::FrictionField field(s.friction);
    sim::ClosedLoop loop(s, field);
    sim::RunOptions ro;
    sim::RunLog log = loop.Run(seed, args->run_index, ro);
    if (!args->out.empty()) sim::WriteRunLog(log, args->out);
    if (!args->frames.empty() || !args->video.empty()) {
      render::FrameOptions fo;
      fo.fps = args->fps;
      fo.jobs = args->jobs;
      fo.png = !args->frames.empty();
      fo.video = args->video;  // streamed while the frames render; "" = none
      const int count = render::WriteRunFrames(scene::RunFrameSource(log, s), args->frames, fo);
      if (fo.png) std::fprintf(stderr, "fasp: %d frames in %s\n", count, args->frames.c_str());
      if (!args->video.empty())
        std::fprintf(stderr, "fasp: %d-frame H.264 video %s\n", count, args->video.c_str());
    }
    if (args->json) {
      std::cout << sim::RunSummaryJson(log).dump(2) << '\n';
      return 0;
    }
    sim::RunRow row{args->run_index, seed, log.metrics, sim::RunStatus::kOk, {}};
    std::printf("scenario         %s\n", s.name.c_str());
    std::printf("run              %d of seed %llu (run seed %llu)\n", args->run_index,
                static_cast<unsigned long long>(base), static_cast<unsigned long long>(seed));
    std::printf("hit              %s\n", log.metrics.hit ? "yes" : "no");
    if (s.mode == sim::Mode::kAeb) {
      std::printf("pre-braking      %.2f km/h at %.0f m\n", log.metrics.pre_braking_speed_mps * 3.6,
                  s.aeb.braking_start_m);
      if (log.metrics.hit)
        std::printf("impact speed     %.2f km/h at %.0f m\n", log.metrics.impact_speed_mps * 3.6,
                    s.aeb.stop_at_m);
    } else {
      std::printf("pre-braking gap  %.2f m\n", log.metrics.pre_braking_gap_m);
      if (log.metrics.hit) std::printf("relative impact  %.2f km/h\n", log.metrics.impact_speed_mps * 3.6);
    }
    std::printf("friction bound   %.4f (m_lower at braking start)\n", log.metrics.friction_bound);
    std::printf("true friction    min %.4f, mean %.4f\n", log.metrics.true_mu_min, log.metrics.true_mu_mean);
    std::printf("jerk             rms %.3f m/s^3, p95 %.3f m/s^3\n", log.metrics.rms_jerk_mps3,
                log.metrics.p95_abs_jerk_mps3);
    std::printf("solver failures  %d (fallback steps %d) over %zu control updates\n",
                log.metrics.solver_failures, log.metrics.fallback_steps, log.controls.size());
    std::printf("runs.csv row     %s\n", sim::RunsCsvLine(row).c_str());
    return 0;
  };
}

}  // namespace fasp::app
