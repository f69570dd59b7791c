// Sampling true friction for Monte Carlo (§IX, §X): from the physical prior (amplitude
// a0, no camera inflation, observations ignored) on a regular grid, from an explicit
// seed. Spatially uniform: one standard normal per run, μ(s) = m(s) + a0(s) ξ. Samples
// below 0 are clipped to 0 (no road has negative friction).
// Matérn-3/2: exact 2-state state-space recursion (Hartikainen & Särkkä 2010), O(n).
#pragma once

#include <cstdint>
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
FrictionProfile SampleTrueFriction(const FrictionModelOptions& options, double start_m,
                                   double end_m, double step_m, std::uint64_t seed);

}  // namespace fasp::gp
