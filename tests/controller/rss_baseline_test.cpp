// RSS-like baseline (41)-(44) against a hand computation.
#include "controller/rss_baseline.h"

#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "gp/normal.h"

namespace fc = fasp::controller;
namespace fg = fasp::gp;

namespace {
constexpr double kG = 9.81;

// Spatially uniform friction 0.3 / 0.5: Lower and Upper are the same everywhere, so
// m̄_lower and m_lead(s_lead) are known in closed form.
fg::FrictionField Road() {
  fg::FrictionModelOptions o;
  o.envelope.lower = 0.3;
  o.envelope.upper = 0.5;
  o.spatially_uniform = true;
  return fg::FrictionField(o);
}
}  // namespace

TEST_CASE("baseline: min gap (41) and PD command (44) equal a hand computation") {
  const auto field = Road();
  fc::SupervisorOptions o;
  o.risk = 0.10;
  o.lag_s = 0.2;
  o.actuator_buffer = true;
  o.standstill_gap_m = 2.0;
  o.lead_friction = fc::LeadFriction::kUpper;
  const double a0 = 0.1 / fg::NormalQuantile(0.975), z = fg::NormalQuantile(0.9);
  const double lower = 0.4 - z * a0, upper = 0.4 + z * a0;
  fc::RssInputs in{100.0, 70.0 / 3.6, 130.0, 50.0 / 3.6};
  const auto out = fc::RssBaselineCommand(o, 15.0, 0.2, field, in);
  const double v = in.ego_speed_mps, vl = in.lead_speed_mps;
  const double dmin = (v * v / lower - vl * vl / upper) / (2 * kG) + v * 0.2 + 2.0;
  CHECK(out.mean_lower_bound == Approx(lower).epsilon(1e-12));
  CHECK(out.lead_friction == Approx(upper).epsilon(1e-12));
  CHECK(out.min_distance_m == Approx(dmin).epsilon(1e-12));
  CHECK(out.distance_m == 30.0);
  REQUIRE(out.active);
  const double pd = 15.0 * (30.0 - dmin) + 0.2 * (vl - v);
  CHECK(out.command_mps2 == Approx(std::max(pd, -lower * kG)).epsilon(1e-12));
  CHECK(out.command_mps2 == Approx(-lower * kG));  // large gap error: clipped

  // Small gap error: the PD branch is not clipped. Equal speeds, gap 0.1 m short.
  const double ve = 60.0 / 3.6;
  const double dmin2 = (ve * ve / lower - ve * ve / upper) / (2 * kG) + ve * 0.2 + 2.0;
  fc::RssInputs near{100.0, ve, 100.0 + dmin2 - 0.1, ve};
  const auto out2 = fc::RssBaselineCommand(o, 15.0, 0.2, field, near);
  REQUIRE(out2.active);
  CHECK(out2.min_distance_m == Approx(dmin2).epsilon(1e-12));
  CHECK(out2.command_mps2 == Approx(15.0 * -0.1).epsilon(1e-6));

  // Gap above the minimum: no command.
  fc::RssInputs far{100.0, 70.0 / 3.6, 400.0, 50.0 / 3.6};
  const auto out3 = fc::RssBaselineCommand(o, 15.0, 0.2, field, far);
  CHECK_FALSE(out3.active);
  CHECK(out3.command_mps2 == 0.0);

  // Mean lead friction: the lead is assumed to brake less hard (longer lead stopping
  // distance), so the required gap Δs_min is smaller.
  o.lead_friction = fc::LeadFriction::kMean;
  const auto out4 = fc::RssBaselineCommand(o, 15.0, 0.2, field, in);
  CHECK(out4.lead_friction == Approx(0.4));
  CHECK(out4.min_distance_m < out.min_distance_m);
}

TEST_CASE("baseline: m_lower average is the trapezoid mean of (37) over [s, s_lead]") {
  fg::FrictionModelOptions road;
  road.envelope.lower = 0.3;
  road.envelope.upper = 0.5;
  road.envelope.steps.push_back(fg::EnvelopeStep{120.0, 5.0, 0.1, 0.3});
  const fg::FrictionField field(road);
  fc::SupervisorOptions o;
  fc::RssInputs in{100.0, 20.0, 140.0, 15.0};
  const auto out = fc::RssBaselineCommand(o, 15.0, 0.2, field, in);
  // Independent fine midpoint rule.
  const int n = 4000;
  double sum = 0.0;
  for (int k = 0; k < n; ++k) sum += field.Lower(100.0 + (k + 0.5) * 40.0 / n, 100.0, o.risk);
  CHECK(out.mean_lower_bound == Approx(sum / n).epsilon(1e-3));
  CHECK(out.mean_lower_bound < field.Lower(100.0, 100.0, o.risk));
  CHECK(out.mean_lower_bound > field.Lower(140.0, 100.0, o.risk));
}

TEST_CASE("baseline readings: on constant friction the window and the clip point do not matter") {
  const auto field = Road();
  fc::SupervisorOptions o;
  o.standstill_gap_m = 2.0;
  const fc::RssInputs in{100.0, 70.0 / 3.6, 130.0, 50.0 / 3.6};
  fc::RssReading literal;
  const auto a = fc::RssBaselineCommand(o, 15.0, 0.2, field, in, literal);
  for (fc::RssClip clip : {fc::RssClip::kMeanLowerBound, fc::RssClip::kLowerBoundAtEgo}) {
    for (fc::RssWindow window : {fc::RssWindow::kToLead, fc::RssWindow::kToStop}) {
      const auto b = fc::RssBaselineCommand(o, 15.0, 0.2, field, in, fc::RssReading{clip, window});
      INFO(fc::ToString(clip) << " " << fc::ToString(window));
      CHECK(b.mean_lower_bound == Approx(a.mean_lower_bound).epsilon(1e-12));
      CHECK(b.min_distance_m == Approx(a.min_distance_m).epsilon(1e-12));
      CHECK(b.command_mps2 == Approx(a.command_mps2).epsilon(1e-12));
    }
  }
  // Unclipped: the PD value itself, far below −m̄_lower g here.
  const auto u = fc::RssBaselineCommand(o, 15.0, 0.2, field, in, fc::RssReading{fc::RssClip::kNone});
  const double pd = 15.0 * (30.0 - a.min_distance_m) + 0.2 * (in.lead_speed_mps - in.ego_speed_mps);
  CHECK(u.command_mps2 == Approx(pd).epsilon(1e-12));
  CHECK(u.command_mps2 < a.command_mps2);
  CHECK(std::isnan(u.clip_friction));
}

TEST_CASE("baseline readings across a snow → ice step equal a hand computation") {
  // Snow 0.4 ± 0.1 → ice 0.2 ± 0.1 at 150 m with a 1 m sigmoid scale; ego on snow at 100 m,
  // lead at 140 m (still on snow), ice ahead of the lead. Both bounds shift by −0.2, so the
  // amplitude is a0 = 0.1 / z_0.975 everywhere and m_lower(x) = m(x) − z_0.9 a0.
  fg::FrictionModelOptions road;
  road.envelope.lower = 0.3;
  road.envelope.upper = 0.5;
  road.envelope.steps.push_back(fg::EnvelopeStep{150.0, 1.0, 0.1, 0.3});
  const fg::FrictionField field(road);
  fc::SupervisorOptions o;
  o.risk = 0.10;
  o.standstill_gap_m = 2.0;
  o.lag_s = 0.15;
  o.actuator_buffer = true;
  const double z = 1.2815515655446004, a0 = 0.1 / 1.959963984540054;
  auto mean = [](double x) { return 0.4 - 0.2 / (1.0 + std::exp(-(x - 150.0) / 1.0)); };
  auto lower = [&](double x) { return mean(x) - z * a0; };
  auto average = [&](double from, double to) {  // fine midpoint rule
    const int n = 200000;
    double sum = 0.0;
    for (int k = 0; k < n; ++k) sum += lower(from + (k + 0.5) * (to - from) / n);
    return sum / n;
  };
  const double v = 20.0, vl = 15.0;
  const fc::RssInputs in{100.0, v, 140.0, vl};
  const double m_lead = mean(140.0) + z * a0;  // (38) at the lead
  auto dmin = [&](double mbar) { return (v * v / mbar - vl * vl / m_lead) / (2 * kG) + v * 0.15 + 2.0; };

  // As written: window [s, s_lead], clip −m̄_lower g.
  const auto lit = fc::RssBaselineCommand(o, 15.0, 0.2, field, in, fc::RssReading{});
  const double mbar_lead = average(100.0, 140.0);
  CHECK(lit.lead_friction == Approx(m_lead).epsilon(1e-12));
  CHECK(lit.mean_lower_bound == Approx(mbar_lead).epsilon(1e-5));
  CHECK(lit.min_distance_m == Approx(dmin(mbar_lead)).epsilon(1e-5));
  REQUIRE(lit.active);
  CHECK(lit.command_mps2 == Approx(-lit.mean_lower_bound * kG).epsilon(1e-12));

  // Window to the ego's stopping point of (29): [s, s_lead + V_L²/(2 g m_lead) − Δd_min],
  // which reaches onto the ice: a smaller m̄_lower and a larger Δs_min.
  const auto stop = fc::RssBaselineCommand(
      o, 15.0, 0.2, field, in, fc::RssReading{fc::RssClip::kMeanLowerBound, fc::RssWindow::kToStop});
  const double end = 140.0 + vl * vl / (2 * kG * m_lead) - 2.0;
  CHECK(stop.window_end_m == Approx(end).epsilon(1e-12));
  CHECK(stop.mean_lower_bound == Approx(average(100.0, end)).epsilon(1e-4));
  CHECK(stop.mean_lower_bound < lit.mean_lower_bound);
  CHECK(stop.min_distance_m == Approx(dmin(stop.mean_lower_bound)).epsilon(1e-12));
  CHECK(stop.min_distance_m > lit.min_distance_m);

  // Clip at the ego's own lower bound (snow): brakes harder than the averaged clip.
  const auto ego = fc::RssBaselineCommand(
      o, 15.0, 0.2, field, in, fc::RssReading{fc::RssClip::kLowerBoundAtEgo, fc::RssWindow::kToLead});
  CHECK(ego.clip_friction == Approx(lower(100.0)).epsilon(1e-12));
  CHECK(ego.min_distance_m == Approx(lit.min_distance_m).epsilon(1e-12));
  CHECK(ego.command_mps2 == Approx(-lower(100.0) * kG).epsilon(1e-12));
  CHECK(ego.command_mps2 < lit.command_mps2);
}

TEST_CASE("baseline m̄_lower under occlusion equals the trapezoid rule on the per-point bound") {
  // The "to_stop" window reaches past the lead, where the held prior is constant: the
  // average takes those points once; it must equal the plain trapezoid rule on
  // FrictionField::Lower at every point, bit for bit (step and camera ramp: m_lower varies).
  fg::FrictionModelOptions road;
  road.envelope.lower = 0.3;
  road.envelope.upper = 0.5;
  road.envelope.steps.push_back(fg::EnvelopeStep{150.0, 4.0, 0.1, 0.3});
  road.camera.confidence_at_view = 0.7;
  road.camera.view_distance_m = 80.0;
  const fg::FrictionField field(road);
  fc::SupervisorOptions o;
  o.risk = 0.10;
  o.standstill_gap_m = 2.0;
  for (bool occluded : {false, true}) {
    o.occlusion = occluded;
    for (double lead : {120.0, 147.0, 160.0}) {
      const fc::RssInputs in{100.0, 20.0, lead, 15.0};
      const auto out = fc::RssBaselineCommand(
          o, 15.0, 0.2, field, in, fc::RssReading{fc::RssClip::kMeanLowerBound, fc::RssWindow::kToStop});
      const double hold = occluded ? lead : fg::kNoHold;
      const double a = in.ego_position_m, b = out.window_end_m;
      REQUIRE(b > lead);
      const int cells = std::max(1, static_cast<int>(std::ceil((b - a) / fc::kRssAverageStep_m)));
      const double h = (b - a) / cells;
      double sum = 0.0;
      for (int k = 0; k <= cells; ++k)
        sum += ((k == 0 || k == cells) ? 0.5 : 1.0) * field.Lower(a + k * h, a, o.risk, hold);
      INFO("occluded " << occluded << " lead " << lead);
      CHECK(out.mean_lower_bound == sum * h / (b - a));
    }
  }
}
