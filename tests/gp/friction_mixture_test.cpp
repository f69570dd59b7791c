// Tests of the class mixture (gp/friction_mixture.h): the mixture quantile against a dense
// scan of its CDF and against Monte Carlo of the mixture's friction work, the class posterior
// from the Kalman filter's innovations against the dense multivariate normal density of each
// class's GP.
#include "gp/friction_mixture.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "gp/friction_sampler.h"
#include "gp/normal.h"
#include "gp/normal_rng.h"

namespace gp = fasp::gp;

namespace {

// The largest x on a grid of `step` over [a, b] with MixtureCdf(x) <= p.
double ScanQuantile(const std::vector<gp::MixtureComponent>& c, double p, double a, double b, double step) {
  double best = a;
  for (double x = a; x <= b; x += step) {
    if (gp::MixtureCdf(c, x) <= p) best = x;
  }
  return best;
}

gp::FrictionModelOptions ClassOptions(double lower, double upper, bool uniform) {
  gp::FrictionModelOptions o;
  o.envelope.lower = lower;
  o.envelope.upper = upper;
  o.spatially_uniform = uniform;
  o.length_scale_m = 15.0;
  return o;
}

// g ∫ μ of the piecewise-linear profile over [from, to] (trapezoids on its grid).
double ProfileWork(const gp::FrictionProfile& p, double from_m, double to_m) {
  double sum = 0.0;
  const double h = 0.05;
  for (double s = from_m; s < to_m - 1e-12; s += h)
    sum += 0.5 * (p.At(s) + p.At(std::min(s + h, to_m))) * std::min(h, to_m - s);
  return gp::kGravity_mps2 * sum;
}

// log N(μ; m, K + diag(noise²)) with the planning prior covariance (camera off: the physical one).
double DenseLogLikelihood(const gp::FrictionField& f, const std::vector<gp::FrictionObservation>& obs) {
  const int n = static_cast<int>(obs.size());
  Eigen::MatrixXd k(n, n);
  Eigen::VectorXd r(n);
  for (int i = 0; i < n; ++i) {
    r(i) = obs[i].mu - f.PriorMean(obs[i].at_m);
    for (int j = 0; j < n; ++j) k(i, j) = f.PriorCovariance(obs[i].at_m, obs[j].at_m, 0.0);
    k(i, i) += obs[i].noise_std * obs[i].noise_std;
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(k);
  const Eigen::VectorXd w = llt.solve(r);
  const double log_det = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  return -0.5 * (n * std::log(2.0 * M_PI) + log_det + r.dot(w));
}

}  // namespace

TEST_CASE("mixture quantile agrees with a dense scan of the mixture CDF") {
  const std::vector<std::vector<gp::MixtureComponent>> cases = {
      {{0.95, 200.0, 20.0}, {0.05, 60.0, 8.0}},
      {{0.8, 200.0, 20.0}, {0.2, 60.0, 8.0}},
      {{0.5, 0.0, 1.0}, {0.3, 3.0, 0.5}, {0.2, -2.0, 2.0}},
      {{0.99, 0.8, 0.05}, {0.01, 0.2, 0.05}},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    for (double p : {0.01, 0.05, 0.1, 0.5}) {
      INFO("case " << i << ", p = " << p);
      const auto& c = cases[i];
      double lo = 1e300, hi = -1e300;
      for (const auto& k : c) {
        lo = std::min(lo, k.mean - 8.0 * k.std);
        hi = std::max(hi, k.mean + 8.0 * k.std);
      }
      const double step = (hi - lo) * 1e-5;
      const double q = gp::MixtureQuantile(c, p, 1e-9 * (hi - lo));
      CHECK(gp::MixtureCdf(c, q) <= p);
      CHECK(gp::MixtureCdf(c, q + 2e-9 * (hi - lo)) >= p);
      CHECK(std::abs(q - ScanQuantile(c, p, lo, hi, step)) <= step);
    }
  }
}

TEST_CASE("a mixture of one class is the stated class's quantile m + z sigma, bit for bit") {
  const std::vector<gp::MixtureComponent> c = {{1.0, 213.7, 17.3}, {0.0, 50.0, 5.0}};
  for (double p : {1e-6, 0.01, 0.1, 0.7}) {
    CHECK(gp::MixtureQuantile(c, p) == 213.7 + gp::NormalQuantile(p) * 17.3);
  }
  // Weights need not be normalised.
  const std::vector<gp::MixtureComponent> a = {{0.6, 1.0, 0.1}, {0.2, 0.3, 0.1}};
  const std::vector<gp::MixtureComponent> b = {{0.75, 1.0, 0.1}, {0.25, 0.3, 0.1}};
  CHECK(gp::MixtureQuantile(a, 0.05) == Approx(gp::MixtureQuantile(b, 0.05)).margin(1e-8));
  CHECK(gp::MixtureMean(a) == Approx(0.75 * 1.0 + 0.25 * 0.3));
}

TEST_CASE("mixture chance constraint against Monte Carlo of the mixture's friction work") {
  // A damp label (0.6-1.0) with a 20 % chance of ice (0.1-0.3): the work over a 30 m stop.
  for (bool uniform : {true, false}) {
    INFO("uniform = " << uniform);
    const gp::FrictionModelOptions damp = ClassOptions(0.6, 1.0, uniform),
                                   ice = ClassOptions(0.1, 0.3, uniform);
    const gp::WorkStats wd = gp::FrictionField(damp).Work(50.0, 80.0, 50.0);
    const gp::WorkStats wi = gp::FrictionField(ice).Work(50.0, 80.0, 50.0);
    const double p_ice = 0.2, alpha = 0.05;
    const std::vector<gp::MixtureComponent> c = {{1.0 - p_ice, wd.mean_J_per_kg, wd.std_J_per_kg},
                                                 {p_ice, wi.mean_J_per_kg, wi.std_J_per_kg}};
    const double k = gp::MixtureQuantile(c, alpha);
    // The stated class alone would allow far more work: the test can fail.
    REQUIRE(wd.mean_J_per_kg - gp::NormalQuantile(1 - alpha) * wd.std_J_per_kg > k + 50.0);
    const int n = 4000;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int below = 0;
    for (int r = 0; r < n; ++r) {
      const bool is_ice = u(rng) < p_ice;
      const gp::FrictionProfile truth =
          gp::SampleTrueFriction(is_ice ? ice : damp, 45.0, 85.0, 0.25, 1000 + static_cast<std::uint64_t>(r));
      below += ProfileWork(truth, 50.0, 80.0) < k;
    }
    const double rate = static_cast<double>(below) / n;
    const double se = std::sqrt(alpha * (1 - alpha) / n);
    CHECK(std::abs(rate - alpha) < 3.0 * se);
  }
}

TEST_CASE("class posterior from the filter's innovations equals the dense GP marginal likelihood") {
  const std::vector<gp::FrictionObservation> obs = {{2.0, 0.71, 0.03}, {5.5, 0.66, 0.05},  {9.0, 0.74, 0.02},
                                                    {9.0, 0.69, 0.04}, {21.0, 0.58, 0.03}, {40.0, 0.8, 0.06}};
  for (bool uniform : {true, false}) {
    INFO("uniform = " << uniform);
    gp::FrictionModelOptions damp = ClassOptions(0.6, 1.0, uniform), wet = ClassOptions(0.4, 0.7, uniform),
                             ice = ClassOptions(0.1, 0.3, uniform);
    damp.envelope.steps.push_back({20.0, 2.0, 0.5, 0.9});  // a transition: amplitude and mean vary
    std::vector<double> log_lik, dense;
    for (const auto* o : {&damp, &wet, &ice}) {
      const gp::FrictionField f(*o);
      gp::ObservationFilter filter(f);
      for (const auto& x : obs) filter.Add(x);
      log_lik.push_back(filter.log_likelihood());
      dense.push_back(DenseLogLikelihood(f, obs));
      CHECK(log_lik.back() == Approx(dense.back()).epsilon(1e-9).margin(1e-8));
    }
    const std::vector<double> prior = {0.75, 0.2, 0.05};
    const std::vector<double> post = gp::ClassPosterior(prior, log_lik);
    double z = 0.0;
    for (int k = 0; k < 3; ++k) z += prior[k] * std::exp(dense[k]);
    for (int k = 0; k < 3; ++k) CHECK(post[k] == Approx(prior[k] * std::exp(dense[k]) / z).epsilon(1e-9));
    // Observations near 0.7: damp and wet plausible, ice not.
    CHECK(post[2] < 1e-6);
  }
}

TEST_CASE("class posterior and mixture arguments are checked") {
  CHECK_THROWS_AS(gp::ClassPosterior(std::vector<double>{0.5}, std::vector<double>{0.0, 1.0}),
                  std::invalid_argument);
  CHECK_THROWS_AS(gp::ClassPosterior(std::vector<double>{-0.1, 1.0}, std::vector<double>{0.0, 1.0}),
                  std::invalid_argument);
  const std::vector<double> zero_prior =
      gp::ClassPosterior(std::vector<double>{0.0, 1.0}, std::vector<double>{50.0, -50.0});
  CHECK(zero_prior[0] == 0.0);
  CHECK(zero_prior[1] == 1.0);
  const std::vector<gp::MixtureComponent> bad = {{-1.0, 0.0, 1.0}};
  CHECK_THROWS_AS(gp::MixtureQuantile(bad, 0.1), std::invalid_argument);
  const std::vector<gp::MixtureComponent> ok = {{1.0, 0.0, 1.0}};
  CHECK_THROWS_AS(gp::MixtureQuantile(ok, 1.0), std::invalid_argument);
}
