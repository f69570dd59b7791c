// The misclassification study (sim/studies/misclass_study.h).
#include "sim/studies/misclass_study.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <thread>

#include "gp/friction_field.h"
#include "results/statistics.h"
#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"
#include "sim/studies/rare_event.h"

namespace fasp::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct RunOutcome {
  bool hit = false;
  int true_class = 0;
  double pre_braking_speed_mps = kNaN;
  int fallback_steps = 0;
};

double MeanOf(const std::vector<double>& v) {
  double sum = 0.0;
  int n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      sum += x;
      ++n;
    }
  }
  return n ? sum / n : kNaN;
}

}  // namespace

MisclassArm RunMisclassArm(const Scenario& scenario, int runs, std::uint64_t seed, int jobs) {
  if (scenario.mode != Mode::kAeb)
    throw std::invalid_argument("the misclassification study runs AEB scenarios only");
  if (runs < 1) throw std::invalid_argument("the misclassification study needs runs >= 1");
  std::vector<RunOutcome> out(static_cast<std::size_t>(runs));
  int threads = jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min(threads, runs));
  std::atomic<int> next{0};
  auto worker = [&]() {
    const gp::FrictionField field(scenario.friction);
    ClosedLoop loop(scenario, field);
    RunOptions ro;
    ro.keep_log = false;
    ro.keep_plans = false;
    for (int k = next++; k < runs; k = next++) {
      const std::uint64_t s = MixSeed(seed, static_cast<std::uint64_t>(k));
      const RunLog log = loop.Run(s, k, ro);
      RunOutcome& o = out[static_cast<std::size_t>(k)];
      o.hit = log.metrics.hit;
      o.true_class = log.true_class;
      o.pre_braking_speed_mps = log.metrics.pre_braking_speed_mps;
      o.fallback_steps = log.metrics.fallback_steps;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();

  MisclassArm a;
  std::vector<double> all, correct, wrong;
  for (const RunOutcome& o : out) {  // in run order
    ++a.runs;
    a.hits += o.hit;
    a.fallback_steps += o.fallback_steps;
    all.push_back(o.pre_braking_speed_mps);
    if (o.true_class == 0) {
      correct.push_back(o.pre_braking_speed_mps);
    } else {
      ++a.misclassified_runs;
      a.misclassified_hits += o.hit;
      wrong.push_back(o.pre_braking_speed_mps);
    }
  }
  a.hit_rate = static_cast<double>(a.hits) / a.runs;
  const results::Interval ci = results::WilsonInterval(a.hits, a.runs);
  a.ci95_low = ci.lo;
  a.ci95_high = ci.hi;
  a.pre_braking_speed_mps = MeanOf(all);
  a.pre_braking_speed_correct_mps = MeanOf(correct);
  a.pre_braking_speed_misclassified_mps = MeanOf(wrong);
  return a;
}

std::vector<ClassTrace> ClassTraces(const Scenario& scenario, std::uint64_t seed, int per_class,
                                    int max_runs) {
  std::vector<ClassTrace> traces;
  const gp::FrictionField field(scenario.friction);
  ClosedLoop loop(scenario, field);
  RunOptions ro;
  ro.keep_plans = false;
  std::map<int, int> taken;
  for (int k = 0; k < max_runs; ++k) {
    const std::uint64_t s = MixSeed(seed, static_cast<std::uint64_t>(k));
    const int c = TrueClassOf(scenario, s);
    if (taken[c] >= per_class) continue;
    ++taken[c];
    const RunLog log = loop.Run(s, k, ro);
    ClassTrace t;
    t.run_index = k;
    t.true_class = log.true_class;
    for (const auto& [position, p] : log.class_probabilities) {
      t.position_m.push_back(position);
      t.probability_true_class.push_back(p.at(static_cast<std::size_t>(log.true_class)));
    }
    traces.push_back(std::move(t));
  }
  return traces;
}

}  // namespace fasp::sim
