// The GP posterior (16) of the Matérn-3/2 kernel (14) in its exact 2-state state-space
// form (Hartikainen & Särkkä 2010): O(n) to condition on n point observations, O(log n)
// per posterior mean / variance query, O(n) per solve with the observation covariance —
// instead of the dense O(n³) factorisation, so that thousands of fleet observations stay cheap.
//
// The planning prior is k(s, s') = a(s) a(s') k0(|s − s'|), so z(s) = (μ(s) − m(s)) / a(s)
// is a stationary unit-variance Matérn-3/2 process with state x = [z, z']:
//   dx/ds = F x + L w,  F = [[0, 1], [−λ², −2λ]],  P∞ = diag(1, λ²),  λ = √3/ℓ,
//   x(s + Δ) = A(Δ) x(s) + q,  A(Δ) = e^{−λΔ} [[1 + λΔ, Δ], [−λ²Δ, 1 − λΔ]],
//   q ~ N(0, Q(Δ)),  Q(Δ) = P∞ − A(Δ) P∞ A(Δ)ᵀ.
// An observation y_i = μ(x_i) + e_i, e_i ~ N(0, σ_i²), is z̃_i = (y_i − m(x_i)) / a(x_i) =
// z(x_i) + ẽ_i with variance r_i = σ_i² / a(x_i)². A Kalman filter over the sorted
// positions and a Rauch–Tung–Striebel smoother give the posterior state at every
// observation; a query between two observations is the filtered prediction from the left
// one smoothed with the right one (no data lie between them). Solve(b) = (K0 + R)^{-1} b
// runs the same filter on the data b (Numerics below).
// Spatially uniform friction (k0 ≡ 1, λ = 0) is one random value: closed forms.
//
// A state prior (closed-loop estimation): observations behind x0 may be summarised
// by the Kalman-filtered state N(m0, P0) at x0 (MaternFilter below, O(1) per observation).
// By the Markov property the posterior at s >= x0 given them and the explicit observations
// (all at >= x0) is the smoother above started from N(m0, P0) at x0 instead of N(0, P∞):
// the prior of z beyond x0 becomes mean φ(s)ᵀ m0 and covariance
//   k̃0(s, t) = k0(|s − t|) − φ(s)ᵀ D φ(t),  φ(s) = A(s − x0)ᵀ e1,  D = P∞ − P0,
// a rank-2 correction. Queries before x0 are refused (the summary cannot answer them).
// Mean and variance queries start from P0 itself; k̃0 (PlanningPosterior's covariance and
// work in the Matérn case) holds P0 only to an absolute rounding of P∞, so when uniform,
// where every observation is at "the same place" as the state, those use the closed forms.
//
// Numerics: observations with almost no noise (noise_std = 1e-12 is a legal value), several at
// one position and with conflicting values make K0 + R nearly singular, yet the posterior is
// well defined. The forms below keep every covariance positive semidefinite by construction
// and never divide by a noise variance:
//  - Observations at one position (all of them when uniform) are one observation: the
//    precision-weighted mean z̄ = Σ z̃_i/r_i / Σ 1/r_i with r̄ = 1/Σ 1/r_i (the likelihood of
//    z(x) is the same function), so positions are distinct and Δ > 0 between them.
//  - Covariances are carried as LDLᵀ factors (Ldl2: the UD filter of Bierman and Thornton):
//    the measurement of z changes only d0 ← d0 r/(d0 + r), written d0/(1 + d0/r); predictions
//    A P Aᵀ + Q and the smoother's (I − G A) P (I − G A)ᵀ + G Q Gᵀ + G Pˢ Gᵀ are sums of
//    weighted squares re-factored by weighted Gram–Schmidt (WeightedGram), so d0, d1 >= 0.
//  - The weights (K0 + R)^{-1} b come from the Bryson–Frazier adjoint recursion over the
//    innovations v_i / s_i (s_i = predicted variance + r_i), not from R^{-1}(b − ẑ), whose
//    difference of nearly equal numbers is divided by a tiny r_i; means between observations
//    are the prediction from the left plus its covariance times the adjoint.
// A normalised noise variance below kMinNoiseVariance = 1e-200 (a noise_std below 1e-100 of
// the amplitude, whose square may underflow to 0) is taken as that value
// (NormalisedNoiseVariance): against the prior variance 1 the observation is exact to the
// last bit either way, and the floor keeps the weights, of order 1/r, far inside the double
// range; only the relative weight of two such observations at one position is lost (they
// count equally).
#pragma once

#include <span>
#include <vector>

namespace fasp::gp::internal {

struct Vec2 {
  double v0 = 0.0, v1 = 0.0;
};
struct Sym2 {  // symmetric 2×2
  double a00 = 0.0, a01 = 0.0, a11 = 0.0;
};
/// LDLᵀ factor of a positive semidefinite 2×2 matrix, P = L diag(d0, d1) Lᵀ with
/// L = [[1, 0], [l, 1]]: p00 = d0, p01 = l d0, p11 = l² d0 + d1; d0, d1 >= 0.
struct Ldl2 {
  double d0 = 0.0, l = 0.0, d1 = 0.0;
};

inline Sym2 Sub2(const Sym2& a, const Sym2& b) {
  return {a.a00 - b.a00, a.a01 - b.a01, a.a11 - b.a11};
}
inline Vec2 Mul2(const Sym2& m, const Vec2& v) {
  return {m.a00 * v.v0 + m.a01 * v.v1, m.a01 * v.v0 + m.a11 * v.v1};
}
/// uᵀ M v.
inline double Quadratic(const Sym2& m, const Vec2& u, const Vec2& v) {
  const Vec2 mv = Mul2(m, v);
  return u.v0 * mv.v0 + u.v1 * mv.v1;
}
/// The matrix of an LDLᵀ factor.
Sym2 ToSym(const Ldl2& f);
/// The LDLᵀ factor of a symmetric matrix that is positive semidefinite up to rounding
/// (a00 >= 0): the Schur complement d1 is clamped at 0.
Ldl2 FactorPsd(const Sym2& p);

/// Smallest normalised noise variance (file comment).
inline constexpr double kMinNoiseVariance = 1e-200;
/// (noise_std / amplitude)², at least kMinNoiseVariance (file comment).
double NormalisedNoiseVariance(double noise_std, double amplitude);

/// The normalised state N(mean, cov) at at_m given the observations summarised in it.
/// Uniform case (λ = 0): only v0 / a00 are used (z' ≡ 0).
struct StatePrior {
  bool active = false;
  double at_m = 0.0;
  Vec2 mean;
  Sym2 cov;
};

/// First row of A(Δ) as a vector: φ with z(x0 + Δ) = φᵀ x(x0) + noise.
Vec2 TransitionRow(double lambda, double delta);
/// P∞ of the normalised state: diag(1, λ²).
Sym2 StationaryCovariance(double lambda);

/// Incremental Kalman filter of the normalised Matérn-3/2 state along s: O(1) per
/// observation, observations in non-decreasing position. The covariance is an LDLᵀ factor
/// (file comment), so the state stays positive semidefinite whatever the noise.
class MaternFilter {
 public:
  explicit MaternFilter(double lambda = 0.0);
  /// z̃ observed at x (>= the last position; else std::invalid_argument) with noise variance
  /// r > 0 (+inf: no information).
  void Add(double x, double data, double noise_variance);
  int count() const { return count_; }
  /// The filtered state at the last observation (inactive before the first).
  StatePrior state() const;
  /// log p(z̃_1, …, z̃_n) of the data so far under the prior of the normalised field: the sum of
  /// the innovations' log densities, −½ Σ (log 2π s_i + e_i² / s_i), e_i the innovation and
  /// s_i its variance (prediction error decomposition). 0 before the first.
  double log_likelihood() const { return log_likelihood_; }

 private:
  double lambda_ = 0.0;
  double log_likelihood_ = 0.0;
  int count_ = 0;
  double x_ = 0.0;
  Vec2 mean_;
  Ldl2 cov_;
};

class MaternSmoother {
 public:
  MaternSmoother() = default;
  /// positions ascending (ties allowed), noise_variance r_i > 0 (+inf allowed), data z̃_i
  /// finite; lambda = √3/ℓ, or 0 for the spatially uniform (fully correlated) case. With an
  /// active prior, every position must be >= prior.at_m (std::invalid_argument otherwise).
  /// Observations at one position (all when uniform) are merged into one (file comment):
  /// size(), positions(), weights() and Solve() count merged observations.
  MaternSmoother(double lambda, std::vector<double> positions, std::vector<double> noise_variance,
                 std::span<const double> data, const StatePrior& prior = {});
  const StatePrior& prior() const { return prior_; }

  /// Number of merged observations.
  int size() const { return static_cast<int>(x_.size()); }
  /// Their positions, strictly ascending (uniform: the first position of all).
  const std::vector<double>& positions() const { return x_; }
  /// Posterior mean and variance of z(s) given the data.
  void Query(double s, double* mean, double* variance) const;
  /// (K0 + R)^{-1} b over the merged observations, b of size size(): for the observations
  /// themselves, with b equal at one position, the sum of their entries at that position.
  std::vector<double> Solve(std::span<const double> b) const;
  /// (K0 + R)^{-1} (z̃ − prior mean), merged like Solve (computed once).
  const std::vector<double>& weights() const { return weights_; }

 private:
  // Forward innovations and backward adjoint for data b with the prior mean first_mean at
  // the first observation: alpha = (K0 + R)^{-1}(b − prior mean); optionally the filtered
  // means and the adjoints λ_i (smoothed mean = predicted mean + P⁻_i λ_i).
  void Sweep(std::span<const double> b, Vec2 first_mean, std::vector<double>* alpha,
             std::vector<Vec2>* filtered, std::vector<Vec2>* adjoint) const;

  // The prior state before observation 0's update: mean and covariance predicted to x (the
  // first observation or a query), from the state prior or the stationary prior.
  void PriorAt(double x, Vec2* mean, Ldl2* cov) const;

  double lambda_ = 0.0;
  StatePrior prior_;
  std::vector<double> x_, r_;  // merged observations
  // Per merged observation i: predicted covariance P⁻_i, its innovation variance s_i, Kalman
  // gain, filtered covariance P_i, smoothed covariance Pˢ_i; to i + 1: the transition A
  // (4 per i, row-major) and the process noise Q.
  std::vector<Ldl2> pred_cov_, filt_cov_, smooth_cov_, noise_cov_;
  std::vector<double> innovation_variance_;
  std::vector<Vec2> gain_;
  std::vector<double> transition_;
  std::vector<Vec2> filt_mean_, adjoint_;
  std::vector<double> weights_;
  // Uniform case: the prior N(mean, variance) of the one value, the merged observation less
  // the prior mean and its innovation variance (prior variance + r̄); the posterior mean is
  // the prior mean plus the gain (in [0, 1]) times the former.
  double uniform_prior_variance_ = 1.0, uniform_prior_mean_ = 0.0, uniform_innovation_variance_ = 0.0;
  double merged_data_ = 0.0;
};

}  // namespace fasp::gp::internal
