// Tests of the Matérn-3/2 kernel (14), its interval integrals and the Appendix closed
// form (45)-(47), and of the Gauss–Legendre panel rule used by the work quadrature.
#include "gp/matern_kernel.h"

#include <cmath>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "gp/work_integrals_internal.h"

namespace gp = fasp::gp;

namespace {

// Composite Simpson on [0, L] with n (even) intervals.
template <class F>
double Simpson(F f, double length, int n) {
  const double h = length / n;
  double sum = f(0.0) + f(length);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(i * h);
  return sum * h / 3.0;
}

}  // namespace

TEST_CASE("Matérn-3/2 kernel has unit variance, is symmetric and decays as (14)") {
  CHECK(gp::Matern32(0.0, 15.0) == 1.0);
  CHECK(gp::Matern32(-4.0, 15.0) == gp::Matern32(4.0, 15.0));
  const double x = std::sqrt(3.0) * 10.0 / 15.0;
  CHECK(gp::Matern32(10.0, 15.0) == Approx((1 + x) * std::exp(-x)).epsilon(1e-15));
}

TEST_CASE("closed form (47) equals the convolution integral (46) for several L") {
  const double ell = 15.0, sigma = 0.1 / 1.959963984540054;
  const double iota = std::sqrt(3.0) / ell;
  for (double length : {0.5, 5.0, 10.0, 30.0, 80.0, 400.0}) {
    INFO("L = " << length);
    // (46): g² · 2 ∫_0^L (L − φ) κ(φ) dφ, κ = σ²(1 + ιφ)e^{−ιφ}; smooth integrand.
    const double convolution =
        gp::kGravity_mps2 * gp::kGravity_mps2 * 2.0 *
        Simpson(
            [&](double phi) {
              return (length - phi) * sigma * sigma * (1 + iota * phi) * std::exp(-iota * phi);
            },
            length, 40000);
    // (47) as printed in the Appendix.
    const double x = iota * length;
    const double printed = gp::kGravity_mps2 * gp::kGravity_mps2 * 2.0 * sigma * sigma / (iota * iota) *
                           (2 * x - 3 + (x + 3) * std::exp(-x));
    CHECK(gp::StationaryWorkVariance(length, sigma, ell) == Approx(convolution).epsilon(1e-11));
    CHECK(gp::StationaryWorkVariance(length, sigma, ell) == Approx(printed).epsilon(1e-12));
  }
}

TEST_CASE("interval integrals of the kernel are stable on both sides of the series switch") {
  for (double x : {0.05, 0.3, 0.999999, 1.0, 1.000001, 3.0, 40.0}) {
    INFO("x = " << x);
    // Direct closed forms, evaluated in long double where they do not cancel badly.
    const long double X = x, E = std::exp(-X);
    const long double phi1 = (1 - E) / X, phi2 = (1 - (1 + X) * E) / (X * X);
    const long double chi = (2 - (2 + X) * E) / X;
    const long double psi = 2 * (2 * X - 3 + (X + 3) * E) / (X * X);
    const double tol = x < 0.1 ? 1e-11 : 1e-13;  // long double itself cancels for small x
    CHECK(gp::internal::MaternPhi1(x) == Approx(static_cast<double>(phi1)).epsilon(tol));
    CHECK(gp::internal::MaternPhi2(x) == Approx(static_cast<double>(phi2)).epsilon(tol));
    CHECK(gp::internal::MaternChi(x) == Approx(static_cast<double>(chi)).epsilon(tol));
    CHECK(gp::internal::MaternPsi(x) == Approx(static_cast<double>(psi)).epsilon(tol));
  }
  // Limits x → 0: 1, 1/2, 1, 1 (the constant-kernel integrals L, L²/2, L, L²).
  CHECK(gp::internal::MaternPhi1(0.0) == 1.0);
  CHECK(gp::internal::MaternPhi2(0.0) == 0.5);
  CHECK(gp::internal::MaternChi(0.0) == 1.0);
  CHECK(gp::internal::MaternPsi(0.0) == 1.0);
  // Single integral against Simpson.
  CHECK(gp::Matern32Integral(20.0, 15.0) ==
        Approx(Simpson([](double r) { return gp::Matern32(r, 15.0); }, 20.0, 2000)).epsilon(1e-12));
}

TEST_CASE("panel rule integrates polynomials exactly, cumulatively up to degree n-1") {
  const gp::internal::PanelRule& rule = gp::internal::GetPanelRule();
  constexpr int n = gp::internal::kPanelNodes;
  for (int degree = 0; degree < 2 * n; ++degree) {
    double sum = 0.0;
    for (int k = 0; k < n; ++k) sum += rule.weight[k] * std::pow(rule.node[k], degree);
    CHECK(sum == Approx(1.0 / (degree + 1)).epsilon(1e-14));
  }
  for (int degree = 0; degree < n; ++degree) {
    for (int m = 0; m < n; ++m) {
      double sum = 0.0;
      for (int k = 0; k < n; ++k) sum += rule.cumulative[m][k] * std::pow(rule.node[k], degree);
      CHECK(sum == Approx(std::pow(rule.node[m], degree + 1) / (degree + 1)).margin(1e-14));
    }
  }
}
