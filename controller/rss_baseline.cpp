// RSS-like baseline (§VIII): Δs_min (41), gap and speed errors (42)-(43), PD rule (44),
// with the readings of rss_baseline.h.
#include "controller/rss_baseline.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "controller/stopping_distance.h"

namespace fasp::controller {
namespace {

// (1/(b − a)) ∫_a^b m_lower by the trapezoid rule; m_lower(a) when b <= a.
double AverageLower(const gp::PlanningPosterior& post, double a, double b, double risk) {
  if (!(b > a)) return post.Lower(a, risk);
  const int cells = std::max(1, static_cast<int>(std::ceil((b - a) / kRssAverageStep_m)));
  const double h = (b - a) / cells;
  // The held prior (unconditioned, PlanningPosterior::conditioned) is constant at and
  // beyond the hold: those points (the "to_stop" window under occlusion reaches past the
  // lead) take the value of the first of them, computed once (same bits).
  const bool held_prior = !post.conditioned();
  bool have_held = false;
  double held = 0.0;
  double sum = 0.0;
  for (int k = 0; k <= cells; ++k) {
    const double w = (k == 0 || k == cells) ? 0.5 : 1.0;
    const double x = a + k * h;
    double lower;
    if (held_prior && x >= post.hold_beyond_m()) {
      if (!have_held) {
        held = post.Lower(x, risk);
        have_held = true;
      }
      lower = held;
    } else {
      lower = post.Lower(x, risk);
    }
    sum += w * lower;
  }
  return sum * h / (b - a);
}

}  // namespace

std::string_view ToString(RssClip clip) {
  switch (clip) {
    case RssClip::kMeanLowerBound:
      return "lower_bound";
    case RssClip::kLowerBoundAtEgo:
      return "ego_lower_bound";
    case RssClip::kNone:
      return "none";
  }
  return "?";
}

std::string_view ToString(RssWindow window) {
  return window == RssWindow::kToLead ? "to_lead" : "to_stop";
}

RssOutput RssBaselineCommand(const SupervisorOptions& options, double k1, double k2,
                             const gp::FrictionField& field, const RssInputs& in, const RssReading& reading) {
  const double g = gp::kGravity_mps2;
  const double s = in.ego_position_m;
  const double hold = options.occlusion ? in.lead_position_m : gp::kNoHold;
  const gp::PlanningPosterior post = field.Posterior(s, hold);
  RssOutput out;
  out.distance_m = in.lead_position_m - s;
  const double v = in.ego_speed_mps, vl = in.lead_speed_mps;
  out.window_end_m = in.lead_position_m;
  if (options.lead_friction == LeadFriction::kSharedRoad) {
    // Both cars brake on the road of the gap: one friction for both terms of (41), m̄_lower
    // over the gap [s, s_lead] whatever the window reading, so that (41) reads
    // Δs_min = (V² − V_L²)/(2 g m̄_lower) + V τ_av + Δd_min (docs/acc_shared_road.md).
    out.mean_lower_bound = AverageLower(post, s, out.window_end_m, options.risk);
    out.lead_friction = out.mean_lower_bound;
  } else {
    out.lead_friction = options.lead_friction == LeadFriction::kUpper
                            ? post.Upper(in.lead_position_m, options.risk)
                            : post.Mean(in.lead_position_m);
    if (reading.window == RssWindow::kToStop && out.lead_friction > 0.0) {
      out.window_end_m += vl * vl / (2.0 * g * out.lead_friction) - options.standstill_gap_m;
    }
    out.mean_lower_bound = AverageLower(post, s, out.window_end_m, options.risk);
  }
  out.min_distance_m = (v * v / out.mean_lower_bound - vl * vl / out.lead_friction) / (2.0 * g) +
                       ActuatorBuffer(options, v) + options.standstill_gap_m;  // (41)
  out.active = out.distance_m < out.min_distance_m;
  switch (reading.clip) {
    case RssClip::kMeanLowerBound:
      out.clip_friction = out.mean_lower_bound;
      break;
    case RssClip::kLowerBoundAtEgo:
      out.clip_friction = std::max(0.0, post.Lower(s, options.risk));
      break;
    case RssClip::kNone:
      out.clip_friction = std::numeric_limits<double>::quiet_NaN();
      break;
  }
  if (out.active) {
    const double e = out.distance_m - out.min_distance_m;  // (42)
    const double e_dot = vl - v;                           // (43)
    const double pd = k1 * e + k2 * e_dot;
    out.command_mps2 = reading.clip == RssClip::kNone ? pd : std::max(pd, -out.clip_friction * g);  // (44)
  }
  return out;
}

RssOutput RssBaselineCommand(const SupervisorOptions& options, double k1, double k2,
                             const gp::FrictionField& field, const RssInputs& in, bool clip_at_lower_bound) {
  RssReading reading;
  reading.clip = clip_at_lower_bound ? RssClip::kMeanLowerBound : RssClip::kNone;
  return RssBaselineCommand(options, k1, k2, field, in, reading);
}

}  // namespace fasp::controller
