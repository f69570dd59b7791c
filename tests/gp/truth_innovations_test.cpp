// Tests of the truth's innovation form (gp/friction_sampler.h): the sampler equals its
// innovations, the node weights equal the piecewise-linear integral, and the functional
// gradient (the adjoint of the state-space recursion) equals the exact differences of the
// affine map.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "gp/friction_sampler.h"

namespace gp = fasp::gp;

namespace {

gp::FrictionModelOptions Damp(bool uniform) {
  gp::FrictionModelOptions o;
  o.envelope.lower = 2.6;  // far from 0: no clipping, the map is affine
  o.envelope.upper = 3.0;
  o.envelope.steps.push_back({40.0, 3.0, 1.4, 1.9});
  o.length_scale_m = 12.0;
  o.spatially_uniform = uniform;
  return o;
}

// ∫_a^b of the profile by fine midpoint quadrature of At().
double Quadrature(const gp::FrictionProfile& p, double a, double b) {
  const int n = 200000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += p.At(a + (i + 0.5) * (b - a) / n);
  return sum * (b - a) / n;
}

}  // namespace

TEST_CASE("the sampler's realisation is its drawn innovations' realisation, bit for bit") {
  for (bool uniform : {true, false}) {
    const gp::FrictionModelOptions o = Damp(uniform);
    const std::size_t n = gp::TruthInnovationCount(o, -10.0, 120.0, 0.5);
    CHECK(n == (uniform ? 1u : 2u * 261u));
    const gp::FrictionProfile a = gp::SampleTrueFriction(o, -10.0, 120.0, 0.5, 77);
    const gp::FrictionProfile b =
        gp::TrueFrictionFromInnovations(o, -10.0, 120.0, 0.5, gp::DrawInnovations(n, 77));
    REQUIRE(a.mu.size() == b.mu.size());
    for (std::size_t i = 0; i < a.mu.size(); ++i) CHECK(a.mu[i] == b.mu[i]);
    CHECK_THROWS_AS(gp::TrueFrictionFromInnovations(o, -10.0, 120.0, 0.5, std::vector<double>(n + 1, 0.0)),
                    std::invalid_argument);
  }
}

TEST_CASE(
    "node integral weights integrate the piecewise-linear profile exactly, inside and beyond the grid") {
  const gp::FrictionProfile p = gp::SampleTrueFriction(Damp(false), 0.0, 50.0, 0.5, 5);
  for (auto [a, b] : {std::pair{3.2, 17.9}, std::pair{-4.0, 10.25}, std::pair{44.0, 61.0},
                      std::pair{0.0, 50.0}, std::pair{7.1, 7.3}}) {
    const std::vector<double> c = gp::NodeIntegralWeights(p.start_m, p.step_m, p.mu.size(), a, b);
    double sum = 0.0;
    for (std::size_t i = 0; i < c.size(); ++i) sum += c[i] * p.mu[i];
    CHECK(sum == Approx(Quadrature(p, a, b)).epsilon(1e-8));
  }
  const std::vector<double> none = gp::NodeIntegralWeights(0.0, 0.5, 101, 9.0, 9.0);
  for (double c : none) CHECK(c == 0.0);
}

TEST_CASE("the functional gradient equals the exact differences of the affine realisation") {
  for (bool uniform : {true, false}) {
    const gp::FrictionModelOptions o = Damp(uniform);
    const double a = -10.0, b = 90.0, h = 0.5;
    const std::size_t n = gp::TruthInnovationCount(o, a, b, h);
    const gp::FrictionField field(o);
    const std::size_t nodes = gp::SampleTrueFriction(o, a, b, h, 1).mu.size();
    std::vector<double> v = gp::NodeIntegralWeights(a, h, nodes, 20.0, 55.0);
    v[3] += 0.7;  // and a point value, so the weights are not only an integral
    auto functional = [&](const std::vector<double>& z) {
      const gp::FrictionProfile p = gp::TrueFrictionFromInnovations(o, a, b, h, z);
      double s = 0.0;
      for (std::size_t i = 0; i < nodes; ++i) s += v[i] * (p.mu[i] - field.PriorMean(a + i * h));
      return s;
    };
    const std::vector<double> grad = gp::TruthFunctionalGradient(o, a, b, h, v);
    REQUIRE(grad.size() == n);
    const std::vector<double> z0 = gp::DrawInnovations(n, 3);
    const double f0 = functional(z0);
    // Affine: f(z0 + e_j) − f(z0) is the j-th derivative exactly (up to rounding).
    for (std::size_t j = 0; j < n; j += uniform ? 1 : 37) {
      std::vector<double> z = z0;
      z[j] += 1.0;
      CHECK(functional(z) - f0 == Approx(grad[j]).margin(1e-9));
    }
    // And the whole functional: f(z) − f(0) = grad · z.
    double dot = 0.0;
    for (std::size_t j = 0; j < n; ++j) dot += grad[j] * z0[j];
    CHECK(f0 - functional(std::vector<double>(n, 0.0)) == Approx(dot).margin(1e-9));
  }
}
