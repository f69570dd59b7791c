// Wilson score interval and sample quantiles (see statistics.h).
#include "results/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fasp::results {

Interval WilsonInterval(std::int64_t hits, std::int64_t runs, double z) {
  if (runs < 1 || hits < 0 || hits > runs) {
    throw std::invalid_argument("WilsonInterval: need 0 <= hits <= runs and runs >= 1, got hits = " +
                                std::to_string(hits) + ", runs = " + std::to_string(runs));
  }
  const double n = static_cast<double>(runs);
  const double p = static_cast<double>(hits) / n;
  const double z2 = z * z;
  const double centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half = z * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / (1.0 + z2 / n);
  // Exact at the ends: hits = 0 gives lo = 0 and hits = runs gives hi = 1 (the formula
  // leaves a rounding residue of ~1e-17 there for some n).
  return {hits == 0 ? 0.0 : std::max(0.0, centre - half), hits == runs ? 1.0 : std::min(1.0, centre + half)};
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  // The lo-th and (lo+1)-th order statistics without a full sort (a run's jerk series and
  // a batch's solve times, a visible share of an ACC run's CPU): nth_element puts the lo-th in place and
  // everything after it is no smaller, so the next one is their minimum. The same two
  // values as sorted[lo], sorted[hi], hence the same result.
  const double h = (values.size() - 1) * q;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(values.size() - 1, lo + 1);
  const auto at_lo = values.begin() + static_cast<std::ptrdiff_t>(lo);
  std::nth_element(values.begin(), at_lo, values.end());
  const double v_lo = *at_lo;
  const double v_hi = hi == lo ? v_lo : *std::min_element(at_lo + 1, values.end());
  return v_lo + (h - lo) * (v_hi - v_lo);
}

ProbabilityEstimate WeightedProbabilityEstimate(std::span<const double> log_weights,
                                                const std::vector<bool>& event, double z) {
  ProbabilityEstimate e;
  const std::size_t n = log_weights.size();
  if (n == 0) return e;
  if (event.size() != n)
    throw std::invalid_argument("WeightedProbabilityEstimate: weights and events differ in length");
  double sum = 0.0, sum_sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!event[i]) continue;
    const double w = std::exp(log_weights[i]);
    sum += w;
    sum_sq += w * w;
    ++e.hits;
  }
  const double dn = static_cast<double>(n);
  e.p = sum / dn;
  const double var = n > 1 ? std::max(0.0, (sum_sq / dn - e.p * e.p) * dn / (dn - 1.0)) : 0.0;
  const double half = z * std::sqrt(var / dn);
  e.lo = std::max(0.0, e.p - half);
  e.hi = e.p + half;
  if (e.p > 0.0) e.relative_error = half / e.p;
  e.effective_sample_size = sum_sq > 0.0 ? sum * sum / sum_sq : 0.0;
  return e;
}

ProbabilityEstimate BinomialProbabilityEstimate(std::int64_t hits, std::int64_t runs, double z) {
  ProbabilityEstimate e;
  if (runs <= 0) return e;
  e.hits = hits;
  e.p = static_cast<double>(hits) / static_cast<double>(runs);
  const Interval ci = WilsonInterval(hits, runs, z);
  e.lo = ci.lo;
  e.hi = ci.hi;
  if (e.p > 0.0) e.relative_error = 0.5 * (ci.hi - ci.lo) / e.p;
  e.effective_sample_size = static_cast<double>(hits);
  return e;
}

}  // namespace fasp::results
