// Cost of one whole closed-loop run as the Monte Carlo batches do it (sim::ClosedLoop::Run
// with keep_log = false, the truth sampled from the run's seed): an AEB run of Table I
// (risk 10 %), an ACC run of Table II (camera 100 %, not occluded, lead upper), the same ACC
// run under the RSS baseline of Table IV, the Table II row occluded, an RSS reading with the
// stopping-stretch window, and an ACC and an AEB road of the calibration suite. Each
// benchmark iteration is one run; every benchmark runs exactly 64 iterations, runs 0..63 of
// seed 1, so that two builds time the same runs (compare with --benchmark_repetitions). `fasp paper` at 1,000
// runs per row does ~37,000 such runs, so CPU per run times the counts in DEVELOPERS.md is the job's CPU.
#include <filesystem>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "gp/friction_field.h"
#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"

namespace {

namespace fs = std::filesystem;

fasp::sim::Scenario Row(const std::string& file, const std::string& label) {
  const fasp::sim::ScenarioSet set = fasp::sim::LoadScenarioFile(fs::path(FASP_SOURCE_DIR) / "assets" / file);
  if (label.empty()) return set.combinations.empty() ? set.base : set.combinations.front();
  for (const auto& c : set.combinations) {
    if (c.label == label) return c;
  }
  throw std::runtime_error(file + ": no row " + label);
}

void RunBatch(benchmark::State& state, const fasp::sim::Scenario& scenario) {
  const fasp::gp::FrictionField field(scenario.friction);
  fasp::sim::ClosedLoop loop(scenario, field);
  fasp::sim::RunOptions ro;
  ro.keep_log = false;
  int k = 0;
  long hits = 0;
  for (auto _ : state) {
    const fasp::sim::RunLog log = loop.Run(fasp::sim::MixSeed(1, static_cast<std::uint64_t>(k)), k, ro);
    hits += log.metrics.hit ? 1 : 0;
    benchmark::DoNotOptimize(log.metrics.rms_jerk_mps3);
    k = (k + 1) % 64;
  }
  state.counters["hit_rate"] = static_cast<double>(hits) / static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
}

void BM_AebRunTable1(benchmark::State& state) {
  RunBatch(state, Row("scenarios/table1_aeb_risk.toml", "risk 10 %"));
}
BENCHMARK(BM_AebRunTable1)->Unit(benchmark::kMillisecond)->Iterations(64);

void BM_AccRunTable2(benchmark::State& state) {
  RunBatch(state, Row("scenarios/table2_acc_factors.toml", "camera 100 % · not occluded · lead upper"));
}
BENCHMARK(BM_AccRunTable2)->Unit(benchmark::kMillisecond)->Iterations(64);

void BM_RssRunTable4(benchmark::State& state) {
  fasp::sim::ScenarioSet set = fasp::sim::LoadScenarioFile(fs::path(FASP_SOURCE_DIR) / "assets" /
                                                           "scenarios" / "table4_acc_baseline.toml");
  for (const auto& c : set.combinations) {
    if (c.controller_kind == fasp::sim::ControllerKind::kRssBaseline) {
      RunBatch(state, c);
      return;
    }
  }
  state.SkipWithError("table4_acc_baseline.toml: no RSS row");
}
BENCHMARK(BM_RssRunTable4)->Unit(benchmark::kMillisecond)->Iterations(64);

void BM_AccRunTable2Occluded(benchmark::State& state) {
  RunBatch(state, Row("scenarios/table2_acc_factors.toml", "camera 100 % · occluded · lead upper"));
}
BENCHMARK(BM_AccRunTable2Occluded)->Unit(benchmark::kMillisecond)->Iterations(64);

// An RSS reading whose m̄_lower window is the ego's stopping stretch (reaches past the lead).
void BM_RssRunReadingToStop(benchmark::State& state) {
  fasp::sim::ScenarioSet set = fasp::sim::LoadScenarioFile(fs::path(FASP_SOURCE_DIR) / "assets" /
                                                           "scenarios" / "table4_rss_readings.toml");
  for (const auto& c : set.combinations) {
    if (c.rss.reading.window == fasp::controller::RssWindow::kToStop) {
      RunBatch(state, c);
      return;
    }
  }
  state.SkipWithError("table4_rss_readings.toml: no to_stop row");
}
BENCHMARK(BM_RssRunReadingToStop)->Unit(benchmark::kMillisecond)->Iterations(64);

void BM_AccRunCalibrationRoad(benchmark::State& state) {
  RunBatch(state, Row("calibration/acc_01_matern15_snow_ice.toml", ""));
}
BENCHMARK(BM_AccRunCalibrationRoad)->Unit(benchmark::kMillisecond)->Iterations(64);

void BM_AebRunCalibrationRoad(benchmark::State& state) {
  RunBatch(state, Row("calibration/aeb_02_matern15_damp_60kph_30m.toml", ""));
}
BENCHMARK(BM_AebRunCalibrationRoad)->Unit(benchmark::kMillisecond)->Iterations(64);

}  // namespace

BENCHMARK_MAIN();
