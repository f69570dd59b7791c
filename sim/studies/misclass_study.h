// The misclassification study (docs/misclassification.md, paper §XI-f): Monte Carlo runs of a
// scenario whose road may be another class than the stated one ([[friction.alternatives]]),
// run k seeded MixSeed(seed, k) as `fasp mc`, summarised per true class — the hit rate over
// all runs against α, and the pre-braking speed of the correctly and of the wrongly
// classified runs apart — and the class probabilities of single runs as the car drives.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "sim/scenario/scenario.h"

namespace fasp::sim {

struct MisclassArm {
  int runs = 0;
  int hits = 0;
  double hit_rate = 0.0;
  /// 95 % Wilson interval of hit_rate.
  double ci95_low = 0.0, ci95_high = 0.0;
  /// Runs whose true class is not the stated one, and their hits.
  int misclassified_runs = 0;
  int misclassified_hits = 0;
  /// Mean speed at braking start [m/s]: over all runs, over the correctly classified ones
  /// (true class = stated) and over the others (NaN without such runs).
  double pre_braking_speed_mps = 0.0;
  double pre_braking_speed_correct_mps = 0.0;
  double pre_braking_speed_misclassified_mps = 0.0;
  int fallback_steps = 0;
};

/// `runs` runs of an AEB scenario on `jobs` threads (0: all cores); the result does not
/// depend on `jobs`. Throws std::invalid_argument for an ACC scenario.
MisclassArm RunMisclassArm(const Scenario& scenario, int runs, std::uint64_t seed, int jobs);

/// One run's class probabilities as the planner used them (RunLog::class_probabilities):
/// the ego position at each control update and the probability of the run's true class.
struct ClassTrace {
  int run_index = 0;
  int true_class = 0;
  std::vector<double> position_m;
  std::vector<double> probability_true_class;
};

/// The traces of the first `per_class` runs of each true class among the first `max_runs`
/// runs (a mixture planner; without estimation the probabilities stay the prior's).
std::vector<ClassTrace> ClassTraces(const Scenario& scenario, std::uint64_t seed, int per_class,
                                    int max_runs);

}  // namespace fasp::sim
