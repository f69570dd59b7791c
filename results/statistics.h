// The statistics every results reader and writer shares: the Wilson score interval of a
// hit rate and the sample quantile. (The paper's §IX quotes σ_MC = sqrt(p(1−p)/N); the
// Wilson interval is the better-behaved version of the same idea near 0 and 1.)
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace fasp::results {

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  bool operator==(const Interval&) const = default;
};

/// z_{0.975} = Φ^{-1}(0.975), the two-sided 95 % normal quantile: the double that
/// gp::NormalQuantile(0.975) returns (0x1.f5c0331eeff82p+0, 2 ulp below the nearest double
/// of 1.95996398454005424), which summary.json has always been computed with.
inline constexpr double kZ95 = 1.9599639845400536;

/// Wilson score interval for `hits` successes in `runs` trials at normal quantile z:
/// centre (p̂ + z²/2n)/(1 + z²/n), half-width z/(1 + z²/n)·sqrt(p̂(1−p̂)/n + z²/4n²).
/// Throws std::invalid_argument unless 0 <= hits <= runs and runs >= 1.
Interval WilsonInterval(std::int64_t hits, std::int64_t runs, double z = kZ95);

/// An estimate of a probability and its 95 % interval.
struct ProbabilityEstimate {
  double p = 0.0;
  double lo = 0.0, hi = 0.0;
  /// Half-width / p; none when p = 0 (nothing resolved).
  std::optional<double> relative_error;
  /// Kish's effective sample size of the event's weights, (Σ w 1)² / Σ (w 1)² (the hit
  /// count when every weight is 1).
  double effective_sample_size = 0.0;
  /// Runs in which the event happened.
  std::int64_t hits = 0;
};
/// Importance sampling: p̂ = (1/N) Σ w_i 1{event_i} with w_i = exp(log_weights[i]); the
/// interval p̂ ± z s/√N from the sample standard deviation s of w 1{event} (clipped at 0).
ProbabilityEstimate WeightedProbabilityEstimate(std::span<const double> log_weights,
                                                const std::vector<bool>& event, double z = kZ95);
/// Plain Monte Carlo: the hit fraction and its Wilson interval.
ProbabilityEstimate BinomialProbabilityEstimate(std::int64_t hits, std::int64_t runs, double z = kZ95);

/// Linear-interpolated quantile (type 7) of `values` (copied; partially ordered, not
/// sorted); NaN when empty.
double Quantile(std::vector<double> values, double q);

}  // namespace fasp::results
