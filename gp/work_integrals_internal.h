// Quadrature machinery behind the friction-work statistics (22)-(23) / (33)-(34) for a
// nonstationary amplitude a(s) (envelope sigmoids (9)-(10), camera profile (11)-(12)).
//
// The Matérn-3/2 double integral I2 = ∫∫_{[a,c]²} a(s)a(t)k0(|s−t|) has a kink on the
// diagonal, so it is not integrated as a 2-D function. Instead, for t >= s,
//   k0(t − s) = (1 + λ(t − s)) e^{−λ(t−s)},  λ = √3/ℓ,
// is semi-separable, and I2 = 2∫ a(t) F(t) dt with F(t) = ∫_a^t a(s) k0(t − s) ds, which
// is carried forward exactly (the state-space form of Matérn-3/2) through the moments
//   P(x) = ∫_a^x a(s) e^{−λ(x−s)} ds,   Q(x) = ∫_a^x a(s)(x − s) e^{−λ(x−s)} ds,
//   F(x) = P(x) + λ Q(x),  P' = a − λP,  Q' = P − λQ.
// [a, c] is cut into panels at every kink or jump of a(s) (ego, end of the camera view,
// hard steps, observation points) and graded near the complex poles of the sigmoid
// steps and of the camera profile. On each panel a(s) is sampled at kPanelNodes
// Gauss–Legendre nodes; the part of F from inside the panel uses the spectral
// integration matrix of the rule (the integrand a(s)e^{λ(s−p)} is smooth there), the
// part from earlier panels the carried P, Q. Cost: kPanelNodes exponentials and
// 2·kPanelNodes² multiply-adds per panel, no allocation.
#pragma once

#include <limits>
#include <span>

#include "gp/friction_envelope.h"

namespace fasp::gp::internal {

inline constexpr int kPanelNodes = 8;

/// kPanelNodes-point Gauss–Legendre rule on [0, 1] with its integration matrix
/// cumulative[m][k] = ∫_0^{node[m]} ℓ_k(ξ) dξ (ℓ_k: Lagrange basis on the nodes).
struct PanelRule {
  double node[kPanelNodes];
  double weight[kPanelNodes];
  double cumulative[kPanelNodes][kPanelNodes];
};
/// Built once on first use (thread-safe static initialisation), immutable afterwards.
const PanelRule& GetPanelRule();

/// One term of a(s): delta · SigmoidStep(s, at_m, width_m).
struct AmplitudeStep {
  double at_m = 0.0;
  double width_m = 0.0;
  double delta = 0.0;
};

/// a(s) = (base + Σ_k delta_k σ_k(s)) / c_cam(s − ego_m), evaluated at min(s, hold_m)
/// (occlusion: constant beyond hold_m); the camera factor is applied only when `camera`
/// is true (c_view < 1). Cheap to copy (views the step list).
struct AmplitudeModel {
  double base = 0.0;
  std::span<const AmplitudeStep> steps;
  bool camera = false;
  double ego_m = 0.0;
  double view_m = 1.0;
  double slope_per_m = 0.0;  // (1 − c_view)/S_view
  double at_view = 1.0;      // c_view
  double hold_m = std::numeric_limits<double>::infinity();

  double At(double s_m) const {
    if (s_m > hold_m) s_m = hold_m;
    double a = base;
    for (const AmplitudeStep& step : steps) {
      a += step.delta * SigmoidStep(s_m, step.at_m, step.width_m);
    }
    if (camera) {
      const double rho = s_m - ego_m;
      if (rho > 0.0) a /= rho >= view_m ? at_view : 1.0 - slope_per_m * rho;
    }
    return a;
  }
  /// True when a(s) is constant on [from, to] to within ~1e-16 relative (no camera
  /// ramp and no step inside), so closed forms apply.
  bool ConstantOn(double from_m, double to_m) const;
};

/// ∫_{from}^{to} a(s) ds by Gauss–Legendre panels (spatially uniform case).
double AmplitudeIntegral(const AmplitudeModel& amplitude, double from_m, double to_m,
                         std::span<const double> extra_breakpoints_m);

/// Moments P, Q (see file comment) at one position.
struct Moments {
  double p = 0.0;
  double q = 0.0;
};

struct MaternSweepResult {
  /// ∫∫_{[from,to]²} a(s)a(t)k0(|s − t|) ds dt.
  double double_integral = 0.0;
  /// Moments of the whole interval at its far end (forward: at `to`, measured
  /// backwards; backward: at `from`, measured forwards).
  Moments end;
};

/// Runs the sweep over [from, to]. direction +1 carries the moments forward (P(x) over
/// [from, x]); −1 runs mirrored, giving the moments over [x, to] measured from x:
/// P(x) = ∫_x^to a(s) e^{−λ(s−x)} ds. Positions in `record_m` (each strictly inside
/// (from, to), also listed in extra_breakpoints_m) get their moments written to
/// `records` (same order). lambda = √3/ℓ > 0.
MaternSweepResult MaternSweep(const AmplitudeModel& amplitude, double from_m, double to_m,
                              double lambda_per_m, int direction, std::span<const double> extra_breakpoints_m,
                              std::span<const double> record_m, Moments* records);

/// Number of panels the sweep would use on [from, to] (for tests and benchmarks).
int CountPanels(const AmplitudeModel& amplitude, double from_m, double to_m, double lambda_per_m,
                std::span<const double> extra_breakpoints_m);

}  // namespace fasp::gp::internal
