// Paired differences (results/paired_difference.h) against independent computations:
// Student's t quantile against its closed forms (1, 2 and 3 degrees of freedom) and against a
// Simpson quadrature of the t density; Tango's interval against the defining score equation
// with the restricted maximum-likelihood estimate found by direct maximisation of the
// likelihood (golden-section search, not the quadratic's root), against values of a
// separate implementation, and by its coverage over simulated tables with a fixed seed; the
// paired t interval by hand and by coverage.
#include "results/paired_difference.h"

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

using namespace fasp::results;

namespace {

constexpr double kPi = 3.141592653589793;

/// ∫_0^q of the t density with `dof` degrees of freedom, composite Simpson on 20,000 panels.
double TDensityIntegral(double q, double dof) {
  const double c = std::exp(std::lgamma(0.5 * (dof + 1.0)) - std::lgamma(0.5 * dof)) / std::sqrt(dof * kPi);
  auto f = [&](double t) { return c * std::pow(1.0 + t * t / dof, -0.5 * (dof + 1.0)); };
  const int n = 20000;
  const double h = q / n;
  double s = f(0.0) + f(q);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f(i * h);
  return s * h / 3.0;
}

/// The restricted MLE of the second-only cell probability q21 under Δ = q12 − q21, by
/// golden-section maximisation of b log(q21 + Δ) + c log q21 + (n − b − c) log(1 − 2 q21 − Δ)
/// over its feasible range (the concordant cells are pooled: the likelihood depends on them
/// only through their sum).
double RestrictedMle(const PairedCounts& k, double delta) {
  const double b = static_cast<double>(k.first_only), c = static_cast<double>(k.second_only);
  const double rest = static_cast<double>(k.both + k.neither);
  auto loglik = [&](double q) {
    double l = 0.0;
    if (b > 0) l += b * std::log(q + delta);
    if (c > 0) l += c * std::log(q);
    if (rest > 0) l += rest * std::log(1.0 - 2.0 * q - delta);
    return l;
  };
  double lo = std::max(0.0, -delta), hi = 0.5 * (1.0 - delta);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < 200; ++i) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    if (loglik(x1) < loglik(x2))
      lo = x1;
    else
      hi = x2;
  }
  return 0.5 * (lo + hi);
}

double IndependentScore(const PairedCounts& k, double delta) {
  const double n = static_cast<double>(k.n());
  const double q21 = RestrictedMle(k, delta);
  return (static_cast<double>(k.first_only - k.second_only) - n * delta) /
         std::sqrt(n * (2.0 * q21 + delta * (1.0 - delta)));
}

PairedCounts Draw(std::mt19937_64& rng, int n, double p_both, double p_first, double p_second) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PairedCounts k;
  for (int i = 0; i < n; ++i) {
    const double x = u(rng);
    if (x < p_both)
      ++k.both;
    else if (x < p_both + p_first)
      ++k.first_only;
    else if (x < p_both + p_first + p_second)
      ++k.second_only;
    else
      ++k.neither;
  }
  return k;
}

}  // namespace

TEST_CASE(
    "Student t quantile: closed forms at 1, 2 and 3 degrees of freedom, the density's integral elsewhere") {
  for (double p : {0.6, 0.9, 0.975, 0.995}) {
    INFO("p = " << p);
    CHECK(StudentTQuantile(p, 1.0) == Approx(std::tan(kPi * (p - 0.5))).epsilon(1e-12));
    CHECK(StudentTQuantile(p, 2.0) ==
          Approx((2.0 * p - 1.0) / std::sqrt(2.0 * p * (1.0 - p))).epsilon(1e-12));
    // 3 degrees of freedom: F(t) = 1/2 + (t / (√3 (1 + t²/3)) + atan(t / √3)) / π.
    const double t3 = StudentTQuantile(p, 3.0);
    CHECK(0.5 + (t3 / (std::sqrt(3.0) * (1.0 + t3 * t3 / 3.0)) + std::atan(t3 / std::sqrt(3.0))) / kPi ==
          Approx(p).margin(1e-14));
    CHECK(StudentTQuantile(1.0 - p, 7.0) == -StudentTQuantile(p, 7.0));
    for (double dof : {3.0, 5.0, 10.0, 39.0, 119.0}) {
      INFO("dof = " << dof);
      const double q = StudentTQuantile(p, dof);
      CHECK(TDensityIntegral(q, dof) == Approx(p - 0.5).margin(1e-10));
      CHECK(StudentTCdf(q, dof) == Approx(p).margin(1e-13));
    }
  }
  // Many degrees of freedom: the normal quantile, to the first-order term z(1 + z²)/(4ν).
  const double nu = 1e6;
  CHECK(StudentTQuantile(0.975, nu) == Approx(kZ95 + kZ95 * (1.0 + kZ95 * kZ95) / (4.0 * nu)).margin(1e-9));
  CHECK(StudentTQuantile(0.5, 4.0) == 0.0);
  CHECK_THROWS_AS(StudentTQuantile(1.0, 4.0), std::invalid_argument);
  CHECK_THROWS_AS(StudentTQuantile(0.9, 0.0), std::invalid_argument);
}

TEST_CASE(
    "Tango's paired interval: the ends solve the score equation with the likelihood maximised directly") {
  const std::vector<PairedCounts> tables = {{20, 40, 20, 80}, {0, 0, 4, 36}, {4, 0, 0, 36}, {1, 1, 7, 12},
                                            {59, 6, 16, 80},  {3, 1, 0, 36}, {0, 5, 0, 0}};
  for (const PairedCounts& k : tables) {
    INFO("table " << k.both << " " << k.first_only << " " << k.second_only << " " << k.neither);
    const Difference d = PairedProportionDifference(k);
    CHECK(d.n == k.n());
    CHECK(d.estimate == static_cast<double>(k.first_only - k.second_only) / static_cast<double>(k.n()));
    CHECK(d.ci.lo <= d.estimate);
    CHECK(d.ci.hi >= d.estimate);
    CHECK(d.ci.lo >= -1.0);
    CHECK(d.ci.hi <= 1.0);
    if (d.ci.lo > -1.0) CHECK(IndependentScore(k, d.ci.lo) == Approx(kZ95).margin(1e-6));
    if (d.ci.hi < 1.0) CHECK(IndependentScore(k, d.ci.hi) == Approx(-kZ95).margin(1e-6));
    // The closed-form restricted MLE agrees with the direct maximisation inside the interval.
    const double mid = 0.5 * (d.ci.lo + d.ci.hi);
    CHECK(TangoScore(k, mid) == Approx(IndependentScore(k, mid)).margin(1e-6));
    // Swapping the batches negates the interval.
    const Difference s = PairedProportionDifference({k.both, k.second_only, k.first_only, k.neither});
    CHECK(s.ci.lo == Approx(-d.ci.hi).margin(1e-15));
    CHECK(s.ci.hi == Approx(-d.ci.lo).margin(1e-15));
  }
  // All discordant pairs one way: the interval reaches 1.
  CHECK(PairedProportionDifference({0, 5, 0, 0}).ci.hi == 1.0);
}

TEST_CASE("Tango's paired interval: values of a separate implementation, no discordant pair is not a point") {
  // A separate implementation (Python: the same score, bisection to 1e-16) gave these.
  struct Case {
    PairedCounts k;
    double lo, hi;
  };
  const std::vector<Case> cases = {
      {{20, 40, 20, 80}, 0.030864533133086715, 0.2180642441668248},
      {{0, 0, 4, 36}, -0.23051775227522298, -0.0036162386829847156},
      {{4, 0, 0, 36}, -0.08762160119728665, 0.08762160119728662},
      {{1, 1, 7, 12}, -0.5172322764213775, -0.026003032480868604},
      {{59, 6, 16, 80}, -0.12402343246406816, -0.005433395731677086},
  };
  for (const Case& c : cases) {
    const Difference d = PairedProportionDifference(c.k);
    CHECK(d.ci.lo == Approx(c.lo).margin(1e-12));
    CHECK(d.ci.hi == Approx(c.hi).margin(1e-12));
  }
  // b = c = 0 (every pair agrees): an interval of non-zero width, symmetric about 0, that
  // narrows as pairs are added.
  const Difference d40 = PairedProportionDifference({4, 0, 0, 36});
  const Difference d120 = PairedProportionDifference({12, 0, 0, 108});
  CHECK(d40.ci.hi > 0.05);
  CHECK(d40.ci.lo == Approx(-d40.ci.hi).margin(1e-15));
  CHECK(d120.ci.hi < d40.ci.hi);
  CHECK_THROWS_AS(PairedProportionDifference({0, 0, 0, 0}), std::invalid_argument);
  CHECK_THROWS_AS(PairedProportionDifference({1, -1, 0, 3}), std::invalid_argument);
}

TEST_CASE("Tango's paired interval covers the true difference at about its level (fixed-seed simulation)") {
  std::mt19937_64 rng(20240611);
  struct Model {
    double both, first, second;  // cell probabilities; neither = the rest
    int n;
    double lo, hi;  // accepted coverage
  };
  // A balanced table and two like the sensitivity points: rare hits, discordance mostly or
  // entirely one way (the interval is then conservative, never anti-conservative).
  const std::vector<Model> models = {{0.3, 0.1, 0.1, 40, 0.93, 0.97},
                                     {0.05, 0.02, 0.06, 120, 0.93, 0.975},
                                     {0.08, 0.0, 0.02, 120, 0.95, 1.0}};
  const int reps = 2000;
  for (const Model& m : models) {
    INFO("model " << m.both << " " << m.first << " " << m.second << ", n " << m.n);
    const double truth = m.first - m.second;
    int covered = 0;
    for (int r = 0; r < reps; ++r) {
      const Difference d = PairedProportionDifference(Draw(rng, m.n, m.both, m.first, m.second));
      if (d.ci.lo <= truth && truth <= d.ci.hi) ++covered;
    }
    const double coverage = static_cast<double>(covered) / reps;
    CHECK(coverage >= m.lo);
    CHECK(coverage <= m.hi);
  }
}

TEST_CASE("paired t interval: by hand, and its coverage for normal differences") {
  const std::vector<double> d = {1.0, 2.0, 3.0, 4.0};
  const Difference r = PairedMeanDifference(d);
  // mean 2.5, s = sqrt(5/3), t_{0.975, 3} = 3.182446305283706 (the root of the closed-form
  // CDF of 3 degrees of freedom), half-width t s / sqrt(4).
  CHECK(r.estimate == 2.5);
  CHECK(r.n == 4);
  CHECK(r.ci.lo == Approx(2.5 - 2.0542602567605197).epsilon(1e-12));
  CHECK(r.ci.hi == Approx(2.5 + 2.0542602567605197).epsilon(1e-12));
  CHECK(StudentTQuantile(0.975, 3.0) == Approx(3.182446305283706).epsilon(1e-13));

  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.3, 1.0);
  int covered = 0;
  const int reps = 4000;
  for (int i = 0; i < reps; ++i) {
    std::vector<double> x(5);
    for (double& v : x) v = normal(rng);
    const Difference m = PairedMeanDifference(x);
    if (m.ci.lo <= 0.3 && 0.3 <= m.ci.hi) ++covered;
  }
  CHECK(static_cast<double>(covered) / reps == Approx(0.95).margin(0.012));
  CHECK_THROWS_AS(PairedMeanDifference(std::vector<double>{1.0}), std::invalid_argument);
  CHECK_THROWS_AS(PairedMeanDifference(std::vector<double>{1.0, NAN}), std::invalid_argument);
}

TEST_CASE("PairRuns: run k against run k, failed runs left out, impact speeds where both hit") {
  auto rec = [](int k, bool hit, double impact, RunStatus status = RunStatus::kOk) {
    RunRecord r;
    r.run_index = k;
    r.seed = 1000 + static_cast<std::uint64_t>(k);
    r.metrics.hit = hit;
    r.metrics.impact_speed_mps = hit ? impact : NAN;
    r.status = status;
    return r;
  };
  const std::vector<RunRecord> a = {rec(0, true, 5.0), rec(1, true, 4.0),
                                    rec(2, false, 0),  rec(3, false, 0),
                                    rec(4, true, 3.0), rec(5, true, 2.0, RunStatus::kFailed)};
  const std::vector<RunRecord> b = {rec(0, true, 6.5), rec(1, false, 0),  rec(2, true, 1.0),
                                    rec(3, false, 0),  rec(4, true, 2.0), rec(5, true, 2.0)};
  const PairedRuns p = PairRuns(a, b);
  CHECK(p.hits.both == 2);         // runs 0 and 4
  CHECK(p.hits.first_only == 1);   // run 1
  CHECK(p.hits.second_only == 1);  // run 2
  CHECK(p.hits.neither == 1);      // run 3; run 5 failed in the first batch
  REQUIRE(p.impact_speed_differences_mps.size() == 2);
  CHECK(p.impact_speed_differences_mps[0] == -1.5);
  CHECK(p.impact_speed_differences_mps[1] == 1.0);
  // Not the same runs: refused.
  std::vector<RunRecord> shifted = b;
  shifted[3].seed += 1;
  CHECK_THROWS_AS(PairRuns(a, shifted), std::invalid_argument);
  CHECK_THROWS_AS(PairRuns(a, std::vector<RunRecord>(b.begin(), b.end() - 1)), std::invalid_argument);
}
