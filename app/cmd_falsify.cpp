// `fasp falsify`: over a space of roads (a space file, docs/falsify.md), the roads on which
// the closed loop's hit rate exceeds the prescribed risk the most, by the cross-entropy
// method or random search (sim/studies/falsify.h); the worst ones verified by a fresh, independent
// estimate and written as scenario files, with search.csv, falsify.json and search.png.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "app/commands.h"
#include "render/falsify_figure.h"
#include "results/atomic_file.h"
#include "results/falsify_file.h"
#include "sim/studies/falsify.h"
#include "sim/studies/falsify_space.h"

namespace fasp::app {
namespace {

std::string G(double v, const char* format = "%.3g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string MethodLabel(sim::FalsifyMethod m) {
  return m == sim::FalsifyMethod::kCrossEntropy ? "cross-entropy" : "random search";
}

nlohmann::ordered_json SpaceJson(const sim::FalsifySpace& space) {
  nlohmann::ordered_json params = nlohmann::ordered_json::array();
  for (const sim::SpaceDimension& d : space.dimensions) {
    nlohmann::ordered_json p;
    p["name"] = d.name;
    if (d.choice) {
      if (d.fixed()) {
        p["fixed"] = d.choices.front();
      } else {
        p["choices"] = d.choices;
      }
    } else if (d.fixed()) {
      p["fixed"] = d.lo;
    } else {
      p["range"] = {d.lo, d.hi};
      p["scale"] = d.scale == sim::SpaceScale::kLog ? "log" : "linear";
    }
    p["from_file"] = d.from_file;
    params.push_back(std::move(p));
  }
  return params;
}

results::FalsifyCandidateRow Row(const sim::FalsifySpace& space, sim::FalsifyMethod method,
                                 const sim::FalsifyCandidate& c) {
  results::FalsifyCandidateRow r;
  r.method = sim::ToString(method);
  r.iteration = c.iteration;
  r.candidate = c.index;
  r.runs_spent = c.runs_spent;
  r.batch_seed = c.batch_seed;
  r.parameters = sim::ParameterValueTexts(space, c.road);
  r.runs = c.outcome.runs;
  r.failed = c.outcome.failed;
  r.hits = c.outcome.hits;
  r.risk = c.outcome.risk;
  r.robustness = c.outcome.robustness;
  r.objective = c.outcome.objective;
  return r;
}

std::string PercentEstimateText(const results::ProbabilityEstimate& e) {
  return G(100.0 * e.p, "%.3g") + " % [" + G(100.0 * e.lo, "%.3g") + ", " + G(100.0 * e.hi, "%.3g") + "] %";
}

struct FalsifyArgs {
  std::string space, out, method = "ce";
  long long budget = 20000;
  std::uint64_t seed = 1;
  int jobs = 0;
  int runs_per_candidate = 100;
  int population = 20;
  double elite_fraction = 0.3;
  int top = 3;
  int verify_runs = 2000;
  bool compare = false;
  bool json = false;
};

results::FalsifySummary SummaryOf(const FalsifyArgs& args, const sim::FalsifySpace& space,
                                  const sim::FalsifyOptions& o,
                                  const std::vector<sim::FalsifySearch>& searches) {
  results::FalsifySummary s;
  s.space_file = args.space;
  s.space_name = space.name;
  s.mode = space.mode == sim::Mode::kAeb ? "aeb" : "acc";
  s.space_parameters = SpaceJson(space);
  s.seed = o.seed;
  s.budget_runs = o.budget_runs;
  s.runs_per_candidate = o.runs_per_candidate;
  s.population = o.population;
  s.elite_fraction = o.elite_fraction;
  s.smoothing = o.smoothing;
  s.verify_runs = args.verify_runs;
  for (const sim::FalsifySearch& search : searches) s.searches.push_back(search.Summary());
  return s;
}

// Everything about a worst road but its verification.
void DescribeWorstRoad(const sim::FalsifySpace& space, const sim::FalsifyPick& p, int rank,
                       const std::string& stem, results::FalsifyWorstRoad* w) {
  w->rank = rank;
  w->file = "worst/" + stem + ".toml";
  w->method = sim::ToString(p.search->method);
  w->description = sim::BuildFalsifyRoad(p.candidate->road, stem).description;
  w->candidate = p.candidate->index;
  const std::vector<std::string> names = sim::FalsifyParameterNames(space.mode);
  const std::vector<std::string> values = sim::ParameterValueTexts(space, p.candidate->road);
  for (std::size_t i = 0; i < names.size(); ++i) w->parameters.emplace_back(names[i], values[i]);
  w->runs = p.candidate->outcome.runs;
  w->hits = p.candidate->outcome.hits;
  w->objective = p.candidate->outcome.objective;
  w->robustness = p.candidate->outcome.robustness;
}

// The comment lines heading a worst road's file: what it is, its search score, its verification
// and the command that repeats the verification.
std::string WorstHeader(const FalsifyArgs& args, const sim::FalsifyOptions& o,
                        const results::FalsifyWorstRoad& w) {
  const results::FalsifyVerification& v = w.verified;
  const bool mc = v.method == "mc";
  std::string h = "# Worst road " + std::to_string(w.rank) + " of `fasp falsify --space " + args.space +
                  " --seed " + std::to_string(o.seed) + " --budget " + std::to_string(o.budget_runs) +
                  " --runs-per-candidate " + std::to_string(o.runs_per_candidate) + "` (" +
                  MethodLabel(*sim::ParseFalsifyMethod(w.method)) + ", candidate " +
                  std::to_string(w.candidate) + "):\n# " + w.description + ".\n";
  h += "# Search: " + std::to_string(w.runs) + " runs, " + std::to_string(w.hits) +
       " hits, objective (hits + risk)/((runs + 1) risk) = " + G(w.objective, "%.4g") + ".\n";
  h += "# Verified: hit rate " + PercentEstimateText(v.hit) + " at risk " + G(100.0 * v.risk, "%.3g") +
       " % (" + G(v.hit.p / v.risk, "%.3g") + " x risk): " + v.verdict + ", by " +
       (mc ? "plain Monte Carlo" : "cross-entropy importance sampling") + ", " + std::to_string(v.runs) +
       " runs, seed " + std::to_string(v.seed) + ".\n";
  h += mc ? "# `fasp mc --scenario <this file>` repeats it ([monte_carlo] below).\n"
          : "# `fasp rare-event --scenario <this file> --runs " + std::to_string(v.runs) + " --level-runs " +
                std::to_string(std::max(10, v.runs / 2)) + " --seed " + std::to_string(v.seed) +
                "` repeats it.\n";
  h += "# Every value below is written by sim/studies/falsify_space.cpp from the space's parameters.\n";
  return h;
}

std::vector<render::SearchTraceSeries> SeriesOf(const std::vector<sim::FalsifySearch>& searches) {
  std::vector<render::SearchTraceSeries> series;
  for (const sim::FalsifySearch& s : searches) {
    render::SearchTraceSeries t;
    t.label = MethodLabel(s.method);
    for (const sim::FalsifyCandidate& c : s.candidates) {
      t.runs.push_back(static_cast<double>(c.runs_spent));
      t.objective.push_back(c.outcome.objective);
    }
    series.push_back(std::move(t));
  }
  return series;
}

void PrintSummary(const results::FalsifySummary& summary) {
  for (const results::FalsifySearchSummary& s : summary.searches) {
    const std::string first =
        s.runs_to_first_exceedance
            ? ", the first after " + std::to_string(*s.runs_to_first_exceedance) + " runs"
            : "";
    std::printf(
        "%s: %d candidates, %lld runs; best objective %s x risk (candidate %d, after %lld runs); %d "
        "candidates hit more often than their risk%s\n",
        s.method.c_str(), s.candidates, s.runs, G(s.best_objective, "%.4g").c_str(), s.best_candidate,
        s.runs_to_best, s.exceedances, first.c_str());
  }
  for (const results::FalsifyWorstRoad& w : summary.worst) {
    std::printf("%s: %s\n  verified hit rate %s at risk %s %% (%s x risk, %s; %s, %d runs)\n", w.file.c_str(),
                w.description.c_str(), PercentEstimateText(w.verified.hit).c_str(),
                G(100.0 * w.verified.risk).c_str(), G(w.verified.hit.p / w.verified.risk).c_str(),
                w.verified.verdict.c_str(), w.verified.method.c_str(), w.verified.runs);
  }
}

}  // namespace

Action RegisterFalsify(CLI::App& app) {
  auto args = std::make_shared<FalsifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "falsify", "Search a space of roads for those where the hit rate exceeds the prescribed risk the most");
  cmd->add_option("--space", args->space,
                  "Space file (TOML: [space] mode, [parameters] ranges and choices; "
                  "docs/falsify.md, assets/falsify/)")
      ->required();
  cmd->add_option("--out", args->out,
                  "Output directory: search.csv, falsify.json, search.png, worst/*.toml (created if its "
                  "parent exists)")
      ->required();
  cmd->add_option("--budget", args->budget,
                  "Closed-loop runs the search may spend, per method (default 20000)")
      ->check(CLI::Range(1LL, 1'000'000'000LL));
  cmd->add_option("--seed", args->seed, "Base seed (candidates, their batches and the verifications)");
  cmd->add_option("--jobs", args->jobs, "Worker threads (default: all cores)")->check(CLI::Range(0, 1024));
  cmd->add_option("--method", args->method,
                  "ce (cross-entropy over the box) or random (uniform random search)")
      ->check(CLI::IsMember(sim::FalsifyMethodNames()));
  cmd->add_flag(
      "--compare", args->compare,
      "Also run the other method with the same budget and seed: falsify.json and search.png compare them, "
      "and the worst roads are taken from both");
  cmd->add_option("--runs-per-candidate", args->runs_per_candidate,
                  "Runs of each candidate road (default 100)")
      ->check(CLI::Range(10, 100000));
  cmd->add_option("--population", args->population, "Candidates per cross-entropy iteration (default 20)")
      ->check(CLI::Range(4, 10000));
  cmd->add_option("--elite-fraction", args->elite_fraction,
                  "Elite share of an iteration, in (0, 0.5] (default 0.3)")
      ->check(CLI::Range(1e-6, 0.5));
  cmd->add_option("--top", args->top, "Worst roads to verify and write (default 3)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--verify-runs", args->verify_runs,
                  "Runs of each worst road's fresh estimate (plain Monte Carlo when risk x runs >= 10, else "
                  "cross-entropy importance sampling as fasp rare-event; default 2000)")
      ->check(CLI::Range(1, 100000000));
  cmd->add_flag("--json", args->json, "Print falsify.json");

  return [args]() {
    const sim::ReadOptions read = ScenarioReadOptions();
    const sim::FalsifySpace space = sim::LoadFalsifySpace(args->space, read);
    sim::FalsifyOptions o;
    o.budget_runs = args->budget;
    o.runs_per_candidate = args->runs_per_candidate;
    o.population = args->population;
    o.elite_fraction = args->elite_fraction;
    o.seed = args->seed;
    if (o.budget_runs < o.runs_per_candidate) {
      throw UsageError("--budget " + std::to_string(o.budget_runs) + " is less than --runs-per-candidate " +
                       std::to_string(o.runs_per_candidate) +
                       ": the search could not run a single candidate");
    }
    o.Validate();
    const std::filesystem::path dir(args->out);
    results::RequireOutputDir(dir, true);

    sim::FalsifyRunOptions run;
    run.batch.jobs = args->jobs;
    run.read = read;
    run.road_folder = dir / "worst";
    std::vector<sim::FalsifyMethod> methods = {*sim::ParseFalsifyMethod(args->method)};
    if (args->compare) {
      methods.push_back(methods[0] == sim::FalsifyMethod::kCrossEntropy ? sim::FalsifyMethod::kRandom
                                                                        : sim::FalsifyMethod::kCrossEntropy);
    }
    std::vector<sim::FalsifySearch> searches;
    try {
      for (sim::FalsifyMethod m : methods) {
        run.batch.progress_label = space.name + " " + sim::ToString(m);
        searches.push_back(sim::RunFalsifySearch(space, m, o, sim::ClosedLoopEvaluator(run)));
      }
    } catch (const sim::FalsifyInterrupted&) {
      std::cerr << "fasp: interrupted; nothing written to " << args->out << "\n";
      return 130;
    }

    results::FalsifySummary summary = SummaryOf(*args, space, o, searches);
    std::vector<std::pair<std::string, std::string>> files;  // name, text
    for (const sim::FalsifyPick& p : sim::WorstCandidates(searches, args->top)) {
      const int rank = static_cast<int>(summary.worst.size()) + 1;
      const sim::RandomRoad road = sim::BuildFalsifyRoad(p.candidate->road, "");
      const std::string stem = "worst_" + std::to_string(rank) + (road.acc ? "_acc" : "_aeb") +
                               (road.spatially_uniform ? "_uniform" : "_matern");
      results::FalsifyWorstRoad w;
      try {
        w.verified = sim::VerifyHitRate(p.candidate->road, stem, args->verify_runs,
                                        sim::VerificationSeed(o.seed, rank), run);
      } catch (const sim::FalsifyInterrupted&) {
        std::cerr << "fasp: interrupted; nothing written to " << args->out << "\n";
        return 130;
      }
      DescribeWorstRoad(space, p, rank, stem, &w);
      const bool mc = w.verified.method == "mc";
      files.emplace_back(w.file, sim::FalsifyRoadToml(p.candidate->road, stem, WorstHeader(*args, o, w),
                                                      mc ? w.verified.runs : 0, w.verified.seed));
      summary.worst.push_back(std::move(w));
    }

    std::vector<results::FalsifyCandidateRow> rows;
    for (const sim::FalsifySearch& s : searches) {
      for (const sim::FalsifyCandidate& c : s.candidates) rows.push_back(Row(space, s.method, c));
    }
    std::filesystem::create_directories(dir / "worst");
    for (const auto& [name, text] : files) results::WriteFileAtomic(dir / name, text);
    results::WriteFileAtomic(dir / "search.csv",
                             results::FalsifySearchCsv(sim::FalsifyParameterNames(space.mode), rows));
    const nlohmann::ordered_json j = results::ToJson(summary);
    results::WriteFileAtomic(dir / "falsify.json", j.dump(2) + "\n");
    render::DrawFalsifySearchFigure(SeriesOf(searches),
                                    "Worst-road search on " + space.name + " (" +
                                        std::to_string(o.runs_per_candidate) + " runs per candidate)",
                                    dir / "search.png");
    if (args->json) {
      std::cout << j.dump(2) << '\n';
      return 0;
    }
    PrintSummary(summary);
    std::printf("results in %s\n", args->out.c_str());
    return 0;
  };
}

}  // namespace fasp::app
