// The statistics every results reader and writer shares: the Wilson score interval of a
// hit rate and the sample quantile. (The paper's §IX quotes σ_MC = sqrt(p(1−p)/N); the
// Wilson interval is the better-behaved version of the same idea near 0 and 1.)
#pragma once

#include <cstdint>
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

/// Linear-interpolated quantile (type 7) of `values` (copied; partially ordered, not
/// sorted); NaN when empty.
double Quantile(std::vector<double> values, double q);

}  // namespace fasp::results
