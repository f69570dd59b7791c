// The GP posterior (16) of the Matérn-3/2 kernel (14) in its exact 2-state state-space
// form (Hartikainen & Särkkä 2010): O(n) to condition on n point observations, O(log n)
// per posterior mean / variance query, O(n) per solve with the observation covariance —
// instead of the dense O(n³) factorisation (issue 13: thousands of fleet observations).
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
// runs the same filter and smoother on the data b: with ẑ the smoothed mean at the
// observations, K0 (K0 + R)^{-1} b = ẑ, so (K0 + R)^{-1} b = R^{-1}(b − ẑ).
// Spatially uniform friction (k0 ≡ 1, λ = 0) is one random value: closed forms.
//
// A state prior (closed-loop estimation, issue 17): observations behind x0 may be summarised
// by the Kalman-filtered state N(m0, P0) at x0 (MaternFilter below, O(1) per observation).
// By the Markov property the posterior at s >= x0 given them and the explicit observations
// (all at >= x0) is the smoother above started from N(m0, P0) at x0 instead of N(0, P∞):
// the prior of z beyond x0 becomes mean φ(s)ᵀ m0 and covariance
//   k̃0(s, t) = k0(|s − t|) − φ(s)ᵀ D φ(t),  φ(s) = A(s − x0)ᵀ e1,  D = P∞ − P0,
// a rank-2 correction. Queries before x0 are refused (the summary cannot answer them).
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

inline Sym2 Sub2(const Sym2& a, const Sym2& b) { return {a.a00 - b.a00, a.a01 - b.a01, a.a11 - b.a11}; }
inline Vec2 Mul2(const Sym2& m, const Vec2& v) { return {m.a00 * v.v0 + m.a01 * v.v1, m.a01 * v.v0 + m.a11 * v.v1}; }
/// uᵀ M v.
inline double Quadratic(const Sym2& m, const Vec2& u, const Vec2& v) {
  const Vec2 mv = Mul2(m, v);
  return u.v0 * mv.v0 + u.v1 * mv.v1;
}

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
/// observation, observations in non-decreasing position.
class MaternFilter {
 public:
  explicit MaternFilter(double lambda = 0.0);
  /// z̃ observed at x (>= the last position; else std::invalid_argument) with noise variance r > 0.
  void Add(double x, double data, double noise_variance);
  int count() const { return count_; }
  /// The filtered state at the last observation (inactive before the first).
  StatePrior state() const;

 private:
  double lambda_ = 0.0;
  int count_ = 0;
  double x_ = 0.0;
  Vec2 mean_;
  Sym2 cov_;
};

class MaternSmoother {
 public:
  MaternSmoother() = default;
  /// positions ascending (ties allowed), noise_variance r_i > 0, data z̃_i; lambda = √3/ℓ,
  /// or 0 for the spatially uniform (fully correlated) case. With an active prior, every
  /// position must be >= prior.at_m (std::invalid_argument otherwise).
  MaternSmoother(double lambda, std::vector<double> positions, std::vector<double> noise_variance,
                 std::span<const double> data, const StatePrior& prior = {});
  const StatePrior& prior() const { return prior_; }

  int size() const { return static_cast<int>(x_.size()); }
  /// Posterior mean and variance of z(s) given the data.
  void Query(double s, double* mean, double* variance) const;
  /// (K0 + R)^{-1} b, b of size n (the order of the positions).
  std::vector<double> Solve(std::span<const double> b) const;
  /// (K0 + R)^{-1} z̃ (computed once).
  const std::vector<double>& weights() const { return weights_; }

 private:
  // Smoothed means at the observations for data b (filter and smoother means only; the
  // covariances and gains are data-independent and stored).
  void SmoothedMeans(std::span<const double> b, std::vector<Vec2>* filtered,
                     std::vector<Vec2>* smoothed, Vec2 first_mean = {}) const;

  // The prior state before observation 0's update: mean and covariance predicted to x (the
  // first observation or a query), from the state prior or the stationary prior.
  void PriorAt(double x, Vec2* mean, Sym2* cov) const;

  double lambda_ = 0.0;
  StatePrior prior_;
  std::vector<double> x_, r_;
  // Per observation i: predicted covariance P⁻_i (from i − 1, or P∞ for i = 0), Kalman gain,
  // filtered covariance P_i, smoother gain G_i (to i + 1), smoothed covariance Pˢ_i.
  std::vector<Sym2> pred_cov_, filt_cov_, smooth_cov_;
  std::vector<Vec2> gain_;
  std::vector<double> smoother_gain_;  // 4 per i (row-major 2×2)
  std::vector<Vec2> filt_mean_, smooth_mean_;
  std::vector<double> weights_;
  // Uniform case: posterior precision-weighted sums.
  double uniform_precision_ = 1.0, uniform_mean_ = 0.0;
  double uniform_prior_variance_ = 1.0, uniform_prior_mean_ = 0.0;
};

}  // namespace fasp::gp::internal
