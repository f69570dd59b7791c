// Rare-event estimation of a run's hit probability: importance sampling of the truth's
// standard normal inputs with a proposal fitted by the cross-entropy method.
//
// Every random input of the road is a standard normal (gp::TruthInnovationCount: one ξ on a
// spatially uniform road, the Matérn-3/2 state-space innovations otherwise). The proposal
// shifts their mean inside a low-dimensional subspace D = [d_1 … d_K] whose columns are the
// gradients, orthonormalised, of the friction work over K consecutive windows of the
// stretch where the stop happens (the quantity the chance constraint (25) prices), and
// keeps a defensive share λ of nominal draws:
//     q(z) = (1 − λ) N(z; D t, I) + λ N(z; 0, I),   w(z) = p(z) / q(z) <= 1/λ.
// The other random streams of a run (sensors, fleet reports) are not biased, so their
// likelihood ratio is 1. The cross-entropy method (Rubinstein & Kroese 2004; the mean-shift
// form used for Gaussian inputs by Zhao et al., "Accelerated evaluation of automated
// vehicles", 2017) lowers a level γ_j (the ρ-quantile of the stage's margins) stage by
// stage and moves t to the weighted mean of the elite runs' projections Dᵀz; once ρN runs of
// a level hit, t is fitted to the hits and a fresh final stage gives the unbiased estimate
// p̂ = (1/N) Σ w_i 1{hit_i} and its CLT interval. Subset simulation would avoid choosing a subspace, but its
// Markov chains make the runs of a level sequential (no longer a batch of independent runs), and its
// intervals need the chains' correlation; with the road's work functionals the hit is close to a half-space
// in z, where a mean shift is near optimal.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "gp/friction_field.h"
#include "gp/friction_sampler.h"
#include "results/rare_event_file.h"
#include "results/statistics.h"
#include "sim/run/truth_innovations.h"

namespace fasp::sim {

struct Scenario;
struct McOptions;

/// Orthonormalised gradients of g∫μ over `windows` equal windows of [from_m, to_m] with
/// respect to the innovations (Gram–Schmidt; a column that is numerically dependent on the
/// previous ones is dropped). A spatially uniform road has the single column [1].
std::vector<std::vector<double>> WorkWindowBasis(const TruthGrid& truth, double from_m, double to_m,
                                                 int windows);

/// Where the stop is decided: AEB [braking_start_m, stop_at_m]; ACC from the ego's
/// expected position when the lead starts braking (lead_brake_at − initial gap) to the
/// lead's stopping point at the prior mean friction there, plus the standstill gap.
std::pair<double, double> CriticalStretch(const Scenario& scenario);

/// One run of a stage, as the estimator needs it.
struct StageSample {
  bool ok = true;  // false: the run failed (left out, as in fasp mc)
  bool hit = false;
  bool friction_event = false;
  double margin_J_per_kg = 0.0;  // > 0 safe, <= 0 hit (RunMetrics::margin_J_per_kg)
};

/// Runs `runs` runs, run i with seed MixSeed(stage_seed, i) and innovations
/// proposal.Draw(count, that seed), and returns them in run order (on every MPI rank).
using StageRunner =
    std::function<std::vector<StageSample>(std::uint64_t stage_seed, int runs, const InnovationProposal&)>;

enum class RareEventMethod { kCrossEntropy, kMonteCarlo };
/// "ce-is", "mc".
const char* ToString(RareEventMethod method);
std::optional<RareEventMethod> ParseRareEventMethod(std::string_view text);
/// The names, for the command line's check.
std::vector<std::string> RareEventMethodNames();

struct RareEventOptions {
  RareEventMethod method = RareEventMethod::kCrossEntropy;
  /// Runs of the final (estimating) stage; every run under kMonteCarlo. >= 1.
  int runs = 4000;
  /// Runs per cross-entropy level. >= 10.
  int level_runs = 1000;
  /// ρ, the elite share of a level. In (0, 0.5].
  double elite_fraction = 0.1;
  /// Most cross-entropy levels before the search is given up. >= 1.
  int max_levels = 20;
  /// K, the windows of the critical stretch (subspace dimension). In [1, 16].
  int windows = 3;
  /// λ, the defensive share of nominal draws in the final stage. In [0, 1).
  double defensive = 0.05;
  std::uint64_t seed = 1;
  /// Throws std::invalid_argument naming the field, its value and the allowed range.
  void Validate() const;
};

using results::ProbabilityEstimate;

struct CeLevel {
  double level_J_per_kg = 0.0;  // γ_j
  int runs = 0, elite = 0, hits = 0;
  std::vector<double> shift_after;  // t_{j+1}
};

struct RareEventResult {
  RareEventMethod method = RareEventMethod::kCrossEntropy;
  ProbabilityEstimate hit;
  ProbabilityEstimate friction_hit, controller_hit, friction_event;
  int runs_total = 0, runs_final = 0, runs_failed = 0;
  std::vector<CeLevel> levels;
  InnovationProposal proposal;  // of the final stage
  /// false: no level reached ρN hits (the final stage then used the last shift; its estimate
  /// is still unbiased, but "not resolved").
  bool converged = true;
};

/// The estimator over any stage runner (the closed loop, or an idealised event in tests).
RareEventResult EstimateRareEvent(const RareEventOptions& options, std::size_t innovation_count,
                                  const std::vector<std::vector<double>>& basis,
                                  const StageRunner& run_stage);

/// A batch that SIGINT interrupted (exit 130).
struct RareEventInterrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The closed-loop estimate of a scenario's hit probability: every stage a Monte Carlo
/// batch (RunMonteCarlo with McOptions::proposal: threads and MPI ranks, deterministic in
/// run order) over the scenario's runs; `batch` gives jobs and progress. Throws
/// std::invalid_argument for bad options, RareEventInterrupted on SIGINT.
struct RareEventRun {
  RareEventResult result;
  results::RareEventSummary summary;
  std::vector<results::RareEventRow> rows;
};
RareEventRun RunRareEvent(const Scenario& scenario, const RareEventOptions& options, const McOptions& batch);

}  // namespace fasp::sim
