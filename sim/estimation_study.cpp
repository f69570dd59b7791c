// Paired Monte Carlo with and without closed-loop estimation, and posterior band
// snapshots (see estimation_study.h).
#include "sim/estimation_study.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "gp/friction_field.h"
#include "gp/normal.h"
#include "sim/closed_loop.h"
#include "sim/seeding.h"

namespace fasp::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct RunResult {
  RunMetrics metrics;
  double stop_time_s = kNaN;
  int observations = 0, abs = 0, slip = 0;
  // z = (μ̂ − truth(x)) / noise_std of the own observations: sums of z and z².
  double abs_z = 0.0, abs_zz = 0.0, slip_z = 0.0, slip_zz = 0.0;
};

RunResult Summarise(const RunLog& log, const gp::FrictionProfile* truth) {
  RunResult r;
  r.metrics = log.metrics;
  r.stop_time_s = log.stop_time_s;
  for (const ObservationRecord& o : log.observations) {
    if (o.source == "report") continue;
    ++r.observations;
    const double z = truth ? (o.mu - truth->At(o.at_m)) / o.noise_std : 0.0;
    if (o.source == "abs") {
      ++r.abs;
      r.abs_z += z;
      r.abs_zz += z * z;
    }
    if (o.source == "slip_slope") {
      ++r.slip;
      r.slip_z += z;
      r.slip_zz += z * z;
    }
  }
  return r;
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  int n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  }
  return n ? s / n : kNaN;
}

StudyArm Aggregate(const std::vector<RunResult>& rs) {
  StudyArm a;
  std::vector<double> speed, gap, time, bound;
  double obs = 0.0, abs = 0.0, slip = 0.0, az = 0.0, azz = 0.0, sz = 0.0, szz = 0.0;
  for (const RunResult& r : rs) {
    az += r.abs_z;
    azz += r.abs_zz;
    sz += r.slip_z;
    szz += r.slip_zz;
    ++a.runs;
    a.hits += r.metrics.hit ? 1 : 0;
    a.friction_hits += (r.metrics.hit && r.metrics.friction_event) ? 1 : 0;
    a.fallback_steps += r.metrics.fallback_steps;
    speed.push_back(r.metrics.pre_braking_speed_mps);
    gap.push_back(r.metrics.pre_braking_gap_m);
    time.push_back(r.stop_time_s);
    bound.push_back(r.metrics.friction_bound);
    obs += r.observations;
    abs += r.abs;
    slip += r.slip;
  }
  const double n = std::max(1, a.runs);
  a.hit_rate = a.hits / n;
  a.hit_rate_se = std::sqrt(a.hit_rate * (1.0 - a.hit_rate) / n);
  a.pre_braking_speed_mps = Mean(speed);
  a.pre_braking_gap_m = Mean(gap);
  a.stop_time_s = Mean(time);
  a.friction_bound = Mean(bound);
  a.observations = obs / n;
  a.abs_observations = abs / n;
  a.slip_observations = slip / n;
  a.abs_z_mean = abs > 0 ? az / abs : kNaN;
  a.abs_z_rms = abs > 0 ? std::sqrt(azz / abs) : kNaN;
  a.slip_z_mean = slip > 0 ? sz / slip : kNaN;
  a.slip_z_rms = slip > 0 ? std::sqrt(szz / slip) : kNaN;
  return a;
}

void PairedDiff(const std::vector<double>& on, const std::vector<double>& off, double* mean, double* se) {
  double s = 0.0, ss = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < on.size(); ++i) {
    if (!std::isfinite(on[i]) || !std::isfinite(off[i])) continue;
    const double d = on[i] - off[i];
    s += d;
    ss += d * d;
    ++n;
  }
  if (n == 0) {
    *mean = *se = kNaN;
    return;
  }
  *mean = s / n;
  *se = n > 1 ? std::sqrt(std::max(0.0, (ss - n * *mean * *mean) / (n - 1)) / n) : kNaN;
}

}  // namespace

std::string EstimationBrakingCaveat(const Scenario& scenario) {
  if (!scenario.estimation.enabled || scenario.controller.braking_model != controller::BrakingModel::kPaper) return "";
  return "estimation is on with controller.braking_model = \"paper\": its full braking u = -g m_lower "
         "(paper §VII-D-2) brakes less once an ABS observation of a low patch lowers m_lower, and with it the hit "
         "rate can rise above the risk (Table II, docs/estimation.md); braking_model = \"abs\" does not have this "
         "flaw";
}

StudyRow RunEstimationStudy(const Scenario& scenario, int runs, std::uint64_t seed, int jobs) {
  Scenario off = scenario;
  off.estimation.enabled = false;
  off.reports.clear();
  Scenario on = scenario;
  on.estimation.enabled = true;
  std::vector<RunResult> r_off(static_cast<std::size_t>(runs)), r_on(static_cast<std::size_t>(runs));
  int threads = jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min(threads, runs));
  std::atomic<int> next{0};
  auto worker = [&]() {
    const gp::FrictionField field(scenario.friction);
    ClosedLoop loop_off(off, field), loop_on(on, field);
    RunOptions ro;
    ro.keep_log = false;
    ro.keep_plans = false;
    for (int k = next++; k < runs; k = next++) {
      const std::uint64_t s = MixSeed(seed, static_cast<std::uint64_t>(k));
      r_off[static_cast<std::size_t>(k)] = Summarise(loop_off.Run(s, k, ro), nullptr);
      const gp::FrictionProfile truth = loop_on.SampleTruth(s);
      r_on[static_cast<std::size_t>(k)] = Summarise(loop_on.RunOn(truth, s, k, ro), &truth);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();

  StudyRow row;
  row.label = scenario.label.empty() ? scenario.name : scenario.label;
  row.risk = scenario.controller.risk;
  row.off = Aggregate(r_off);
  row.on = Aggregate(r_on);
  const bool aeb = scenario.mode == Mode::kAeb;
  std::vector<double> a, b, ta, tb;
  for (int k = 0; k < runs; ++k) {
    const RunMetrics& mon = r_on[static_cast<std::size_t>(k)].metrics;
    const RunMetrics& moff = r_off[static_cast<std::size_t>(k)].metrics;
    a.push_back(aeb ? mon.pre_braking_speed_mps : mon.pre_braking_gap_m);
    b.push_back(aeb ? moff.pre_braking_speed_mps : moff.pre_braking_gap_m);
    ta.push_back(r_on[static_cast<std::size_t>(k)].stop_time_s);
    tb.push_back(r_off[static_cast<std::size_t>(k)].stop_time_s);
  }
  PairedDiff(a, b, &row.paired_diff, &row.paired_diff_se);
  PairedDiff(ta, tb, &row.paired_time_diff, &row.paired_time_diff_se);
  return row;
}

std::vector<BandSnapshot> PosteriorSnapshots(const Scenario& scenario, const RunLog& log, int count,
                                             double from_m, double to_m) {
  std::vector<BandSnapshot> out;
  if (count < 1 || log.samples.empty()) return out;
  const gp::FrictionField prior(scenario.friction);
  gp::FrictionField post(scenario.friction);
  const double risk = scenario.controller.risk;
  const double z = gp::NormalQuantile(1.0 - risk);
  const double t_end = log.samples.back().time_s;
  // The first moment is the start (the prior); the others are spread evenly from the first
  // observation to the end, so that they show the posterior as it is learnt (at a steady
  // 60 km/h the first ABS observation comes only after braking starts).
  double t_first = t_end;
  for (const ObservationRecord& o : log.observations) t_first = std::min(t_first, o.time_s);
  for (int j = 0; j < count; ++j) {
    double t = t_end;
    if (count >= 3) t = j == 0 ? 0.0 : t_first + (t_end - t_first) * (j - 1) / (count - 2);
    else if (count == 2) t = j == 0 ? 0.0 : t_end;
    BandSnapshot b;
    b.time_s = t;
    // Ego position at t from the plant samples.
    auto it = std::lower_bound(log.samples.begin(), log.samples.end(), t,
                               [](const PlantSample& p, double v) { return p.time_s < v; });
    b.ego_m = (it == log.samples.end() ? log.samples.back() : *it).position_m;
    std::vector<gp::FrictionObservation> obs = scenario.friction.observations;
    std::size_t report_index = 0;
    for (const ObservationRecord& o : log.observations) {
      if (o.time_s > t) continue;
      double noise = o.noise_std;
      if (o.source == "report" && report_index < scenario.reports.size()) {
        noise = ReportNoiseStd(scenario.reports[report_index++], scenario.estimation.report_drift_per_sqrt_s, t);
      }
      obs.push_back({o.at_m, o.mu, noise});
      ObservationRecord shown = o;
      shown.noise_std = noise;
      b.observations.push_back(shown);
    }
    post.ReplaceObservations(obs);
    const gp::PlanningPosterior pp = prior.Posterior(b.ego_m);
    const gp::PlanningPosterior qq = post.Posterior(b.ego_m);
    for (int i = 0; i <= 240; ++i) {
      const double s = from_m + (to_m - from_m) * i / 240.0;
      b.s_m.push_back(s);
      b.prior_lower.push_back(pp.Mean(s) - z * pp.Std(s));
      b.prior_upper.push_back(pp.Mean(s) + z * pp.Std(s));
      const double m = qq.Mean(s), sd = qq.Std(s);
      b.posterior_mean.push_back(m);
      b.posterior_lower.push_back(m - z * sd);
      b.posterior_upper.push_back(m + z * sd);
    }
    out.push_back(std::move(b));
  }
  return out;
}

}  // namespace fasp::sim
