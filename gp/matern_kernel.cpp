// Matérn-3/2 correlation (14) and its exact interval integrals, including the Appendix
// closed form (45)-(47). See matern_kernel.h for the formulas.
#include "gp/matern_kernel.h"

#include <cmath>

#include "gp/friction_field.h"

namespace fasp::gp {
namespace internal {
namespace {

constexpr double kSqrt3 = 1.7320508075688772935;
constexpr double kSeriesBelow = 1.0;
constexpr int kSeriesTerms = 24;  // x^n / n! < 1e-23 for x < 1, n >= 24

// Σ_{n >= n0} c(n) (−1)^n x^{n − n0} / n!, the common shape of the four series.
template <class Coefficient>
double Series(double x, int n0, Coefficient c) {
  double term = (n0 % 2 == 0) ? 1.0 : -1.0;  // (−1)^{n0} / n0!
  for (int i = 2; i <= n0; ++i) term /= i;
  double sum = 0.0;
  for (int n = n0; n < n0 + kSeriesTerms; ++n) {
    sum += c(n) * term;
    term *= -x / (n + 1);
  }
  return sum;
}

}  // namespace

double MaternPhi1(double x) {
  if (x < kSeriesBelow) {
    // (1 − e^{−x})/x = Σ_{n>=1} −(−1)^n x^{n−1}/n!
    return Series(x, 1, [](int) { return -1.0; });
  }
  return -std::expm1(-x) / x;
}

double MaternPhi2(double x) {
  if (x < kSeriesBelow) {
    // [1 − (1+x)e^{−x}]/x² = Σ_{n>=2} (−1)^n (n − 1)/n! x^{n−2}
    return Series(x, 2, [](int n) { return static_cast<double>(n - 1); });
  }
  return (-std::expm1(-x) - x * std::exp(-x)) / (x * x);
}

double MaternChi(double x) {
  if (x < kSeriesBelow) {
    // [2 − (2+x)e^{−x}]/x = Σ_{n>=1} (−1)^n (n − 2)/n! x^{n−1}
    return Series(x, 1, [](int n) { return static_cast<double>(n - 2); });
  }
  return (2.0 - (2.0 + x) * std::exp(-x)) / x;
}

double MaternPsi(double x) {
  if (x < kSeriesBelow) {
    // 2[2x − 3 + (x+3)e^{−x}]/x² = 2 Σ_{n>=2} (−1)^n (3 − n)/n! x^{n−2}
    return Series(x, 2, [](int n) { return 2.0 * (3 - n); });
  }
  return 2.0 * (2.0 * x - 3.0 + (x + 3.0) * std::exp(-x)) / (x * x);
}

}  // namespace internal

double Matern32(double distance_m, double length_scale_m) {
  const double x = internal::kSqrt3 * std::fabs(distance_m) / length_scale_m;
  return (1.0 + x) * std::exp(-x);
}

double Matern32Integral(double length_m, double length_scale_m) {
  if (!(length_m > 0.0)) return 0.0;
  return length_m * internal::MaternChi(internal::kSqrt3 * length_m / length_scale_m);
}

double Matern32DoubleIntegral(double length_m, double length_scale_m) {
  if (!(length_m > 0.0)) return 0.0;
  return length_m * length_m * internal::MaternPsi(internal::kSqrt3 * length_m / length_scale_m);
}

double StationaryWorkVariance(double length_m, double amplitude, double length_scale_m) {
  return kGravity_mps2 * kGravity_mps2 * amplitude * amplitude *
         Matern32DoubleIntegral(length_m, length_scale_m);
}

}  // namespace fasp::gp
