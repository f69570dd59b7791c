// Paired differences of hit rates and means (see paired_difference.h).
#include "results/paired_difference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fasp::results {
namespace {

/// The continued fraction of the regularised incomplete beta function I_x(a, b), evaluated
/// by the modified Lentz method; converges fast for x < (a + 1)/(a + b + 2).
double BetaContinuedFraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  auto guard = [](double v) { return std::fabs(v) < kTiny ? kTiny : v; };
  double c = 1.0;
  double d = 1.0 / guard(1.0 - (a + b) * x / (a + 1.0));
  double h = d;
  for (int m = 1; m <= 10000; ++m) {
    const double m2 = 2.0 * m;
    // Even step: m (b − m) x / ((a + 2m − 1)(a + 2m)).
    double coefficient = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 / guard(1.0 + coefficient * d);
    c = guard(1.0 + coefficient / c);
    h *= d * c;
    // Odd step: −(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1)).
    coefficient = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 / guard(1.0 + coefficient * d);
    c = guard(1.0 + coefficient / c);
    const double step = d * c;
    h *= step;
    if (std::fabs(step - 1.0) < 1e-16) break;
  }
  return h;
}

/// I_x(a, b) for a, b > 0 and x in [0, 1].
double RegularizedIncompleteBeta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  if (x < (a + 1.0) / (a + b + 2.0)) return std::exp(log_front) * BetaContinuedFraction(a, b, x) / a;
  return 1.0 - std::exp(log_front) * BetaContinuedFraction(b, a, 1.0 - x) / b;
}

void CheckCounts(const PairedCounts& k) {
  if (k.both < 0 || k.first_only < 0 || k.second_only < 0 || k.neither < 0 || k.n() == 0) {
    throw std::invalid_argument(
        "PairedProportionDifference: counts must be >= 0 with at least one pair, got " +
        std::to_string(k.both) + ", " + std::to_string(k.first_only) + ", " + std::to_string(k.second_only) +
        ", " + std::to_string(k.neither));
  }
}

}  // namespace

double TangoScore(const PairedCounts& counts, double delta) {
  CheckCounts(counts);
  const double n = static_cast<double>(counts.n());
  const double b = static_cast<double>(counts.first_only);
  const double c = static_cast<double>(counts.second_only);
  // Restricted maximum-likelihood estimate of the second-only probability under Δ.
  const double qa = 2.0 * n;
  const double qb = -b - c + (2.0 * n - b + c) * delta;
  const double qc = -c * delta * (1.0 - delta);
  const double q21 = (std::sqrt(std::max(0.0, qb * qb - 4.0 * qa * qc)) - qb) / (2.0 * qa);
  const double variance = n * (2.0 * q21 + delta * (1.0 - delta));
  const double numerator = b - c - n * delta;
  if (variance > 0.0) return numerator / std::sqrt(variance);
  if (numerator == 0.0) return 0.0;
  return numerator > 0.0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
}

Difference PairedProportionDifference(const PairedCounts& counts, double z) {
  CheckCounts(counts);
  if (!(z > 0.0) || !std::isfinite(z)) {
    throw std::invalid_argument("PairedProportionDifference: z must be finite and > 0, got " +
                                std::to_string(z));
  }
  Difference out;
  out.n = counts.n();
  out.estimate = static_cast<double>(counts.first_only - counts.second_only) / static_cast<double>(out.n);
  // The score decreases in Δ: the lower end is where it falls to z (left of the estimate),
  // the upper end where it falls to −z. Bisection until the bracket no longer shrinks.
  auto solve = [&](double lo, double hi, double target) {
    for (int i = 0; i < 2000; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      (TangoScore(counts, mid) > target ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  out.ci.lo = out.estimate <= -1.0 ? -1.0 : solve(-1.0, out.estimate, z);
  out.ci.hi = out.estimate >= 1.0 ? 1.0 : solve(out.estimate, 1.0, -z);
  return out;
}

double StudentTCdf(double t, double dof) {
  if (!(dof > 0.0)) throw std::invalid_argument("StudentTCdf: dof must be > 0, got " + std::to_string(dof));
  if (std::isnan(t)) return t;
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  // P(|T| > |t|) = I_{ν/(ν + t²)}(ν/2, 1/2).
  const double tail = 0.5 * RegularizedIncompleteBeta(0.5 * dof, 0.5, dof / (dof + t * t));
  return t > 0.0 ? 1.0 - tail : tail;
}

double StudentTQuantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0))
    throw std::invalid_argument("StudentTQuantile: p must be in (0, 1), got " + std::to_string(p));
  if (!(dof > 0.0) || !std::isfinite(dof)) {
    throw std::invalid_argument("StudentTQuantile: dof must be finite and > 0, got " + std::to_string(dof));
  }
  if (p == 0.5) return 0.0;
  if (p < 0.5) return -StudentTQuantile(1.0 - p, dof);
  // The upper tail from its own side (1 − CDF loses digits as p → 1).
  const double tail = 1.0 - p;
  auto upper_tail = [&](double t) {
    return 0.5 * RegularizedIncompleteBeta(0.5 * dof, 0.5, dof / (dof + t * t));
  };
  double lo = 0.0, hi = 1.0;
  while (upper_tail(hi) > tail) {
    lo = hi;
    hi *= 2.0;
    if (!std::isfinite(hi)) return hi;
  }
  for (int i = 0; i < 2000; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (upper_tail(mid) > tail ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

PairedRuns PairRuns(std::span<const RunRecord> first, std::span<const RunRecord> second) {
  if (first.size() != second.size()) {
    throw std::invalid_argument("PairRuns: the batches have " + std::to_string(first.size()) + " and " +
                                std::to_string(second.size()) + " runs");
  }
  PairedRuns out;
  for (std::size_t i = 0; i < first.size(); ++i) {
    const RunRecord& a = first[i];
    const RunRecord& b = second[i];
    if (a.run_index != b.run_index || a.seed != b.seed) {
      throw std::invalid_argument("PairRuns: record " + std::to_string(i) + " is run " +
                                  std::to_string(a.run_index) + " (seed " + std::to_string(a.seed) +
                                  ") in one batch and run " + std::to_string(b.run_index) + " (seed " +
                                  std::to_string(b.seed) + ") in the other");
    }
    if (a.status != RunStatus::kOk || b.status != RunStatus::kOk) continue;
    const bool ha = a.metrics.hit, hb = b.metrics.hit;
    ++(ha ? (hb ? out.hits.both : out.hits.first_only) : (hb ? out.hits.second_only : out.hits.neither));
    if (ha && hb && std::isfinite(a.metrics.impact_speed_mps) && std::isfinite(b.metrics.impact_speed_mps)) {
      out.impact_speed_differences_mps.push_back(a.metrics.impact_speed_mps - b.metrics.impact_speed_mps);
    }
  }
  return out;
}

Difference PairedMeanDifference(std::span<const double> differences, double level) {
  if (differences.size() < 2) {
    throw std::invalid_argument("PairedMeanDifference: need at least 2 differences, got " +
                                std::to_string(differences.size()));
  }
  if (!(level > 0.0 && level < 1.0)) {
    throw std::invalid_argument("PairedMeanDifference: level must be in (0, 1), got " +
                                std::to_string(level));
  }
  double sum = 0.0;
  for (double d : differences) {
    if (!std::isfinite(d)) throw std::invalid_argument("PairedMeanDifference: a difference is not finite");
    sum += d;
  }
  const double n = static_cast<double>(differences.size());
  const double mean = sum / n;
  double squares = 0.0;
  for (double d : differences) squares += (d - mean) * (d - mean);
  const double half = StudentTQuantile(0.5 * (1.0 + level), n - 1.0) * std::sqrt(squares / (n - 1.0) / n);
  Difference out;
  out.estimate = mean;
  out.ci = {mean - half, mean + half};
  out.n = static_cast<std::int64_t>(differences.size());
  return out;
}

}  // namespace fasp::results
