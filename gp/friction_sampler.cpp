// Sampling true friction for Monte Carlo (§IX, §X) from the physical prior: mean m(s) (8),
// amplitude a0(s) (10), no camera inflation (§V-A), observations ignored.
// Spatially uniform (§IX): μ(s) = m(s) + a0(s) ξ with one ξ ~ N(0, 1) per realisation.
// Matérn-3/2 (14): the unit-variance stationary process f with state x = [f, f'/λ] obeys
// the linear SDE dx = F x dt + noise, F = [[0, λ], [−λ, −2λ]] (Hartikainen & Särkkä 2010),
// whose exact discretisation over a step Δ (x = λΔ) is
//   Φ = e^{−x} [[1 + x, x], [−x, 1 − x]],  Q = I − Φ Φᵀ,
//   Q11 = 1 − e^{−2x}(1 + 2x + 2x²), Q12 = 2x² e^{−2x}, Q22 = 1 − e^{−2x}(1 − 2x + 2x²),
// with x_0 ~ N(0, I). Then μ(s_i) = m(s_i) + a0(s_i) f_i. O(n), exact at the nodes.
#include "gp/friction_sampler.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "gp/normal_rng.h"

namespace fasp::gp {
namespace {

void CheckNonEmpty(const FrictionProfile& p) {
  if (p.mu.empty()) throw std::invalid_argument("FrictionProfile: mu is empty");
}

// 1 − e^{−y}(1 + y + y²/2) = e^{−y} Σ_{n>=3} y^n/n!, without cancellation for small y.
double IncompleteGamma3(double y) {
  if (y > 1.0) return 1.0 - std::exp(-y) * (1.0 + y + 0.5 * y * y);
  double term = y * y * y / 6.0, sum = 0.0;
  for (int n = 3; n < 40 && term > 1e-300; ++n) {
    sum += term;
    term *= y / (n + 1);
  }
  return std::exp(-y) * sum;
}

}  // namespace

void FrictionProfile::ThrowEmpty() { throw std::invalid_argument("FrictionProfile: mu is empty"); }

double FrictionProfile::min() const {
  CheckNonEmpty(*this);
  return *std::min_element(mu.begin(), mu.end());
}

double FrictionProfile::mean() const {
  CheckNonEmpty(*this);
  return std::accumulate(mu.begin(), mu.end(), 0.0) / static_cast<double>(mu.size());
}

namespace {
/// The Gaussian prior puts a little mass below zero (ice 0.1–0.3 at 95 %: about 3e-5 per
/// independent stretch); a road has no negative friction (the plant's Magic Formula would push
/// the car forward under braking), so the truth is clipped at 0, no grip. Assumption, not in
/// the paper. It only raises the truth where it was negative, so the planner, which plans with
/// the unclipped GP, is not made less safe by it; every other sample is unchanged.
double NonNegative(double mu) { return mu > 0.0 ? mu : 0.0; }
}  // namespace

FrictionProfile SampleTrueFriction(const FrictionModelOptions& options, double start_m,
                                   double end_m, double step_m, std::uint64_t seed) {
  if (!std::isfinite(start_m) || !std::isfinite(end_m) || !(end_m >= start_m)) {
    std::ostringstream m;
    m << "SampleTrueFriction: start_m = " << start_m << ", end_m = " << end_m
      << " must be finite with end_m >= start_m";
    throw std::invalid_argument(m.str());
  }
  if (!std::isfinite(step_m) || !(step_m > 0.0)) {
    std::ostringstream m;
    m << "SampleTrueFriction: step_m = " << step_m << " must be finite and > 0";
    throw std::invalid_argument(m.str());
  }
  const FrictionField field(options);  // validates the options
  const internal::AmplitudeModel a0 = field.PhysicalAmplitudeModel();
  // Nodes start + i·step, i = 0..n−1, the last one at or just beyond end_m.
  const double span = (end_m - start_m) / step_m;
  const std::size_t n = static_cast<std::size_t>(std::ceil(span - 1e-9)) + 1;

  FrictionProfile profile;
  profile.start_m = start_m;
  profile.step_m = step_m;
  profile.mu.resize(n);
  NormalRng rng(seed);
  if (options.spatially_uniform) {
    const double xi = rng();
    for (std::size_t i = 0; i < n; ++i) {
      const double s = start_m + static_cast<double>(i) * step_m;
      profile.mu[i] = NonNegative(field.PriorMean(s) + a0.At(s) * xi);
    }
    return profile;
  }
  const double x = field.lambda_per_m() * step_m;
  const double e = std::exp(-x);
  const double phi11 = e * (1.0 + x), phi12 = e * x, phi21 = -e * x, phi22 = e * (1.0 - x);
  const double e2 = e * e;
  const double q11 = IncompleteGamma3(2.0 * x);
  const double q12 = 2.0 * x * x * e2;
  const double q22 = 1.0 - e2 * (1.0 - 2.0 * x + 2.0 * x * x);
  // Cholesky of Q: [[l11, 0], [l21, l22]].
  const double l11 = std::sqrt(q11);
  const double l21 = l11 > 0.0 ? q12 / l11 : 0.0;
  const double l22 = std::sqrt(std::max(0.0, q22 - l21 * l21));
  double f = rng();
  double g = rng();  // f'/λ
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) {
      const double w1 = rng(), w2 = rng();
      const double f_next = phi11 * f + phi12 * g + l11 * w1;
      const double g_next = phi21 * f + phi22 * g + l21 * w1 + l22 * w2;
      f = f_next;
      g = g_next;
    }
    const double s = start_m + static_cast<double>(i) * step_m;
    profile.mu[i] = NonNegative(field.PriorMean(s) + a0.At(s) * f);
  }
  return profile;
}

}  // namespace fasp::gp
