// The search for the worst road (`fasp falsify`): over a space of roads (sim/studies/falsify_space.h),
// the roads on which the closed loop's hit rate exceeds the prescribed risk α the most.
//
// Objective. Each candidate road runs a small Monte Carlo batch of n runs (50–200) with h
// hits, and is scored by its hit rate over the prescribed risk, shrunk towards the promise:
//     objective = r̂ / α,   r̂ = (h + α) / (n + 1),
// the posterior mean of the hit probability under a Beta(α, 1 − α) prior (mean α, the
// weight of one run). It is what the search is asked for (how many times α the road hits):
// 1 exactly when h = α n, h / (n α) for large n, and 1/(n + 1) whatever α when no run hits,
// so that a small α alone does not make a road look bad (a prior centred elsewhere, such as
// Jeffreys' Beta(½, ½), would rank every hit-free candidate by its α). Ties (equal h and
// α; all hit-free candidates) are broken by the robustness
//     ρ = q_α / (½ V_0²),
// q_α the k-th smallest margin RunMetrics::margin_J_per_kg of the n runs, k = ⌈α n⌉ (at
// least 1), V_0 the initial speed: a margin is <= 0 exactly for a hit (the kinetic energy
// per mass still to lose) and > 0 for a safe run (the friction reserve over the braking
// segment), so ρ <= 0 exactly when at least ⌈α n⌉ runs hit, and the smaller ρ, the deeper
// the α-worst run is in (or the closer to) a hit, as a fraction of the energy the road
// starts with. The margin gives the search a slope where the hit counts are equal (most
// often all 0); the hit count alone would leave it blind there, and ρ alone would rank by
// the severity of one run rather than by how often the road hits. The hit rate of a chosen
// road is then not this score but a fresh estimate (VerifyHitRate).
//
// Search. The cross-entropy method (Rubinstein & Kroese 2004) over the normalised box: a
// truncated Gaussian per number coordinate (mean, standard deviation) and a categorical
// distribution per choice; the first iteration draws uniformly, each later one from the
// distribution fitted to the elite share ρ of the previous iteration's candidates, smoothed
// (θ ← (1 − β) θ + β θ_elite; the standard deviations with a smaller β_σ, since with a noisy
// objective the elites' spread collapses long before their mean has arrived) and floored
// (a least standard deviation and choice probability, so that the search never stops
// exploring). It suits a noisy objective of
// ~20 parameters, mixed continuous and discrete, and a batch of candidates per iteration;
// CMA-ES would adapt correlations but needs a larger population for the same noise, and
// Bayesian optimisation's GP surrogate scales poorly to mixed discrete coordinates and
// thousands of candidates. Random search draws every candidate uniformly: the baseline at
// the same budget (docs/falsify.md gives the measured comparison).
//
// Determinism: candidate j of iteration i is drawn from a stream of (seed, method, i), its
// batch uses base seed MixSeed(MixSeed(seed, method tag), candidate index), and the batches
// run in candidate order, so the search is byte-identical for any --jobs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "results/falsify_file.h"
#include "results/statistics.h"
#include "sim/batch/monte_carlo.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/falsify_space.h"

namespace fasp::sim {

enum class FalsifyMethod { kCrossEntropy, kRandom };
/// "ce", "random".
const char* ToString(FalsifyMethod method);
std::optional<FalsifyMethod> ParseFalsifyMethod(std::string_view text);
std::vector<std::string> FalsifyMethodNames();

struct FalsifyOptions {
  /// Closed-loop runs the search may spend (the candidates' batches; verification is extra).
  /// >= runs_per_candidate.
  long long budget_runs = 20000;
  /// n, runs per candidate. In [10, 100000].
  int runs_per_candidate = 100;
  /// Candidates per cross-entropy iteration. In [4, 10000].
  int population = 20;
  /// ρ, the elite share of an iteration (at least 2 elites). In (0, 0.5].
  double elite_fraction = 0.3;
  /// β, the smoothing of the update of the means and choice probabilities. In (0, 1].
  double smoothing = 0.7;
  /// β_σ, the smoothing of the standard deviations' update: slower than the means', so that a
  /// noisy objective does not shrink the search before it has moved. In (0, 1].
  double std_smoothing = 0.3;
  /// Least standard deviation of a number coordinate in the normalised box. In (0, 0.5].
  double min_std = 0.03;
  /// Least probability of a choice (then renormalised). In [0, 0.5].
  double min_choice_probability = 0.03;
  std::uint64_t seed = 1;
  /// Throws std::invalid_argument naming the field, its value and the allowed range.
  void Validate() const;
  int candidates() const { return static_cast<int>(budget_runs / runs_per_candidate); }
};

/// What one candidate's batch gave.
struct CandidateOutcome {
  int runs = 0;    // runs that finished (failed runs are left out, as in fasp mc)
  int failed = 0;  // runs that threw
  int hits = 0;
  double risk = 0.0;
  /// (h + α)/((n + 1) α) (file comment); 0 when no run finished.
  double objective = 0.0;
  /// q_α / (½ V_0²) (file comment); NaN when no run finished, +inf when the α-worst run never
  /// reached the braking segment.
  double robustness = std::numeric_limits<double>::quiet_NaN();
};

/// The outcome of n finished runs with these margins (file comment), `failed` runs that threw,
/// at risk α and initial speed V_0 [m/s]. Throws std::invalid_argument for α outside (0, 1)
/// or V_0 <= 0.
CandidateOutcome ScoreCandidate(std::span<const double> margins_J_per_kg, int failed, double risk,
                                double initial_speed_mps);
/// The search's order: a is the worse road (larger objective; on ties the smaller
/// robustness, NaN last; then the smaller index).
bool WorseRoad(const CandidateOutcome& a, int a_index, const CandidateOutcome& b, int b_index);

struct FalsifyCandidate {
  int index = 0;      // in the search's order
  int iteration = 0;  // cross-entropy iteration (random search: index / population)
  std::uint64_t batch_seed = 0;
  SpacePoint point;
  FalsifyRoad road;
  CandidateOutcome outcome;
  long long runs_spent = 0;  // search runs up to and including this candidate
};

struct FalsifySearch {
  FalsifyMethod method = FalsifyMethod::kCrossEntropy;
  std::vector<FalsifyCandidate> candidates;
  int iterations = 0;
  /// The summary of falsify.json (best candidate: first in WorseRoad's order).
  results::FalsifySearchSummary Summary() const;
};

/// A candidate of one of several searches.
struct FalsifyPick {
  const FalsifySearch* search = nullptr;
  const FalsifyCandidate* candidate = nullptr;
};
/// The `top` worst candidates over every search (WorseRoad's order; on equal scores the
/// earlier search's, then the earlier candidate), distinct as roads (two points that round
/// to the same scenario file count once).
std::vector<FalsifyPick> WorstCandidates(const std::vector<FalsifySearch>& searches, int top);

/// Runs `runs` runs of the road with base seed `batch_seed`.
using CandidateEvaluator =
    std::function<CandidateOutcome(const FalsifyRoad& road, std::uint64_t batch_seed, int runs)>;

/// The search over any evaluator (the closed loop, or an analytic objective in tests).
FalsifySearch RunFalsifySearch(const FalsifySpace& space, FalsifyMethod method, const FalsifyOptions& options,
                               const CandidateEvaluator& evaluate);

/// A batch interrupted by SIGINT (exit 130).
struct FalsifyInterrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// How the closed loop runs a candidate's road.
struct FalsifyRunOptions {
  /// Threads and progress of every batch (runs and seed are set per batch).
  McOptions batch;
  /// Where vehicle files are looked up (only these folders: the candidate files name the
  /// vehicle, and the worst roads' files must load the same anywhere).
  ReadOptions read;
  /// The folder the candidates' files are named as being in (DIR/worst).
  std::filesystem::path road_folder;
  /// Test only (no scenario key, no command-line option): a controller made optimistic on
  /// purpose, to plant a bad road for the search's tests. When set, the controller's prior
  /// envelope is the road's lower and upper bounds times factor(road) (>= 1), while the
  /// truth is still drawn from the road's own envelope ([truth] of a scenario file).
  std::function<double(const FalsifyRoad&)> test_optimism;
  /// Test only, beside test_optimism: the braking model of every candidate instead of the
  /// scenario files' default, so that a planted flaw keeps the controller it was made for.
  std::optional<controller::BrakingModel> test_braking_model;
};

/// The road's scenario file: `header` (comment lines), the road (one controller.risk), and
/// [monte_carlo] with `runs` and `seed` when runs > 0 (the verification it was checked with).
std::string FalsifyRoadToml(const FalsifyRoad& road, const std::string& stem, const std::string& header,
                            int runs = 0, std::uint64_t seed = 0);
/// The scenario the closed loop runs for the road (read from FalsifyRoadToml, with the
/// test-only optimism applied).
Scenario FalsifyScenario(const FalsifyRoad& road, const std::string& stem, const FalsifyRunOptions& options);
/// The closed-loop evaluator: RunMonteCarlo of FalsifyScenario, scored by ScoreCandidate.
/// Throws FalsifyInterrupted on SIGINT.
CandidateEvaluator ClosedLoopEvaluator(const FalsifyRunOptions& options);

/// A fresh, independent estimate of the road's hit rate with `runs` runs from base seed
/// `seed`: plain Monte Carlo when α runs >= 10 (ten hits expected at the promise), else the
/// cross-entropy importance sampling of fasp rare-event (final stage `runs`, levels of
/// runs / 2). Throws FalsifyInterrupted on SIGINT.
results::FalsifyVerification VerifyHitRate(const FalsifyRoad& road, const std::string& stem, int runs,
                                           std::uint64_t seed, const FalsifyRunOptions& options);

/// The seed of the verification of the worst road of rank `rank` (1, 2, ...): independent of
/// every search batch, below 2^31 (it is written as the road file's monte_carlo.seed).
std::uint64_t VerificationSeed(std::uint64_t seed, int rank);

}  // namespace fasp::sim
