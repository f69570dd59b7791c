// The scene of one video frame (see builders.h): at simulated time t, the last plant sample
// and control update at or before t; the road window around the ego with the true friction
// in 0.5 m cells, the friction envelopes (8)-(10) and the bound m_lower (37) of the current
// plan, the MPC prediction and its terminal (tail) bound, and the traces so far; when the
// update in force has no plan, the reason for the legend.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "scene/bands.h"
#include "scene/builders.h"

namespace fasp::scene {

namespace {

// Road window around the ego [m] (assumption: 20 m behind, 100 m ahead covers the MPC
// horizon, the tail and a stop point at AEB distances).
constexpr double kBehind_m = 20.0, kAhead_m = 100.0;
// Friction cells of the road strip [m] and samples of the friction-ahead panel
// (assumption: finer than any envelope transition we ship, cheap to draw).
constexpr double kCell_m = 0.5;
constexpr int kFrictionSamples = 241;
// At most this many points per live trace (older samples are strided; simplification in
// the painter makes the rest free).
constexpr std::size_t kMaxTracePoints = 3000;

std::size_t SampleAt(const sim::RunLog& log, double t_s) {
  auto it = std::upper_bound(log.samples.begin(), log.samples.end(), t_s,
                             [](double t, const sim::PlantSample& p) { return t < p.time_s; });
  return it == log.samples.begin() ? 0 : static_cast<std::size_t>(it - log.samples.begin() - 1);
}

std::string Metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f m", v);
  return buf;
}

/// Why the update in force has no plan to draw (legend lines), or nothing when it has one.
/// The supervisor commands full braking −g m_lower(s) in its full-braking mode and whenever
/// a solve fails or the problem is certainly infeasible (controller/supervisor.h); the RSS
/// baseline never plans.
std::vector<std::string> NoPlanReason(const sim::ControlRecord& c, const sim::Scenario& sc) {
  using results::ControlMode;
  using results::SolverStatus;
  if (!c.plan.empty()) return {};
  if (c.mode == ControlMode::kRss) return {"no MPC plan: RSS baseline (41)-(44)"};
  if (c.mode == ControlMode::kFullBraking) {
    const double below = sc.controller.full_braking_below_m;
    if (c.available_distance_m < below) {
      return {"no MPC plan: full braking",
              "(S*_eff " + Metres(c.available_distance_m) + " < " + Metres(below) + ")"};
    }
    return {"no MPC plan: full braking", "(V below V_min)"};
  }
  if (c.fallback) {
    const char* why = "solver failure";
    switch (c.status) {
      case SolverStatus::kInfeasible:
        why = "infeasible";
        break;
      case SolverStatus::kIterationLimit:
        why = "iteration limit";
        break;
      case SolverStatus::kNonFinite:
        why = "non-finite values";
        break;
      default:
        break;
    }
    return {std::string("no MPC plan: ") + why, "→ full-braking fallback"};
  }
  return {"no MPC plan in the log"};
}

const sim::ControlRecord* ControlAt(const sim::RunLog& log, double t_s) {
  auto it = std::upper_bound(log.controls.begin(), log.controls.end(), t_s,
                             [](double t, const sim::ControlRecord& c) { return t < c.time_s; });
  return it == log.controls.begin() ? nullptr : &*(it - 1);
}

}  // namespace

FrameScene BuildFrameScene(const sim::RunLog& log, const sim::Scenario& sc, double t_s) {
  if (log.samples.empty()) throw std::invalid_argument("BuildFrameScene: the log has no plant samples");
  const bool aeb = sc.mode == sim::Mode::kAeb;
  const std::size_t si = SampleAt(log, t_s);
  const sim::PlantSample& p = log.samples[si];
  const sim::ControlRecord* c = ControlAt(log, t_s);
  FrameScene f;
  f.aeb = aeb;
  f.time_s = p.time_s;
  f.mode = c ? std::string(results::ToString(c->mode)) : std::string();
  f.risk = sc.controller.risk;
  if (!aeb) f.gap_m = p.gap_m;
  f.abs_active = p.abs_active;
  f.scenario_name = log.scenario_name;
  f.run_index = log.run_index;

  const double x0 = p.position_m - kBehind_m, x1 = p.position_m + kAhead_m;
  f.road_x = {x0, x1};
  const int n = static_cast<int>((x1 - x0) / kCell_m);
  f.cell_edges_m.resize(static_cast<std::size_t>(n) + 1);
  f.cell_mu.resize(static_cast<std::size_t>(n));
  for (int i = 0; i <= n; ++i) f.cell_edges_m[i] = x0 + kCell_m * i;
  for (int i = 0; i < n; ++i) {
    f.cell_mu[i] =
        log.true_friction.mu.empty() ? kNaN : log.true_friction.At(f.cell_edges_m[i] + 0.5 * kCell_m);
  }
  if (aeb) f.stop_m = sc.aeb.stop_at_m;
  if (c && c->has_tail) f.tail_from_m = c->tail_from_m;
  f.ego = {p.position_m, p.speed_mps, p.accel_mps2};
  if (!aeb && std::isfinite(p.lead_position_m))
    f.lead = VehiclePose{p.lead_position_m, p.lead_speed_mps, kNaN};

  // Friction ahead.
  const std::vector<double> s = Linspace(x0, x1, kFrictionSamples);
  f.friction_bands.push_back(EnvelopeBand(sc.friction.envelope, s));
  if (c && !c->posterior_s_m.empty()) {
    // Closed-loop estimation: the planning posterior's bounds at this update
    // (computed by the closed loop from the field it planned with) and the observations.
    Band post;
    post.kind = BandKind::kPosteriorBounds;
    post.level = sc.controller.risk;
    post.x = c->posterior_s_m;
    post.lower = c->posterior_lower;
    post.upper = c->posterior_upper;
    f.friction_bands.push_back(std::move(post));
  }
  for (const sim::ObservationRecord& o : log.observations) {
    if (o.time_s > p.time_s || o.at_m < x0 || o.at_m > x1) continue;
    f.observations.x.push_back(o.at_m);
    f.observations.y.push_back(o.mu);
    f.observations.lower.push_back(o.mu - 2.0 * o.noise_std);
    f.observations.upper.push_back(o.mu + 2.0 * o.noise_std);
  }
  // Further bands (e.g. an estimator's posterior, BandKind::kPosterior) go here, before the
  // y range below, which covers every band.
  f.truth = TrueFriction(log.true_friction, s);
  if (c && !c->plan.empty()) {
    for (const auto& node : c->plan) {
      f.plan_mu_lower.x.push_back(node.s_m);
      f.plan_mu_lower.y.push_back(node.mu_lower);
    }
  }
  double top = 0.2;
  for (const Band& b : f.friction_bands) {
    for (double v : b.upper) top = std::max(top, v);
  }
  for (double v : f.truth.y) top = std::isfinite(v) ? std::max(top, v) : top;
  f.friction_y = {0.0, 1.2 * top};

  // Speed over position so far (strided), the current prediction and the tail bound.
  const std::size_t stride = std::max<std::size_t>(1, (si + 1) / kMaxTracePoints);
  for (std::size_t i = 0; i <= si; i += stride) {
    f.speed_so_far.x.push_back(log.samples[i].position_m);
    f.speed_so_far.y.push_back(log.samples[i].speed_mps);
  }
  f.speed_so_far.x.push_back(p.position_m);
  f.speed_so_far.y.push_back(p.speed_mps);
  // The speed axis covers the whole run (so it does not jump between frames), also where the
  // car accelerates above its initial speed (Table I entered at 40 km/h cruises at ~63 km/h).
  double vmax = sc.initial_speed_mps * 1.1;
  for (const auto& sample : log.samples) vmax = std::max(vmax, sample.speed_mps * 1.1);
  if (!aeb) {
    for (std::size_t i = 0; i <= si; i += stride) {
      if (!std::isfinite(log.samples[i].lead_position_m)) continue;
      f.lead_speed_so_far.x.push_back(log.samples[i].lead_position_m);
      f.lead_speed_so_far.y.push_back(log.samples[i].lead_speed_mps);
      vmax = std::max(vmax, log.samples[i].lead_speed_mps * 1.1);
    }
  }
  f.speed_y = {0.0, vmax};
  if (c && !c->plan.empty()) {
    for (const auto& node : c->plan) {
      f.plan_speed.x.push_back(node.s_m);
      f.plan_speed.y.push_back(node.speed_mps);
    }
  }
  if (c) {
    // The bound (32) holds at the horizon end s + S (the last plan node when there is a
    // plan); it is shown also when no plan meets it.
    if (c->has_tail && std::isfinite(c->terminal_speed_bound_mps)) {
      f.tail_bound = std::make_pair(c->tail_from_m, c->terminal_speed_bound_mps);
    }
    f.no_plan_reason = NoPlanReason(*c, sc);
  }

  // Acceleration over time so far.
  for (std::size_t i = 0; i <= si; i += stride) {
    f.accel.x.push_back(log.samples[i].time_s);
    f.accel.y.push_back(log.samples[i].accel_mps2);
    f.command.y.push_back(log.samples[i].command_mps2);
  }
  f.command.x = f.accel.x;
  f.time_x = {0.0, std::max(1.0, log.samples.back().time_s)};
  return f;
}

RunFrameSource::RunFrameSource(const sim::RunLog& log, const sim::Scenario& scenario)
    : log_(log), scenario_(scenario) {
  if (log.samples.empty()) throw std::invalid_argument("RunFrameSource: the log has no plant samples");
}

double RunFrameSource::end_time_s() const {
  return log_.samples.back().time_s;
}

FrameScene RunFrameSource::At(double t_s) const {
  return BuildFrameScene(log_, scenario_, t_s);
}

}  // namespace fasp::scene
