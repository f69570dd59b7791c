// `fasp misclass`: the misclassification study (docs/misclassification.md, paper §XI-f). For
// each scenario file (a stated class with [[friction.alternatives]]) and each road (uniform,
// Matérn), risk, planner (prior_model stated, mixture) and estimation (off at the file's
// speed, on entering at --estimation-speed-kph): the hit rate with its 95 % interval against
// α + 3σ, the pre-braking speed over the correctly and the wrongly classified runs;
// misclass.md and misclass.json in --out, and class_posterior.png (P(true class) against
// distance with estimation, mixture planner, the last file at the smallest and largest risk).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "render/misclass_figure.h"
#include "results/atomic_file.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/misclass_study.h"

namespace fasp::app {
namespace {

std::string MisclassFmt(const char* f, double v) {
  if (!std::isfinite(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

nlohmann::ordered_json Num(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

struct Variant {
  bool uniform = true;
  double risk = 0.1;
  controller::PriorModel model = controller::PriorModel::kStated;
  bool estimation = false;
};

sim::Scenario Apply(sim::Scenario s, const Variant& v, double estimation_speed_mps,
                    double initial_speed_mps) {
  if (initial_speed_mps > 0.0) s.initial_speed_mps = initial_speed_mps;
  s.friction.spatially_uniform = v.uniform;
  s.controller.risk = v.risk;
  s.controller.prior_model = v.model;
  s.estimation.enabled = v.estimation;
  if (v.estimation) s.initial_speed_mps = estimation_speed_mps;
  return s;
}

}  // namespace

Action RegisterMisclass(CLI::App& app) {
  struct Args {
    std::vector<std::string> scenarios;
    int runs = 1000;
    int stated_runs = 0;
    std::uint64_t seed = 1;
    int jobs = 0;
    std::string out;
    std::vector<double> risks = {0.01, 0.05, 0.10};
    double estimation_speed_kph = 40.0;
    double initial_speed_kph = 0.0;
    std::string estimation = "both";
    int figure_runs = 6;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "misclass", "Misclassification study: stated vs mixture planner when the road may be another class");
  cmd->add_option("--scenario", args->scenarios, "Scenario file(s) with [[friction.alternatives]] (AEB)")
      ->required();
  cmd->add_option("--runs", args->runs, "Runs per row")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--stated-runs", args->stated_runs, "Runs per prior_model = stated row (default: --runs)")
      ->check(CLI::Range(0, 100000000));
  cmd->add_option("--seed", args->seed, "Base seed (run k: MixSeed(seed, k), as fasp mc)")
      ->capture_default_str();
  cmd->add_option("--jobs", args->jobs, "Worker threads (default: all cores)")->check(CLI::Range(0, 1024));
  cmd->add_option("--out", args->out, "Output directory (created if its parent exists)")->required();
  cmd->add_option("--risks", args->risks, "Risks α of the rows")
      ->check(CLI::Range(sim::kMinRisk, 0.5))
      ->capture_default_str();
  cmd->add_option("--estimation-speed-kph", args->estimation_speed_kph,
                  "Initial speed of the rows with estimation [km/h]")
      ->check(CLI::Range(1.0, 200.0))
      ->capture_default_str();
  cmd->add_option("--initial-speed-kph", args->initial_speed_kph,
                  "Initial speed of the rows without estimation [km/h] (default: the file's)")
      ->check(CLI::Range(1.0, 200.0));
  cmd->add_option("--estimation", args->estimation, "Rows with estimation off, on or both")
      ->check(CLI::IsMember({"off", "on", "both"}))
      ->capture_default_str();
  cmd->add_option("--figure-runs", args->figure_runs, "Runs per true class in the figure")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();

  return [args]() {
    results::RequireOutputDir(args->out, true);
    const std::filesystem::path out(args->out);
    std::ostringstream md;
    md << "| file | road | α | planner | estimation | runs | hits | hit rate (95 % CI) | ≤ α + 3σ | "
          "misclassified runs "
          "(hits) | pre-braking, all | correctly classified | misclassified |\n";
    md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    std::vector<render::ClassTracePanel> panels;
    std::string figure_title;
    for (const std::string& file : args->scenarios) {
      const sim::ScenarioSet set = sim::LoadScenarioFile(file, ScenarioReadOptions());
      const sim::Scenario& base = set.base;
      if (base.mode != sim::Mode::kAeb)
        throw UsageError("fasp misclass: " + file + " is not an AEB scenario");
      if (!base.HasLiveAlternatives())
        throw UsageError("fasp misclass: " + file +
                         " has no [[friction.alternatives]] of nonzero probability");
      std::string alt;
      for (const sim::FrictionAlternative& a : base.alternatives) {
        alt += (alt.empty() ? "" : ", ") + MisclassFmt("%.3g", 100 * a.probability) + " % " +
               MisclassFmt("%.2g", a.lower) + "–" + MisclassFmt("%.2g", a.upper);
      }
      for (bool uniform : {true, false}) {
        for (double risk : args->risks) {
          for (bool estimation : {false, true}) {
            if (args->estimation != "both" && estimation != (args->estimation == "on")) continue;
            for (controller::PriorModel model : controller::kPriorModels) {
              const Variant v{uniform, risk, model, estimation};
              const sim::Scenario s =
                  Apply(base, v, args->estimation_speed_kph / 3.6, args->initial_speed_kph / 3.6);
              const int runs = model == controller::PriorModel::kStated && args->stated_runs > 0
                                   ? args->stated_runs
                                   : args->runs;
              const sim::MisclassArm a = sim::RunMisclassArm(s, runs, args->seed, args->jobs);
              const double sigma = std::sqrt(risk * (1.0 - risk) / a.runs);
              const bool holds = a.hit_rate <= risk + 3.0 * sigma;
              const std::string road =
                  uniform ? "uniform" : "Matérn ℓ = " + MisclassFmt("%.3g", s.friction.length_scale_m) + " m";
              const std::string est =
                  estimation ? "on, " + MisclassFmt("%.0f", args->estimation_speed_kph) + " km/h"
                             : "off, " + MisclassFmt("%.0f", s.initial_speed_mps * 3.6) + " km/h";
              md << "| " << std::filesystem::path(file).filename().string() << " (" << alt << ") | " << road
                 << " | " << MisclassFmt("%.3g", 100 * risk) << " % | " << controller::ToString(model)
                 << " | " << est << " | " << a.runs << " | " << a.hits << " | "
                 << MisclassFmt("%.2f", 100 * a.hit_rate) << " % (" << MisclassFmt("%.2f", 100 * a.ci95_low)
                 << "–" << MisclassFmt("%.2f", 100 * a.ci95_high) << ") | " << (holds ? "yes" : "**no**")
                 << " | " << a.misclassified_runs << " (" << a.misclassified_hits << ") | "
                 << MisclassFmt("%.1f km/h", 3.6 * a.pre_braking_speed_mps) << " | "
                 << MisclassFmt("%.1f km/h", 3.6 * a.pre_braking_speed_correct_mps) << " | "
                 << MisclassFmt("%.1f km/h", 3.6 * a.pre_braking_speed_misclassified_mps) << " |\n";
              rows.push_back(
                  {{"file", file},
                   {"alternatives", alt},
                   {"spatially_uniform", uniform},
                   {"risk", risk},
                   {"prior_model", std::string(controller::ToString(model))},
                   {"estimation", estimation},
                   {"initial_speed_mps", s.initial_speed_mps},
                   {"runs", a.runs},
                   {"hits", a.hits},
                   {"hit_rate", a.hit_rate},
                   {"ci95_low", a.ci95_low},
                   {"ci95_high", a.ci95_high},
                   {"holds_risk_3sigma", holds},
                   {"misclassified_runs", a.misclassified_runs},
                   {"misclassified_hits", a.misclassified_hits},
                   {"pre_braking_speed_mps", Num(a.pre_braking_speed_mps)},
                   {"pre_braking_speed_correct_mps", Num(a.pre_braking_speed_correct_mps)},
                   {"pre_braking_speed_misclassified_mps", Num(a.pre_braking_speed_misclassified_mps)},
                   {"fallback_steps", a.fallback_steps}});
              std::printf(
                  "%s %s α=%-5.3g %-7s est %-3s: %d runs, hit %.2f %% (%.2f–%.2f) %s, misclassified %d (%d "
                  "hits), "
                  "pre-braking %.1f km/h (correct %.1f, misclassified %s)\n",
                  std::filesystem::path(file).filename().string().c_str(), road.c_str(), risk,
                  std::string(controller::ToString(model)).c_str(), estimation ? "on" : "off", a.runs,
                  100 * a.hit_rate, 100 * a.ci95_low, 100 * a.ci95_high, holds ? "holds" : "ABOVE",
                  a.misclassified_runs, a.misclassified_hits, 3.6 * a.pre_braking_speed_mps,
                  3.6 * a.pre_braking_speed_correct_mps,
                  MisclassFmt("%.1f", 3.6 * a.pre_braking_speed_misclassified_mps).c_str());
              std::fflush(stdout);
            }
          }
        }
      }
      // The figure: the last file, the smallest and the largest risk, mixture planner with
      // estimation.
      panels.clear();
      std::vector<double> figure_risks = {args->risks.front()};
      if (args->risks.back() != args->risks.front()) figure_risks.push_back(args->risks.back());
      for (double risk : figure_risks) {
        for (bool uniform : {true, false}) {
          const Variant v{uniform, risk, controller::PriorModel::kMixture, true};
          const sim::Scenario s =
              Apply(base, v, args->estimation_speed_kph / 3.6, args->initial_speed_kph / 3.6);
          render::ClassTracePanel panel;
          panel.title = (uniform ? std::string("uniform road")
                                 : "Matérn road, length scale " +
                                       MisclassFmt("%.3g", s.friction.length_scale_m) + " m") +
                        ", α = " + MisclassFmt("%.3g", 100 * v.risk) + " %";
          panel.marker_m = s.aeb.braking_start_m;
          for (const sim::ClassTrace& t : sim::ClassTraces(s, args->seed, args->figure_runs, 2000)) {
            panel.lines.push_back({t.true_class == 0, t.position_m, t.probability_true_class});
          }
          panels.push_back(std::move(panel));
        }
      }
      figure_title = "P(true class) with estimation, mixture planner, " + alt +
                     " behind the label, entering at " + MisclassFmt("%.0f", args->estimation_speed_kph) +
                     " km/h";
    }
    results::WriteFileAtomic(out / "misclass.md", md.str());
    results::WriteFileAtomic(out / "misclass.json", rows.dump(2) + "\n");
    render::DrawClassTraceFigure(panels, figure_title, out / "class_posterior.png");
    std::printf("%s/misclass.md, misclass.json, class_posterior.png\n", args->out.c_str());
    return 0;
  };
}

}  // namespace fasp::app
