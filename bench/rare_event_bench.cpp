// The rare-event estimator's target: at p ≈ 1e-6 a relative error (95 % half-width over the
// estimate) of at most 20 % in at most 20,000 closed-loop runs, on every AEB road of the
// calibration suite (each at α = 1e-6, its default braking model). One benchmark per road,
// one iteration each (the estimate is the measurement); counters: the estimate, its relative
// error, the runs spent, and the runs plain Monte Carlo would need for the same relative
// error, z² (1 − p) / (p RE²), over the runs spent.
//   fasp_rare_event_bench --benchmark_filter=aeb_02   one road
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "sim/batch/monte_carlo.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/rare_event.h"

namespace {

namespace fs = std::filesystem;

void EstimateRoad(benchmark::State& state, const fs::path& file) {
  const fasp::sim::ScenarioSet set = fasp::sim::LoadScenarioFile(file);
  fasp::sim::Scenario sc = set.base;
  sc.controller.risk = 1e-6;
  fasp::sim::RareEventOptions o;
  o.seed = 1;
  fasp::sim::McOptions batch;
  batch.progress = false;
  fasp::sim::RareEventRun run;
  for (auto _ : state) run = fasp::sim::RunRareEvent(sc, o, batch);
  const auto& e = run.result.hit;
  state.counters["p"] = e.p;
  state.counters["relative_error"] = e.relative_error.value_or(-1.0);
  state.counters["runs"] = run.result.runs_total;
  state.counters["levels"] = static_cast<double>(run.result.levels.size());
  state.counters["converged"] = run.result.converged ? 1.0 : 0.0;
  if (e.p > 0.0 && e.relative_error && *e.relative_error > 0.0) {
    const double z = 1.959963984540054, re = *e.relative_error;
    state.counters["mc_runs_ratio"] = z * z * (1.0 - e.p) / (e.p * re * re) / run.result.runs_total;
  }
}

int Register() {
  std::vector<fs::path> roads;
  for (const auto& entry : fs::directory_iterator(fs::path(FASP_SOURCE_DIR) / "assets" / "calibration")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("aeb_", 0) == 0 && entry.path().extension() == ".toml") roads.push_back(entry.path());
  }
  std::sort(roads.begin(), roads.end());
  for (const fs::path& road : roads) {
    benchmark::RegisterBenchmark(("BM_RareEvent1e6/" + road.stem().string()).c_str(),
                                 [road](benchmark::State& s) { EstimateRoad(s, road); })
        ->Unit(benchmark::kSecond)
        ->Iterations(1);
  }
  return 0;
}
const int kRegistered = Register();

}  // namespace

BENCHMARK_MAIN();
