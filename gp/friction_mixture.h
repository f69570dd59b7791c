// A mixture of friction classes (paper §XI-f: the road-surface classifier may be wrong):
// the planning friction is Σ_k p_k GP_k, one Gaussian process per class, so every Gaussian
// quantity of the planner (a friction work (22)-(23), a pointwise friction (37)) becomes a
// mixture of normals
//   P(X < x) = Σ_k p_k Φ((x − m_k)/σ_k).
// Its lower quantiles replace m − z_{1−α} σ in the chance constraints (25)-(26), (32) and the
// stagewise bound (37); the class probabilities p_k are updated from observations by each
// class's marginal likelihood (Bayes' rule over the classes).
#pragma once

#include <span>
#include <vector>

namespace fasp::gp {

/// One class of a mixture of normals: weight p_k (>= 0), mean m_k and standard deviation
/// σ_k (>= 0; 0 is a point mass at m_k).
struct MixtureComponent {
  double weight = 0.0;
  double mean = 0.0;
  double std = 0.0;
};

/// P(X <= x) = Σ_k p_k Φ((x − m_k)/σ_k) / Σ_k p_k (a point mass counts 1 from x >= m_k on).
/// Throws std::invalid_argument for a negative or non-finite weight, a negative std, or
/// weights that sum to 0.
double MixtureCdf(std::span<const MixtureComponent> components, double x);

/// The largest x with MixtureCdf(x) <= p, p in (0, 1), to within `tolerance` (absolute, in
/// the units of x): the returned x has MixtureCdf(x) <= p, and MixtureCdf(x + tolerance) >= p
/// (bracketed between the smallest and largest component quantile, then Newton steps kept in
/// the bracket, bisection when a step leaves it). A mixture with one component of nonzero
/// weight returns that component's m + z_p σ exactly (the paper's stated class).
double MixtureQuantile(std::span<const MixtureComponent> components, double p, double tolerance = 1e-9);

/// Σ_k p_k m_k / Σ_k p_k: the mixture's mean.
double MixtureMean(std::span<const MixtureComponent> components);

/// Bayes' rule over classes: p_k ∝ prior_k exp(log_likelihood_k), normalised to sum 1
/// (computed with the largest log-likelihood subtracted, so no class underflows before the
/// others). Classes of prior 0 stay 0. Throws std::invalid_argument for sizes that differ,
/// a negative prior, a NaN log-likelihood or priors that sum to 0.
std::vector<double> ClassPosterior(std::span<const double> prior, std::span<const double> log_likelihood);

}  // namespace fasp::gp
