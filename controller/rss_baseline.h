// RSS-like baseline controller in ACC mode (§VIII, eqs. 41-44): constant-friction
// minimum gap Δs_min (41) and a PD rule on the gap error (42)-(44), k1 = 15, k2 = 0.2
// (§X-B).
//
// Two details of (41)-(44) admit more than one reading, and the Table IV hit rate depends
// on them (measured in docs/rss_baseline.md):
//  - the clip of (44): −m̄_lower g as written (the average lower bound over the window),
//    −m_lower(s) g (the lower bound where the ego is), or none (tyre/ABS limit only);
//  - the window of m̄_lower: [s, s_lead] as written, or the ego's whole stopping stretch
//    [s, s_lead + V_lead²/(2 g m_lead) − Δd_min], i.e. where (29) says the ego must stop
//    (the constant-friction reduction of (29)-(30) that (41) is said to be).
#pragma once

#include <string_view>

#include "controller/supervisor.h"
#include "gp/friction_field.h"

namespace fasp::controller {

struct RssInputs {
  double ego_position_m = 0.0;
  double ego_speed_mps = 0.0;
  double lead_position_m = 0.0;
  double lead_speed_mps = 0.0;
};

struct RssOutput {
  /// a_vd^rss (44) [m/s²].
  double command_mps2 = 0.0;
  /// Δs_min (41) [m].
  double min_distance_m = 0.0;
  /// Δs = s_lead − s (42) [m].
  double distance_m = 0.0;
  /// m̄_lower: spatial average of (37) over the window [-].
  double mean_lower_bound = 0.0;
  /// End of the averaging window [m].
  double window_end_m = 0.0;
  /// m_lead(s_lead): (38) or posterior mean per options.lead_friction; shared_road:
  /// mean_lower_bound (the gap's) [-].
  double lead_friction = 0.0;
  /// The braking limit of the clip, as a friction value (NaN without a clip) [-].
  double clip_friction = 0.0;
  /// true when Δs < Δs_min (the PD branch of (44) is active).
  bool active = false;
};

/// The clip of (44).
enum class RssClip {
  kMeanLowerBound,   // max[k1 e + k2 ė, −m̄_lower g], as written
  kLowerBoundAtEgo,  // max[k1 e + k2 ė, −m_lower(s) g], the bound where the ego brakes
  kNone,             // k1 e + k2 ė; braking limited by the tyres (ABS) only
};
/// The window of m̄_lower in (41) and in the clip.
enum class RssWindow {
  kToLead,  // [s, s_lead], as written
  kToStop,  // [s, s_lead + V_lead²/(2 g m_lead) − Δd_min]: the ego's stopping stretch of (29)
};
struct RssReading {
  RssClip clip = RssClip::kMeanLowerBound;
  RssWindow window = RssWindow::kToLead;
};
/// "lower_bound", "ego_lower_bound", "none" / "to_lead", "to_stop" (scenario keys
/// rss.clip and rss.window).
std::string_view ToString(RssClip clip);
std::string_view ToString(RssWindow window);

/// Grid step of the trapezoid average m̄_lower (assumption: the paper does not say how
/// the average is computed; 0.5 m = δs resolves ℓ = 15 m easily) [m].
inline constexpr double kRssAverageStep_m = 0.5;

/// (41)-(44) from SupervisorOptions: risk α_T for (37)-(38), lead_friction, occlusion (hold
/// at the lead), standstill_gap_m = Δd_min, and the V τ_av term, which is ΔS_act of (30)
/// ((41) is (29)-(30) under constant friction) and so follows options.actuator_buffer.
/// m̄_lower = (1/w) ∫_s^{s+w} m_lower over the window of `reading`, trapezoid rule on a
/// grid of at most kRssAverageStep_m; for a window of length <= 0 it is m_lower(s). The
/// command is clipped per `reading`; 0 when Δs >= Δs_min. One PlanningPosterior (ego s,
/// hold) serves all queries of a call.
RssOutput RssBaselineCommand(const SupervisorOptions& options, double k1, double k2,
                             const gp::FrictionField& field, const RssInputs& in, const RssReading& reading);

/// Compatibility form: `clip_at_lower_bound` true = (44) as written, false = no clip;
/// window [s, s_lead].
RssOutput RssBaselineCommand(const SupervisorOptions& options, double k1, double k2,
                             const gp::FrictionField& field, const RssInputs& in,
                             bool clip_at_lower_bound = true);

}  // namespace fasp::controller
