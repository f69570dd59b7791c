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

void FrictionProfile::ThrowEmpty() {
  throw std::invalid_argument("FrictionProfile: mu is empty");
}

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
double NonNegative(double mu) {
  return mu > 0.0 ? mu : 0.0;
}
}  // namespace

namespace {

void CheckGrid(double start_m, double end_m, double step_m) {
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
}

// Nodes start + i·step, i = 0..n−1, the last one at or just beyond end_m.
std::size_t NodeCount(double start_m, double end_m, double step_m) {
  const double span = (end_m - start_m) / step_m;
  return static_cast<std::size_t>(std::ceil(span - 1e-9)) + 1;
}

// The exact one-step transition of the unit Matérn-3/2 state and the Cholesky factor of its
// process noise (file comment).
struct MaternStep {
  double phi11, phi12, phi21, phi22;
  double l11, l21, l22;
};

MaternStep MaternStepOf(double lambda_per_m, double step_m) {
  const double x = lambda_per_m * step_m;
  const double e = std::exp(-x);
  MaternStep m{};
  m.phi11 = e * (1.0 + x);
  m.phi12 = e * x;
  m.phi21 = -e * x;
  m.phi22 = e * (1.0 - x);
  const double e2 = e * e;
  const double q11 = IncompleteGamma3(2.0 * x);
  const double q12 = 2.0 * x * x * e2;
  const double q22 = 1.0 - e2 * (1.0 - 2.0 * x + 2.0 * x * x);
  m.l11 = std::sqrt(q11);
  m.l21 = m.l11 > 0.0 ? q12 / m.l11 : 0.0;
  m.l22 = std::sqrt(std::max(0.0, q22 - m.l21 * m.l21));
  return m;
}

}  // namespace

std::size_t TruthInnovationCount(const FrictionModelOptions& options, double start_m, double end_m,
                                 double step_m) {
  CheckGrid(start_m, end_m, step_m);
  return options.spatially_uniform ? 1 : 2 * NodeCount(start_m, end_m, step_m);
}

std::vector<double> DrawInnovations(std::size_t count, std::uint64_t seed) {
  NormalRng rng(seed);
  std::vector<double> z(count);
  for (double& v : z) v = rng();
  return z;
}

FrictionProfile TrueFrictionFromInnovations(const FrictionModelOptions& options, double start_m, double end_m,
                                            double step_m, std::span<const double> z) {
  CheckGrid(start_m, end_m, step_m);
  const FrictionField field(options);  // validates the options
  const internal::AmplitudeModel a0 = field.PhysicalAmplitudeModel();
  const std::size_t n = NodeCount(start_m, end_m, step_m);
  const std::size_t want = options.spatially_uniform ? 1 : 2 * n;
  if (z.size() != want) {
    throw std::invalid_argument("TrueFrictionFromInnovations: " + std::to_string(z.size()) +
                                " innovations, the grid needs " + std::to_string(want));
  }
  FrictionProfile profile;
  profile.start_m = start_m;
  profile.step_m = step_m;
  profile.mu.resize(n);
  if (options.spatially_uniform) {
    const double xi = z[0];
    for (std::size_t i = 0; i < n; ++i) {
      const double s = start_m + static_cast<double>(i) * step_m;
      profile.mu[i] = NonNegative(field.PriorMean(s) + a0.At(s) * xi);
    }
    return profile;
  }
  const MaternStep k = MaternStepOf(field.lambda_per_m(), step_m);
  double f = z[0];
  double g = z[1];  // f'/λ
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) {
      const double w1 = z[2 * i], w2 = z[2 * i + 1];
      const double f_next = k.phi11 * f + k.phi12 * g + k.l11 * w1;
      const double g_next = k.phi21 * f + k.phi22 * g + k.l21 * w1 + k.l22 * w2;
      f = f_next;
      g = g_next;
    }
    const double s = start_m + static_cast<double>(i) * step_m;
    profile.mu[i] = NonNegative(field.PriorMean(s) + a0.At(s) * f);
  }
  return profile;
}

FrictionProfile ProfileOnGrid(std::span<const double> s_m, std::span<const double> mu, double start_m,
                              double end_m, double step_m) {
  CheckGrid(start_m, end_m, step_m);
  if (s_m.size() != mu.size() || s_m.empty()) {
    throw std::invalid_argument("ProfileOnGrid: " + std::to_string(s_m.size()) + " positions and " +
                                std::to_string(mu.size()) + " values; need as many of each, at least one");
  }
  for (std::size_t i = 1; i < s_m.size(); ++i) {
    if (!(s_m[i] > s_m[i - 1])) throw std::invalid_argument("ProfileOnGrid: positions must increase");
  }
  const std::size_t n = NodeCount(start_m, end_m, step_m);
  FrictionProfile profile;
  profile.start_m = start_m;
  profile.step_m = step_m;
  profile.mu.resize(n);
  std::size_t j = 0;  // the segment [s_j, s_{j+1}] that holds the node (nodes increase)
  for (std::size_t i = 0; i < n; ++i) {
    const double s = start_m + static_cast<double>(i) * step_m;
    if (!(s > s_m.front())) {
      profile.mu[i] = mu.front();
      continue;
    }
    if (!(s < s_m.back())) {
      profile.mu[i] = mu.back();
      continue;
    }
    while (!(s < s_m[j + 1])) ++j;
    const double f = (s - s_m[j]) / (s_m[j + 1] - s_m[j]);
    profile.mu[i] = mu[j] + f * (mu[j + 1] - mu[j]);
  }
  return profile;
}

FrictionProfile SampleTrueFriction(const FrictionModelOptions& options, double start_m, double end_m,
                                   double step_m, std::uint64_t seed) {
  const std::size_t count = TruthInnovationCount(options, start_m, end_m, step_m);
  return TrueFrictionFromInnovations(options, start_m, end_m, step_m, DrawInnovations(count, seed));
}

std::vector<double> NodeIntegralWeights(double start_m, double step_m, std::size_t n, double from_m,
                                        double to_m) {
  std::vector<double> c(n, 0.0);
  if (n == 0 || !(to_m > from_m)) return c;
  const double last_m = start_m + static_cast<double>(n - 1) * step_m;
  // Held constant before the first and after the last node.
  if (from_m < start_m) c[0] += std::min(to_m, start_m) - from_m;
  if (to_m > last_m) c[n - 1] += to_m - std::max(from_m, last_m);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double a = start_m + static_cast<double>(i) * step_m;
    const double b = a + step_m;
    const double p = std::max(a, from_m), q = std::min(b, to_m);
    if (!(q > p)) continue;
    // ∫_p^q of the hat functions (1 − u) and u, u = (x − a)/h.
    const double up = (p - a) / step_m, uq = (q - a) / step_m;
    const double int_u = 0.5 * (uq * uq - up * up) * step_m;
    c[i] += (q - p) - int_u;
    c[i + 1] += int_u;
  }
  return c;
}

std::vector<double> TruthFunctionalGradient(const FrictionModelOptions& options, double start_m, double end_m,
                                            double step_m, std::span<const double> v) {
  CheckGrid(start_m, end_m, step_m);
  const FrictionField field(options);
  const internal::AmplitudeModel a0 = field.PhysicalAmplitudeModel();
  const std::size_t n = NodeCount(start_m, end_m, step_m);
  if (v.size() != n) {
    throw std::invalid_argument("TruthFunctionalGradient: " + std::to_string(v.size()) +
                                " node weights, the grid has " + std::to_string(n) + " nodes");
  }
  auto weight = [&](std::size_t i) { return v[i] * a0.At(start_m + static_cast<double>(i) * step_m); };
  if (options.spatially_uniform) {
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += weight(i);
    return {sum};
  }
  // f_i = e1ᵀ x_i, x_i = Φ x_{i−1} + L w_i. Backward: λ_i = e1 u_i + Φᵀ λ_{i+1}; then
  // ∂/∂w_i = Lᵀ λ_i (i >= 1) and ∂/∂x_0 = λ_0.
  const MaternStep k = MaternStepOf(field.lambda_per_m(), step_m);
  std::vector<double> grad(2 * n, 0.0);
  double l1 = 0.0, l2 = 0.0;
  for (std::size_t i = n; i-- > 0;) {
    const double n1 = weight(i) + (i + 1 < n ? k.phi11 * l1 + k.phi21 * l2 : 0.0);
    const double n2 = i + 1 < n ? k.phi12 * l1 + k.phi22 * l2 : 0.0;
    l1 = n1;
    l2 = n2;
    if (i > 0) {
      grad[2 * i] = k.l11 * l1 + k.l21 * l2;
      grad[2 * i + 1] = k.l22 * l2;
    }
  }
  grad[0] = l1;
  grad[1] = l2;
  return grad;
}

}  // namespace fasp::gp
