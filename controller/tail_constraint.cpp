// Tail chance constraint (31)-(34) and the terminal bound (32).
#include "controller/tail_constraint.h"

#include <cmath>
#include <limits>

#include "gp/normal.h"

namespace fasp::controller {

double WorkQuantile(const gp::WorkStats& work, double risk) {
  return work.mean_J_per_kg - gp::NormalQuantile(1.0 - risk) * work.std_J_per_kg;
}

double TerminalSpeedSqBound(const gp::WorkStats& work, double target_speed_mps, double risk) {
  return target_speed_mps * target_speed_mps + 2.0 * WorkQuantile(work, risk);
}

TailStats ComputeTail(const gp::FrictionField& field, double ego_m, double horizon_m, double available_m,
                      double target_speed_mps, double risk, double hold_beyond_m) {
  TailStats t;
  if (!(available_m > horizon_m)) return t;
  t.active = true;
  t.from_m = ego_m + horizon_m;
  t.to_m = ego_m + available_m;
  t.work = field.Work(t.from_m, t.to_m, ego_m, hold_beyond_m);
  t.terminal_speed_sq_bound = TerminalSpeedSqBound(t.work, target_speed_mps, risk);
  t.terminal_speed_bound_mps = t.terminal_speed_sq_bound >= 0.0 ? std::sqrt(t.terminal_speed_sq_bound)
                                                                : std::numeric_limits<double>::quiet_NaN();
  return t;
}

}  // namespace fasp::controller
