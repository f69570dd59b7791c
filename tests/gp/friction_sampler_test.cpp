// Tests of the true-friction sampler (gp/friction_sampler.h): sampled friction work
// W_f(L) statistics against the analytic m_W, σ_W of the physical prior (22)-(23), the
// discrete covariance of the state-space recursion, determinism and interpolation.
#include "gp/friction_sampler.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "gp/matern_kernel.h"

namespace gp = fasp::gp;

namespace {

constexpr double kG = 9.81;

struct Stats {
  double mean = 0.0;
  double std = 0.0;
};

// Empirical mean and std of g·∫μ (trapezoid over the grid) over `runs` realisations.
Stats SampledWork(const gp::FrictionModelOptions& o, double from, double to, double step, int runs) {
  double s1 = 0.0, s2 = 0.0;
  for (int k = 0; k < runs; ++k) {
    const gp::FrictionProfile p = gp::SampleTrueFriction(o, from, to, step, 1000 + k);
    double integral = 0.0;
    for (std::size_t i = 0; i + 1 < p.mu.size(); ++i) integral += 0.5 * step * (p.mu[i] + p.mu[i + 1]);
    const double w = kG * integral;
    s1 += w;
    s2 += w * w;
  }
  const double mean = s1 / runs;
  return Stats{mean, std::sqrt((s2 - runs * mean * mean) / (runs - 1))};
}

// The physical prior's work: the planning field with camera confidence 1 (a = a0).
gp::WorkStats PhysicalWork(gp::FrictionModelOptions o, double from, double to) {
  o.camera.confidence_at_view = 1.0;
  o.observations.clear();
  return gp::FrictionField(o).Work(from, to, from);
}

void CheckWithinThreeStandardErrors(const gp::FrictionModelOptions& o, double from, double to) {
  const int runs = 20000;
  const Stats s = SampledWork(o, from, to, 0.5, runs);
  const gp::WorkStats w = PhysicalWork(o, from, to);
  const double se_mean = w.std_J_per_kg / std::sqrt(runs);
  const double se_std = w.std_J_per_kg / std::sqrt(2.0 * (runs - 1));
  INFO("sampled mean " << s.mean << " std " << s.std << "; analytic " << w.mean_J_per_kg << " / "
                       << w.std_J_per_kg);
  CHECK(std::fabs(s.mean - w.mean_J_per_kg) < 3.0 * se_mean);
  CHECK(std::fabs(s.std - w.std_J_per_kg) < 3.0 * se_std);
}

}  // namespace

TEST_CASE("uniform sampling: W_f(L) mean and std within 3 standard errors") {
  gp::FrictionModelOptions o;  // §IX: 0.6 .. 1.0
  o.spatially_uniform = true;
  o.camera.confidence_at_view = 0.6;  // planning only: must not affect the truth
  CheckWithinThreeStandardErrors(o, 50.0, 80.0);
  // One value per realisation: the profile is flat.
  const gp::FrictionProfile p = gp::SampleTrueFriction(o, 0.0, 30.0, 0.5, 9);
  CHECK(p.min() == Approx(p.mu.front()).epsilon(1e-15));
  CHECK(p.mean() == Approx(p.mu.front()).epsilon(1e-15));
}

TEST_CASE("Matérn sampling: W_f(L) mean and std within 3 standard errors") {
  gp::FrictionModelOptions o;  // ℓ = 15 m, with a narrowing sigmoid step inside
  o.envelope.steps.push_back({15.0, 3.0, 0.1, 0.3});
  o.camera.confidence_at_view = 0.6;
  o.observations.push_back({10.0, 0.2, 0.01});  // ignored by the physical prior
  CheckWithinThreeStandardErrors(o, 0.0, 30.0);
  gp::FrictionModelOptions stationary;
  CheckWithinThreeStandardErrors(stationary, 0.0, 30.0);
}

TEST_CASE("Matérn recursion reproduces the kernel's lag covariance") {
  gp::FrictionModelOptions o;
  o.length_scale_m = 5.0;
  const gp::FrictionField field(o);
  const double a0 = field.PhysicalAmplitude(0.0);
  const int runs = 20000;
  // Covariance between nodes 0 and lag, normalised by a0².
  for (int lag : {1, 4, 12}) {
    double s01 = 0.0, s00 = 0.0;
    for (int k = 0; k < runs; ++k) {
      const gp::FrictionProfile p = gp::SampleTrueFriction(o, 0.0, 6.0, 0.5, 77 + k);
      const double x = (p.mu[0] - 0.8) / a0, y = (p.mu[lag] - 0.8) / a0;
      s01 += x * y;
      s00 += x * x;
    }
    const double expected = gp::Matern32(0.5 * lag, 5.0);
    // SE of a sample covariance of unit-variance normals: sqrt((1 + ρ²)/N).
    CHECK(std::fabs(s01 / runs - expected) < 3.0 * std::sqrt((1 + expected * expected) / runs));
    CHECK(std::fabs(s00 / runs - 1.0) < 3.0 * std::sqrt(2.0 / runs));
  }
}

TEST_CASE("sampling is deterministic in the seed and the grid covers the interval") {
  gp::FrictionModelOptions o;
  const gp::FrictionProfile a = gp::SampleTrueFriction(o, 10.0, 20.2, 0.5, 5);
  const gp::FrictionProfile b = gp::SampleTrueFriction(o, 10.0, 20.2, 0.5, 5);
  const gp::FrictionProfile c = gp::SampleTrueFriction(o, 10.0, 20.2, 0.5, 6);
  CHECK(a.mu == b.mu);
  CHECK(a.mu != c.mu);
  CHECK(a.mu.size() == 22);  // 10.0 .. 20.5, last node at or beyond 20.2
  CHECK(gp::SampleTrueFriction(o, 10.0, 20.0, 0.5, 5).mu.size() == 21);
  CHECK_THROWS_AS(gp::SampleTrueFriction(o, 10.0, 5.0, 0.5, 5), std::invalid_argument);
  CHECK_THROWS_WITH(gp::SampleTrueFriction(o, 0.0, 5.0, 0.0, 5), Catch::Contains("step_m = 0"));
}

TEST_CASE("profile interpolates linearly and holds outside the grid") {
  gp::FrictionProfile p;
  p.start_m = 10.0;
  p.step_m = 2.0;
  p.mu = {0.5, 0.7, 0.4};
  CHECK(p.At(10.0) == 0.5);
  CHECK(p.At(11.0) == Approx(0.6));
  CHECK(p.At(13.5) == Approx(0.7 - 0.75 * 0.3));
  CHECK(p.At(14.0) == Approx(0.4));
  CHECK(p.At(-100.0) == 0.5);
  CHECK(p.At(100.0) == 0.4);
  CHECK(p.min() == 0.4);
  CHECK(p.mean() == Approx((0.5 + 0.7 + 0.4) / 3));
  CHECK_THROWS_AS(gp::FrictionProfile{}.At(0.0), std::invalid_argument);
}

TEST_CASE("the truth is clipped at zero friction: E[max(0, m + a0 ξ)] in closed form") {
  // A wide, low envelope at a low confidence level puts a quarter of the prior below 0.
  gp::FrictionModelOptions o;
  o.envelope.lower = 0.01;
  o.envelope.upper = 0.3;
  o.confidence_level = 0.5;
  o.spatially_uniform = true;
  const double m = 0.5 * (o.envelope.lower + o.envelope.upper);
  const double a0 = 0.5 * (o.envelope.upper - o.envelope.lower) / 0.6744897501960817;  // z_0.75, eq. (10)
  const int runs = 20000;
  double zeros = 0.0, s1 = 0.0, s2 = 0.0;
  for (int k = 0; k < runs; ++k) {
    const gp::FrictionProfile p = gp::SampleTrueFriction(o, 0.0, 10.0, 0.5, 77 + k);
    REQUIRE(p.min() >= 0.0);
    const double mu = p.mu.front();
    zeros += mu == 0.0 ? 1.0 : 0.0;
    s1 += mu;
    s2 += mu * mu;
  }
  const double r = m / a0;
  const double pdf = std::exp(-0.5 * r * r) / std::sqrt(2.0 * M_PI);
  const double cdf = 0.5 * std::erfc(-r / std::sqrt(2.0));
  const double p_zero = 1.0 - cdf;
  const double mean = m * cdf + a0 * pdf;                        // E[max(0, X)]
  const double second = (m * m + a0 * a0) * cdf + m * a0 * pdf;  // E[max(0, X)²]
  const double sd = std::sqrt(second - mean * mean);
  CHECK(std::fabs(zeros / runs - p_zero) < 4.0 * std::sqrt(p_zero * (1.0 - p_zero) / runs));
  CHECK(std::fabs(s1 / runs - mean) < 4.0 * sd / std::sqrt(runs));
  // Matérn: every node is clipped, none is left negative.
  o.spatially_uniform = false;
  for (int k = 0; k < 50; ++k) CHECK(gp::SampleTrueFriction(o, 0.0, 200.0, 0.5, 5 + k).min() >= 0.0);
}
