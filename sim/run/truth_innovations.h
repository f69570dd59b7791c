// The truth's random inputs: the standard normal innovations of a scenario's road (the grid
// they live on) and the importance-sampling proposal that may bias them (sim/studies/rare_event.h).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gp/friction_field.h"
#include "gp/friction_sampler.h"

namespace fasp::sim {

struct Scenario;

/// The Gaussian mixture proposal over the truth's innovations (file comment).
struct InnovationProposal {
  /// Orthonormal columns d_k (each of the innovation count). Empty: the nominal density.
  std::vector<std::vector<double>> basis;
  /// t, one entry per column.
  std::vector<double> shift;
  /// λ, the share of nominal draws, in [0, 1). Ignored while the shift is zero.
  double defensive = 0.0;

  bool shifted() const;
  /// Run `run_seed`'s innovations: the nominal draw gp::DrawInnovations(count, run_seed)
  /// plus D t, unless its own stream (MixSeed(run_seed, "MIXTURE")) picks the nominal part.
  std::vector<double> Draw(std::size_t count, std::uint64_t run_seed) const;
  /// log p(z)/q(z).
  double LogWeight(std::span<const double> z) const;
  /// Dᵀz.
  std::vector<double> Project(std::span<const double> z) const;
};

/// The truth model of a scenario's runs: options (the truth envelope where it differs from
/// the prior) and the grid.
struct TruthGrid {
  gp::FrictionModelOptions options;
  double start_m = 0.0, end_m = 0.0, step_m = 0.5;
  std::size_t innovations() const;
  gp::FrictionProfile Realise(std::span<const double> z) const;
};
TruthGrid TruthGridOf(const Scenario& scenario);
/// The same for a run whose true class is `true_class` (TrueClassOf): 0 is the stated class
/// (the envelope above), 1 + i the alternative i, whose envelope replaces the stated one over
/// the whole road (confidence level, length scale and uniformity kept; observations dropped).
TruthGrid TruthGridOf(const Scenario& scenario, int true_class);

/// The true class of run seed `run_seed` (misclassification, docs/misclassification.md): 0
/// (the stated class) when the scenario has no alternative of nonzero probability; else drawn
/// with the stated class's probability 1 − Σ p_i and the alternatives' p_i from a uniform of
/// its own stream, u = top 53 bits of SplitMix64(MixSeed(run_seed, "CLASS")) · 2^-53, so the
/// road's own draws are those of a scenario without alternatives: class 0 if u < p_0, else
/// the first alternative i with u < p_0 + p_1 + … + p_{i+1}.
int TrueClassOf(const Scenario& scenario, std::uint64_t run_seed);

}  // namespace fasp::sim
