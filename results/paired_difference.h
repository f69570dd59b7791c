// Differences between two batches that share their seeds (common random numbers: run k of
// both is seeded MixSeed(seed, k), so the same friction realisation and noise drive run k of
// either). Pairing run k with run k removes the variation the two batches share, so the
// difference is far more precise than the two separate intervals suggest.
//   Hit rates: the paired 2×2 table of outcomes and Tango's asymptotic score interval for
//   the difference of paired proportions (T. Tango, "Equivalence test and confidence
//   interval for the difference in proportions for the paired-sample design", Statistics in
//   Medicine 17:891–908, 1998; recommended by M. W. Fagerland, S. Lydersen, P. Laake,
//   "Recommended tests and confidence intervals for paired binomial proportions",
//   Statistics in Medicine 33:2850–2875, 2014). It is the score (McNemar-type) test
//   inverted: unlike the Wald interval it does not collapse to a point when no pair is
//   discordant, and it stays inside [−1, 1].
//   Means (e.g. impact speeds): the paired t interval on the per-pair differences.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "results/run_record.h"
#include "results/statistics.h"

namespace fasp::results {

/// Paired binary outcomes of n = both + first_only + second_only + neither pairs.
struct PairedCounts {
  std::int64_t both = 0;         // hit in the first batch and in the second
  std::int64_t first_only = 0;   // hit in the first batch only (b)
  std::int64_t second_only = 0;  // hit in the second batch only (c)
  std::int64_t neither = 0;
  std::int64_t n() const { return both + first_only + second_only + neither; }
};

struct Difference {
  double estimate = 0.0;  // first − second
  Interval ci{0.0, 0.0};
  std::int64_t n = 0;  // pairs
};

/// p_first − p_second = (b − c)/n with Tango's score interval at normal quantile z: the set
/// of Δ whose score statistic (b − c − nΔ)/sqrt(n(2 q̃21 + Δ(1 − Δ))) lies in [−z, z], q̃21
/// the maximum-likelihood estimate of the second-only cell's probability under Δ (the
/// positive root of 2n q² + (−b − c + (2n − b + c)Δ) q − cΔ(1 − Δ) = 0). The ends are found
/// by bisection to full double precision. Throws std::invalid_argument for negative
/// counts or n = 0.
Difference PairedProportionDifference(const PairedCounts& counts, double z = kZ95);

/// The score statistic of PairedProportionDifference at Δ (for tests and reports).
double TangoScore(const PairedCounts& counts, double delta);

/// mean(d) with the two-sided `level` Student-t interval mean ± t_{(1+level)/2, n−1} s/√n
/// (s the sample standard deviation of d). Throws std::invalid_argument for fewer than 2
/// differences, a non-finite difference or a level outside (0, 1).
Difference PairedMeanDifference(std::span<const double> differences, double level = 0.95);

/// Student's t quantile t_{p, dof}: the t with P(T <= t) = p, for p in (0, 1) and dof > 0
/// (the CDF from the regularised incomplete beta function, inverted by bisection). Throws
/// std::invalid_argument outside those ranges.
double StudentTQuantile(double p, double dof);

/// Student's t CDF P(T <= t) with dof > 0 degrees of freedom.
double StudentTCdf(double t, double dof);

/// Run k of one batch against run k of another.
struct PairedRuns {
  PairedCounts hits;  // over the pairs in which both runs completed
  /// Impact speed of the first minus the second [m/s], over the pairs in which both hit
  /// with a finite impact speed, in run order.
  std::vector<double> impact_speed_differences_mps;
};

/// Pairs the records of two batches run with the same base seed (so run k has the same
/// per-run seed in both). Failed runs leave their pair out. Throws std::invalid_argument
/// when the batches differ in length, or a pair's run indices or seeds differ (not the
/// same random numbers).
PairedRuns PairRuns(std::span<const RunRecord> first, std::span<const RunRecord> second);

}  // namespace fasp::results
