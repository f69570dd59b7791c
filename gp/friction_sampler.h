// Sampling true friction for Monte Carlo (§IX, §X): from the physical prior (amplitude
// a0, no camera inflation, observations ignored) on a regular grid, from an explicit
// seed. Spatially uniform: one standard normal per run, μ(s) = m(s) + a0(s) ξ. Samples
// below 0 are clipped to 0 (no road has negative friction).
// Matérn-3/2: exact 2-state state-space recursion (Hartikainen & Särkkä 2010), O(n).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gp/friction_field.h"

namespace fasp::gp {

/// A friction realisation on a regular grid; linear interpolation between nodes,
/// held constant outside the grid.
struct FrictionProfile {
  double start_m = 0.0;
  double step_m = 0.5;
  std::vector<double> mu;
  /// Inline: the plant and the lead read it several times per 1 ms step.
  double At(double s_m) const {
    if (mu.empty()) ThrowEmpty();
    const double x = (s_m - start_m) / step_m;
    if (!(x > 0.0)) return mu.front();
    const double last = static_cast<double>(mu.size() - 1);
    if (x >= last) return mu.back();
    const std::size_t i = static_cast<std::size_t>(x);
    const double f = x - static_cast<double>(i);
    return mu[i] + f * (mu[i + 1] - mu[i]);
  }
  double min() const;
  double mean() const;

 private:
  [[noreturn]] static void ThrowEmpty();
};

/// Draws one realisation on the nodes start_m + i·step_m, i = 0..n−1, the last node at
/// or just beyond end_m, from `seed` (std::mt19937_64 + NormalRng, see normal_rng.h:
/// the same seed gives the same profile on every platform and standard library).
/// Uses options.envelope, confidence_level, length_scale_m and spatially_uniform only.
/// Throws std::invalid_argument for invalid options, end_m < start_m or step_m <= 0.
FrictionProfile SampleTrueFriction(const FrictionModelOptions& options, double start_m, double end_m,
                                   double step_m, std::uint64_t seed);

/// A measured profile on the nodes SampleTrueFriction(·, start_m, end_m, step_m, ·) uses:
/// the points (s_m[i], mu[i]) (s_m strictly increasing, at least one) joined linearly,
/// held constant before the first and after the last. Throws std::invalid_argument for an
/// invalid grid, sizes that differ, no point or positions that do not increase.
FrictionProfile ProfileOnGrid(std::span<const double> s_m, std::span<const double> mu, double start_m,
                              double end_m, double step_m);

/// The standard normal inputs of a realisation ("innovations"), for importance sampling:
/// SampleTrueFriction(o, a, b, h, seed) equals TrueFrictionFromInnovations(o, a, b, h,
/// DrawInnovations(TruthInnovationCount(o, a, b, h), seed)) bit for bit. Their order: one
/// ξ when spatially uniform; else the initial state [f, f'/λ], then the two innovations of
/// each step, 2 per node in all.
std::size_t TruthInnovationCount(const FrictionModelOptions& options, double start_m, double end_m,
                                 double step_m);
/// `count` standard normals from NormalRng(seed), in draw order.
std::vector<double> DrawInnovations(std::size_t count, std::uint64_t seed);
/// The realisation with inputs z (size TruthInnovationCount); affine in z before the clip at 0.
/// Throws std::invalid_argument when z has the wrong size.
FrictionProfile TrueFrictionFromInnovations(const FrictionModelOptions& options, double start_m, double end_m,
                                            double step_m, std::span<const double> z);
/// Node weights c of the integral of the piecewise-linear profile on the nodes start + i·step
/// (n nodes) over [from_m, to_m]: ∫ μ = Σ c_i μ_i exactly (held constant outside the grid).
std::vector<double> NodeIntegralWeights(double start_m, double step_m, std::size_t n, double from_m,
                                        double to_m);
/// ∂/∂z of Σ_i v_i (μ_i − m(s_i)) for the unclipped realisation (a linear functional of z):
/// with v = g·NodeIntegralWeights it is the gradient of the friction work over the window.
/// v has one entry per node. O(n) (the adjoint of the state-space recursion).
std::vector<double> TruthFunctionalGradient(const FrictionModelOptions& options, double start_m, double end_m,
                                            double step_m, std::span<const double> v);

}  // namespace fasp::gp
