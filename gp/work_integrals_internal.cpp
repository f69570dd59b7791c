// Panel quadrature and the semi-separable Matérn-3/2 sweep behind the friction-work
// statistics (22)-(23); see work_integrals_internal.h for the method.
#include "gp/work_integrals_internal.h"

#include <algorithm>
#include <cmath>

namespace fasp::gp::internal {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Largest λh of a Matérn panel. With 8 nodes, λh <= 2 and the pole ratio below, the
// work std agrees with a 12-node, λh <= 1, ratio 0.5 sweep to <= 3e-12 relative on the
// test cases (camera 0.05..0.6, sigmoids 1e-4..5 m wide, ℓ = 2..200 m), and with the
// brute-force double sums of the tests to their own accuracy (~1e-10).
constexpr double kMaxLambdaPanel = 2.0;
// Longest panel of the plain Gauss–Legendre amplitude integral [m].
constexpr double kMaxPlainPanel = 50.0;
// Panel length / distance to the nearest complex pole of a(s): 0.75 for the sweep
// (integration matrix converges like ρ^{−n}), 1 for plain Gauss–Legendre (ρ^{−2n}).
constexpr double kPoleRatioSweep = 0.75;
constexpr double kPoleRatioPlain = 1.0;
// Shortest panel [m] (guards against a degenerate sigmoid width).
constexpr double kMinPanel = 1e-9;
// A sigmoid further than this many widths from an interval is constant to ~2e-16.
constexpr double kFlatSigmoidWidths = 36.0;

PanelRule BuildRule() {
  PanelRule rule{};
  constexpr int n = kPanelNodes;
  double x[n], w[n];
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int iter = 0; iter < 100; ++iter) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::fabs(dz) < 1e-16) break;
    }
    x[i] = z;
    w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
  // cos(...) runs from +1 down; map to (0, 1) ascending.
  for (int i = 0; i < n; ++i) {
    rule.node[i] = 0.5 * (1.0 - x[i]);
    rule.weight[i] = 0.5 * w[i];
  }
  auto lagrange = [&](int k, double xi) {
    double v = 1.0;
    for (int j = 0; j < n; ++j) {
      if (j != k) v *= (xi - rule.node[j]) / (rule.node[k] - rule.node[j]);
    }
    return v;
  };
  // ℓ_k has degree n − 1, so the n-point rule on [0, node[m]] integrates it exactly.
  for (int m = 0; m < n; ++m) {
    for (int k = 0; k < n; ++k) {
      double sum = 0.0;
      for (int j = 0; j < n; ++j) {
        sum += rule.weight[j] * lagrange(k, rule.node[m] * rule.node[j]);
      }
      rule.cumulative[m][k] = rule.node[m] * sum;
    }
  }
  return rule;
}

struct Pole {
  double re_m;
  double im_m;
  double valid_from_m;  // applies to panels starting in [valid_from, valid_to)
  double valid_to_m;
};

// Panels of [from, to] in the sweep coordinate u = direction · s, cut at the kinks and
// jumps of a(s) and at `extra` positions, graded near the poles of a(s).
class PanelGrid {
 public:
  PanelGrid(const AmplitudeModel& amplitude, double from_m, double to_m, int direction, double max_panel_m,
            double pole_ratio, std::span<const double> extra_m)
      : amplitude_(amplitude),
        direction_(direction),
        begin_(direction > 0 ? from_m : -to_m),
        end_(direction > 0 ? to_m : -from_m),
        max_panel_m_(max_panel_m),
        pole_ratio_(pole_ratio),
        extra_m_(extra_m) {}

  double begin() const { return begin_; }
  double end() const { return end_; }
  double ToS(double u) const { return direction_ * u; }

  // End of the panel starting at x0; *at_break tells whether it is a cut point.
  double Next(double x0, bool* at_break) const {
    const double eps = 1e-12 * std::max(1.0, std::fabs(x0));
    double xb = end_;
    auto consider = [&](double s) {
      const double u = direction_ * s;
      if (u > x0 + eps && u < xb) xb = u;
    };
    for (const AmplitudeStep& step : amplitude_.steps) {
      if (step.delta != 0.0) consider(step.at_m);
    }
    if (amplitude_.camera) {
      consider(amplitude_.ego_m);
      consider(amplitude_.ego_m + amplitude_.view_m);
    }
    for (double s : extra_m_) consider(s);
    if (std::isfinite(amplitude_.hold_m)) consider(amplitude_.hold_m);

    double hmax = max_panel_m_;
    // Beyond the hold a(s) is constant: no poles to grade towards (the cut at the hold
    // keeps every panel on one side of it).
    const double s0 = ToS(x0);
    const bool held = direction_ > 0 ? s0 >= amplitude_.hold_m - eps : s0 > amplitude_.hold_m + eps;
    if (held) {
      const double gap = xb - x0;
      const double pieces = std::ceil(gap / hmax);
      *at_break = pieces <= 1.0;
      if (pieces <= 1.0) return xb;
      if (pieces <= 2.0) return x0 + 0.5 * gap;
      return x0 + hmax;
    }
    for (const AmplitudeStep& step : amplitude_.steps) {
      if (step.delta != 0.0 && step.width_m > 0.0) {
        hmax = std::min(hmax, PoleLimit(x0, direction_ * step.at_m, kPi * step.width_m));
      }
    }
    if (amplitude_.camera && amplitude_.slope_per_m > 0.0) {
      const double lo = amplitude_.ego_m, hi = amplitude_.ego_m + amplitude_.view_m;
      const bool inside = direction_ > 0 ? (x0 >= lo && x0 < hi) : (x0 >= -hi && x0 < -lo);
      if (inside) {
        const double pole = amplitude_.ego_m + 1.0 / amplitude_.slope_per_m;
        hmax = std::min(hmax, PoleLimit(x0, direction_ * pole, 0.0));
      }
    }
    hmax = std::max(hmax, kMinPanel);
    const double gap = xb - x0;
    const double pieces = std::ceil(gap / hmax);
    if (pieces <= 1.0) {
      *at_break = true;
      return xb;
    }
    *at_break = false;
    if (pieces <= 2.0) return x0 + 0.5 * gap;  // avoid a sliver before the cut
    return x0 + hmax;
  }

 private:
  // Longest h with h <= ratio · dist([x0, x0 + h], re + i·im).
  double PoleLimit(double x0, double re, double im) const {
    const double k = pole_ratio_;
    if (re <= x0) return k * std::hypot(x0 - re, im);
    const double d = re - x0;
    if (d <= k * im) return k * im;
    if (k == 1.0) return 0.5 * (d * d + im * im) / d;  // h² = (d − h)² + im²
    const double k2 = k * k;
    return k * (-k * d + std::sqrt(k2 * d * d + (1.0 - k2) * (d * d + im * im))) / (1.0 - k2);
  }

  const AmplitudeModel& amplitude_;
  int direction_;
  double begin_;
  double end_;
  double max_panel_m_;
  double pole_ratio_;
  std::span<const double> extra_m_;
};

}  // namespace

const PanelRule& GetPanelRule() {
  static const PanelRule rule = BuildRule();
  return rule;
}

bool AmplitudeModel::ConstantOn(double from_m, double to_m) const {
  to_m = std::min(to_m, hold_m);  // constant beyond the hold
  if (!(to_m > from_m)) return true;
  if (camera && !(to_m <= ego_m || from_m >= ego_m + view_m)) return false;
  for (const AmplitudeStep& step : steps) {
    if (step.delta == 0.0) continue;
    if (step.width_m == 0.0) {
      if (from_m < step.at_m && step.at_m <= to_m) return false;
    } else if (!((from_m - step.at_m) / step.width_m > kFlatSigmoidWidths ||
                 (to_m - step.at_m) / step.width_m < -kFlatSigmoidWidths)) {
      return false;
    }
  }
  return true;
}

double AmplitudeIntegral(const AmplitudeModel& amplitude, double from_m, double to_m,
                         std::span<const double> extra_breakpoints_m) {
  if (!(to_m > from_m)) return 0.0;
  if (amplitude.ConstantOn(from_m, to_m)) return amplitude.At(to_m) * (to_m - from_m);
  const PanelRule& rule = GetPanelRule();
  const PanelGrid grid(amplitude, from_m, to_m, +1, kMaxPlainPanel, kPoleRatioPlain, extra_breakpoints_m);
  double total = 0.0;
  double x0 = grid.begin();
  while (x0 < grid.end()) {
    bool at_break = false;
    const double x1 = grid.Next(x0, &at_break);
    const double h = x1 - x0;
    double sum = 0.0;
    for (int k = 0; k < kPanelNodes; ++k) {
      sum += rule.weight[k] * amplitude.At(x0 + h * rule.node[k]);
    }
    total += h * sum;
    x0 = x1;
  }
  return total;
}

MaternSweepResult MaternSweep(const AmplitudeModel& amplitude, double from_m, double to_m,
                              double lambda_per_m, int direction, std::span<const double> extra_breakpoints_m,
                              std::span<const double> record_m, Moments* records) {
  MaternSweepResult result;
  if (!(to_m > from_m)) return result;
  const PanelRule& rule = GetPanelRule();
  const double lambda = lambda_per_m;
  const PanelGrid grid(amplitude, from_m, to_m, direction, kMaxLambdaPanel / lambda, kPoleRatioSweep,
                       extra_breakpoints_m);
  double p = 0.0, q = 0.0, twice_half = 0.0;
  double x0 = grid.begin();
  while (x0 < grid.end()) {
    bool at_break = false;
    const double x1 = grid.Next(x0, &at_break);
    const double h = x1 - x0;
    double a[kPanelNodes], em[kPanelNodes], g1[kPanelNodes], g2[kPanelNodes];
    double g1_full = 0.0, g2_full = 0.0;
    for (int k = 0; k < kPanelNodes; ++k) {
      const double sigma = h * rule.node[k];
      a[k] = amplitude.At(grid.ToS(x0 + sigma));
      em[k] = std::exp(-lambda * sigma);
      g1[k] = a[k] / em[k];  // a(s) e^{λσ}
      g2[k] = sigma * g1[k];
      g1_full += rule.weight[k] * g1[k];
      g2_full += rule.weight[k] * g2[k];
    }
    g1_full *= h;
    g2_full *= h;
    double sum = 0.0;
    for (int m = 0; m < kPanelNodes; ++m) {
      double c1 = 0.0, c2 = 0.0;
      for (int k = 0; k < kPanelNodes; ++k) {
        c1 += rule.cumulative[m][k] * g1[k];
        c2 += rule.cumulative[m][k] * g2[k];
      }
      c1 *= h;
      c2 *= h;
      const double tau = h * rule.node[m];
      // F(t) = e^{−λτ}[(1 + λτ)(P + G1(τ)) + λ(Q − G2(τ))]
      const double f = em[m] * ((1.0 + lambda * tau) * (p + c1) + lambda * (q - c2));
      sum += rule.weight[m] * a[m] * f;
    }
    twice_half += h * sum;
    const double eh = std::exp(-lambda * h);
    q = eh * (q + h * p + h * g1_full - g2_full);
    p = eh * (p + g1_full);
    x0 = x1;
    if (at_break && records != nullptr) {
      const double eps = 1e-12 * std::max(1.0, std::fabs(x0));
      for (std::size_t j = 0; j < record_m.size(); ++j) {
        if (std::fabs(grid.ToS(x0) - record_m[j]) <= eps) records[j] = Moments{p, q};
      }
    }
  }
  result.double_integral = 2.0 * twice_half;
  result.end = Moments{p, q};
  return result;
}

int CountPanels(const AmplitudeModel& amplitude, double from_m, double to_m, double lambda_per_m,
                std::span<const double> extra_breakpoints_m) {
  if (!(to_m > from_m)) return 0;
  const PanelGrid grid(amplitude, from_m, to_m, +1, kMaxLambdaPanel / lambda_per_m, kPoleRatioSweep,
                       extra_breakpoints_m);
  int count = 0;
  double x0 = grid.begin();
  while (x0 < grid.end()) {
    bool at_break = false;
    x0 = grid.Next(x0, &at_break);
    ++count;
  }
  return count;
}

}  // namespace fasp::gp::internal
