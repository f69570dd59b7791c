// Paired Monte Carlo with and without closed-loop estimation, and posterior band
// snapshots (see estimation_study.h).
#include "sim/studies/estimation_study.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

#include "gp/friction_field.h"
#include "gp/normal.h"
#include "results/statistics.h"
#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"

namespace fasp::sim {
namespace {

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

struct RunResult {
  RunMetrics metrics;
  double stop_time_s = kNoValue;
  int observations = 0, abs = 0, slip = 0;
  // z = (μ̂ − truth(x)) / noise_std of the own observations: sums of z and z².
  double abs_z = 0.0, abs_zz = 0.0, slip_z = 0.0, slip_zz = 0.0;
  // The posterior against the truth (TruthScore): sums over the run's moments and points,
  // and the travel after which its error stays below the threshold (NaN: never).
  long moments = 0, points = 0, z_points = 0;
  double prior_ee = 0.0, post_ee = 0.0, z = 0.0, zz = 0.0;
  double settle_m = kNoValue;
};

// The observations the planner has at time t: the file's, then every logged one that has
// arrived by t (a report with its noise at t; reports are logged in file order).
std::vector<gp::FrictionObservation> ObservationsAt(const Scenario& scenario, const RunLog& log, double t,
                                                    std::vector<ObservationRecord>* shown) {
  std::vector<gp::FrictionObservation> obs = scenario.friction.observations;
  std::size_t report_index = 0;
  for (const ObservationRecord& o : log.observations) {
    if (o.time_s > t) continue;
    double noise = o.noise_std;
    if (o.source == "report" && report_index < scenario.reports.size()) {
      noise =
          ReportNoiseStd(scenario.reports[report_index++], scenario.estimation.report_drift_per_sqrt_s, t);
    }
    obs.push_back({o.at_m, o.mu, noise});
    if (shown) {
      ObservationRecord r = o;
      r.noise_std = noise;
      shown->push_back(r);
    }
  }
  return obs;
}

// Scores a run logged with estimation on (TruthScore) into r. `prior` is the field of the
// file's observations; `post` a scratch field of the same prior.
void ScoreRun(const Scenario& scenario, const RunLog& log, const gp::FrictionProfile& truth,
              const TruthScoreOptions& o, const gp::FrictionField& prior, gp::FrictionField* post,
              RunResult* r) {
  if (log.samples.empty()) return;
  const double s0 = log.samples.front().position_m;
  const double end = log.samples.back().position_m;
  const int points = static_cast<int>(std::floor(o.ahead_m)) + 1;
  std::vector<double> rmse, travel;
  std::size_t i = 0;
  for (int j = 0;; ++j) {
    const double d = j * o.step_m;
    if (s0 + d > end) break;
    while (log.samples[i].position_m < s0 + d) ++i;  // the first sample at or past s0 + d
    const double t = log.samples[i].time_s;
    const double ego = log.samples[i].position_m;
    post->ReplaceObservations(ObservationsAt(scenario, log, t, nullptr));
    const gp::PlanningPosterior pp = prior.Posterior(ego);
    const gp::PlanningPosterior qq = post->Posterior(ego);
    double ee = 0.0;
    for (int k = 0; k < points; ++k) {
      const double x = ego + k;
      const double mu = truth.At(x);
      const double e_prior = pp.Mean(x) - mu;
      const double e = qq.Mean(x) - mu;
      r->prior_ee += e_prior * e_prior;
      r->post_ee += e * e;
      ee += e * e;
      if (const double sd = qq.Std(x); sd > 0.0) {
        const double z = e / sd;
        r->z += z;
        r->zz += z * z;
        ++r->z_points;
      }
    }
    r->points += points;
    ++r->moments;
    rmse.push_back(std::sqrt(ee / points));
    travel.push_back(d);
  }
  if (rmse.empty()) return;
  std::size_t first_settled = rmse.size();  // after the last moment at or above the threshold
  while (first_settled > 0 && rmse[first_settled - 1] < o.threshold) --first_settled;
  if (first_settled < rmse.size()) r->settle_m = travel[first_settled];
}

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
  return n ? s / n : kNoValue;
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
  a.abs_z_mean = abs > 0 ? az / abs : kNoValue;
  a.abs_z_rms = abs > 0 ? std::sqrt(azz / abs) : kNoValue;
  a.slip_z_mean = slip > 0 ? sz / slip : kNoValue;
  a.slip_z_rms = slip > 0 ? std::sqrt(szz / slip) : kNoValue;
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
    *mean = *se = kNoValue;
    return;
  }
  *mean = s / n;
  *se = n > 1 ? std::sqrt(std::max(0.0, (ss - n * *mean * *mean) / (n - 1)) / n) : kNoValue;
}

}  // namespace

std::string EstimationBrakingCaveat(const Scenario& scenario) {
  if (!scenario.estimation.enabled || scenario.controller.braking_model != controller::BrakingModel::kPaper)
    return "";
  return "estimation is on with controller.braking_model = \"paper\": its full braking u = -g m_lower "
         "(paper §VII-D-2) brakes less once an ABS observation of a low patch lowers m_lower, and with it "
         "the hit "
         "rate can rise above the risk (Table II, docs/estimation.md); braking_model = \"abs\" does not have "
         "this "
         "flaw";
}

void TruthScoreOptions::Validate() const {
  if (!(ahead_m >= 1.0) || !std::isfinite(ahead_m)) {
    throw std::invalid_argument("truth score: ahead_m = " + std::to_string(ahead_m) +
                                " must be finite and >= 1 m");
  }
  if (!(step_m > 0.0) || !std::isfinite(step_m)) {
    throw std::invalid_argument("truth score: step_m = " + std::to_string(step_m) +
                                " must be finite and > 0");
  }
  if (!(threshold > 0.0) || !std::isfinite(threshold)) {
    throw std::invalid_argument("truth score: threshold = " + std::to_string(threshold) +
                                " must be finite and > 0");
  }
}

StudyRow RunEstimationStudy(const Scenario& scenario, int runs, std::uint64_t seed, int jobs,
                            const TruthScoreOptions& score) {
  score.Validate();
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
    gp::FrictionField scratch(scenario.friction);
    ClosedLoop loop_off(off, field), loop_on(on, field);
    RunOptions ro;
    ro.keep_log = false;
    ro.keep_plans = false;
    RunOptions ro_on = ro;
    ro_on.keep_log = true;  // the plant samples place the scored moments
    for (int k = next++; k < runs; k = next++) {
      const std::uint64_t s = MixSeed(seed, static_cast<std::uint64_t>(k));
      r_off[static_cast<std::size_t>(k)] = Summarise(loop_off.Run(s, k, ro), nullptr);
      const gp::FrictionProfile truth = loop_on.TruthOf(s, k);
      const RunLog log = loop_on.RunOn(truth, s, k, ro_on);
      RunResult& r = r_on[static_cast<std::size_t>(k)];
      r = Summarise(log, &truth);
      ScoreRun(on, log, truth, score, field, &scratch, &r);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();

  StudyRow row;
  row.label = scenario.label.empty() ? scenario.name : scenario.label;
  row.risk = scenario.controller.risk;
  row.truth = scenario.MeasuredTruth() ? "measured (" + std::to_string(scenario.measured_truth->size()) +
                                             " profile" + (scenario.measured_truth->size() == 1 ? ")" : "s)")
                                       : "sampled";
  row.off = Aggregate(r_off);
  row.on = Aggregate(r_on);
  {
    TruthScore& t = row.score;
    double prior_ee = 0.0, post_ee = 0.0, z = 0.0, zz = 0.0;
    long z_points = 0;
    std::vector<double> settle;
    for (const RunResult& r : r_on) {  // in run order: the sums do not depend on the threads
      t.moments += r.moments;
      t.points += r.points;
      prior_ee += r.prior_ee;
      post_ee += r.post_ee;
      z += r.z;
      zz += r.zz;
      z_points += r.z_points;
      if (std::isfinite(r.settle_m)) settle.push_back(r.settle_m);
    }
    t.prior_rmse = t.points ? std::sqrt(prior_ee / t.points) : kNoValue;
    t.posterior_rmse = t.points ? std::sqrt(post_ee / t.points) : kNoValue;
    t.z_mean = z_points ? z / z_points : kNoValue;
    t.z_std = z_points > 1 ? std::sqrt(std::max(0.0, (zz - z_points * t.z_mean * t.z_mean) / (z_points - 1)))
                           : kNoValue;
    t.settled_runs = static_cast<int>(settle.size());
    t.settle_distance_median_m = settle.empty() ? kNoValue : results::Quantile(settle, 0.5);
  }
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
    if (count >= 3)
      t = j == 0 ? 0.0 : t_first + (t_end - t_first) * (j - 1) / (count - 2);
    else if (count == 2)
      t = j == 0 ? 0.0 : t_end;
    BandSnapshot b;
    b.time_s = t;
    // Ego position at t from the plant samples.
    auto it = std::lower_bound(log.samples.begin(), log.samples.end(), t,
                               [](const PlantSample& p, double v) { return p.time_s < v; });
    b.ego_m = (it == log.samples.end() ? log.samples.back() : *it).position_m;
    post.ReplaceObservations(ObservationsAt(scenario, log, t, &b.observations));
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
