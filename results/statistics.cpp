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
  // a batch's solve times, ~1 % of an ACC run): nth_element puts the lo-th in place and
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

}  // namespace fasp::results
