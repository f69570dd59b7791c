// The shared-road gap functional (S1) and the ACC terminal bound (S2); see shared_road.h
// and docs/acc_shared_road.md.
#include "controller/shared_road.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "controller/tail_constraint.h"

namespace fasp::controller {
namespace {

// Var W over the interval between p and q, whatever their order [J²/kg²].
double IntervalVariance(const gp::PlanningPosterior& post, double p, double q) {
  const double sd = post.Work(std::min(p, q), std::max(p, q)).std_J_per_kg;
  return sd * sd;
}

// W(p, q) with its sign (mean) and the std of the unsigned interval.
gp::WorkStats SignedWork(const gp::PlanningPosterior& post, double p, double q) {
  gp::WorkStats w = post.Work(std::min(p, q), std::max(p, q));
  if (q < p) w.mean_J_per_kg = -w.mean_J_per_kg;
  return w;
}

}  // namespace

GapFunctional SharedRoadGapWork(const gp::FrictionField& field, double ego_m, double from_m, double lead_m,
                                double stop_m, double window_m, double hold_beyond_m) {
  const gp::PosteriorRef post(field, ego_m, hold_beyond_m);
  GapFunctional f;
  f.gap = SignedWork(*post, from_m, lead_m);
  if (window_m > 0.0) {
    const double c = stop_m - window_m, d = stop_m;
    f.window = post->Work(c, d);
    const double a = from_m, b = lead_m;
    f.covariance_J2_per_kg2 = 0.5 * (IntervalVariance(*post, a, d) + IntervalVariance(*post, b, c) -
                                     IntervalVariance(*post, a, c) - IntervalVariance(*post, b, d));
  }
  const double vg = f.gap.std_J_per_kg * f.gap.std_J_per_kg;
  const double vw = f.window.std_J_per_kg * f.window.std_J_per_kg;
  f.total.mean_J_per_kg = f.gap.mean_J_per_kg - f.window.mean_J_per_kg;
  // The four-variance covariance cancels digits when the intervals are long against their
  // distance; a variance is never negative.
  f.total.std_J_per_kg = std::sqrt(std::max(0.0, vg + vw - 2.0 * f.covariance_J2_per_kg2));
  return f;
}

TailStats ComputeSharedRoadTail(const SupervisorOptions& options, const gp::FrictionField& field,
                                double ego_m, double lead_m, double lead_speed_mps, double lead_stop_m,
                                double buffer_m, double hold_beyond_m) {
  TailStats t;
  t.active = true;
  t.from_m = ego_m + options.horizon_m;
  t.to_m = lead_m - buffer_m;
  const GapFunctional f =
      SharedRoadGapWork(field, ego_m, t.from_m, t.to_m, lead_stop_m, options.standstill_gap_m, hold_beyond_m);
  t.work = f.total;
  t.terminal_speed_sq_bound = TerminalSpeedSqBound(t.work, lead_speed_mps, options.risk);
  t.terminal_speed_bound_mps = t.terminal_speed_sq_bound >= 0.0 ? std::sqrt(t.terminal_speed_sq_bound)
                                                                : std::numeric_limits<double>::quiet_NaN();
  return t;
}

}  // namespace fasp::controller
