// Tests of the closed-loop friction estimator: on the plant over a range of
// constant and varying true friction, ABS and slip-slope observations separately are
// unbiased within their stated noise (z = (μ̂ − μ(x)) / noise_std has mean ≈ 0 within
// 3 standard errors and a spread not above 1 + tolerance: never overconfident); with
// many observations of a constant road the posterior converges to the truth.
#include "sim/plant/friction_estimator.h"

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "gp/friction_sampler.h"
#include "sim/plant/vehicle_plant.h"

namespace {

using fasp::sim::EstimatedObservation;
using fasp::sim::EstimationOptions;
using fasp::sim::FrictionEstimator;
using fasp::sim::ObservationSource;
using fasp::sim::SensorModel;
using fasp::sim::VehicleParams;
using fasp::sim::VehiclePlant;

fasp::gp::FrictionProfile Constant(double mu) {
  fasp::gp::FrictionProfile p;
  p.start_m = -1000.0;
  p.step_m = 5000.0;
  p.mu = {mu, mu};
  return p;
}

fasp::gp::FrictionModelOptions Prior(double lower, double upper, bool uniform) {
  fasp::gp::FrictionModelOptions o;
  o.envelope.lower = lower;
  o.envelope.upper = upper;
  o.spatially_uniform = uniform;
  o.length_scale_m = 15.0;
  return o;
}

struct ZStats {
  int n = 0;
  double sum = 0.0, sum_sq = 0.0, sum_err = 0.0;
  void Add(double err, double std) {
    ++n;
    const double z = err / std;
    sum += z;
    sum_sq += z * z;
    sum_err += err;
  }
  double mean() const { return sum / n; }
  double sd() const { return std::sqrt(std::max(0.0, sum_sq / n - mean() * mean())); }
};

// Drives the plant with `command(t)` over `truth` and collects observations of `source`.
template <typename Command>
void Drive(const fasp::gp::FrictionProfile& truth, const fasp::gp::FrictionField& prior, double speed_mps,
           double duration_s, std::uint64_t seed, Command command, ObservationSource source, ZStats* stats,
           std::vector<EstimatedObservation>* all = nullptr) {
  EstimationOptions eo;
  eo.enabled = true;
  eo.slip_slope_observations = true;
  VehicleParams params;
  VehiclePlant plant(params);
  plant.Reset(0.0, speed_mps);
  SensorModel sensors(eo, seed);
  FrictionEstimator est(eo, params, prior);
  std::vector<EstimatedObservation> out;
  const double dt = 1e-3;
  for (int k = 0; k * dt < duration_s && plant.speed_mps() > 1.5; ++k) {
    plant.Step(command(k * dt), dt, truth);
    est.Feed(sensors.Read(plant), dt, &out);
  }
  for (const EstimatedObservation& o : out) {
    if (o.source != source) continue;
    stats->Add(o.observation.mu - truth.At(o.observation.at_m), o.observation.noise_std);
    if (all) all->push_back(o);
  }
}

}  // namespace

TEST_CASE("ABS observations are unbiased within their stated noise over mu in [0.2, 1.2]") {
  const fasp::gp::FrictionField prior(Prior(0.1, 1.3, true));
  for (double mu : {0.2, 0.4, 0.6, 0.8, 1.0, 1.2}) {
    ZStats z;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      Drive(
          Constant(mu), prior, 25.0, 10.0, seed, [](double) { return -12.0; }, ObservationSource::kAbs, &z);
    }
    WARN("mu = " << mu << ", n = " << z.n << ", mean z = " << z.mean() << ", sd z = " << z.sd()
                 << ", mean error = " << z.sum_err / z.n);
    REQUIRE(z.n >= 20);
    CHECK(std::fabs(z.mean()) < 3.0 / std::sqrt(z.n) + 0.3);
    CHECK(z.sd() < 1.2);
    CHECK(std::fabs(z.sum_err / z.n) < 0.01);
  }
}

TEST_CASE("ABS observations are unbiased within their stated noise on a sampled Matern road") {
  fasp::gp::FrictionModelOptions po = Prior(0.6, 1.0, false);
  const fasp::gp::FrictionField prior(po);
  ZStats z;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const fasp::gp::FrictionProfile truth = fasp::gp::SampleTrueFriction(po, -20.0, 300.0, 0.25, seed);
    Drive(
        truth, prior, 25.0, 10.0, 100 + seed, [](double) { return -12.0; }, ObservationSource::kAbs, &z);
  }
  WARN("n = " << z.n << ", mean z = " << z.mean() << ", sd z = " << z.sd());
  REQUIRE(z.n >= 100);
  CHECK(std::fabs(z.mean()) < 3.0 * 1.2 / std::sqrt(z.n) + 0.1);
  CHECK(z.sd() < 1.2);
}

TEST_CASE("slip-slope observations are unbiased within their stated noise over mu in [0.3, 1.2]") {
  const fasp::gp::FrictionField prior(Prior(0.1, 1.3, true));
  // Normal driving with some excitation: a gently varying drive demand (never braking).
  auto command = [](double t) { return 0.35 + 0.25 * std::sin(2.0 * 3.14159265358979 * t / 1.5); };
  for (double mu : {0.3, 0.5, 0.8, 1.2}) {
    ZStats z;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      Drive(Constant(mu), prior, 15.0, 12.0, seed, command, ObservationSource::kSlipSlope, &z);
    }
    WARN("mu = " << mu << ", n = " << z.n << ", mean z = " << z.mean() << ", sd z = " << z.sd()
                 << ", mean error = " << z.sum_err / z.n);
    REQUIRE(z.n >= 20);
    CHECK(std::fabs(z.mean()) < 3.0 / std::sqrt(z.n) + 0.3);
    CHECK(z.sd() < 1.2);
  }
}

TEST_CASE("slip-slope observations are unbiased within their stated noise on sampled Matern roads") {
  // The ACC case of Table II: friction varies along the window (snow 0.3-0.5 and damp
  // 0.6-1.0, ℓ = 15 m) and the drive force varies little. Slip then varies with μ at a given
  // force, so a regression of force on slip is biased low; slip on force is not.
  auto command = [](double t) { return 0.25 + 0.2 * std::sin(2.0 * 3.14159265358979 * t / 2.0); };
  for (auto [lower, upper] : {std::pair{0.3, 0.5}, std::pair{0.6, 1.0}}) {
    fasp::gp::FrictionModelOptions po = Prior(lower, upper, false);
    const fasp::gp::FrictionField prior(po);
    ZStats z;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      const fasp::gp::FrictionProfile truth = fasp::gp::SampleTrueFriction(po, -20.0, 400.0, 0.25, seed);
      Drive(truth, prior, 18.0, 14.0, 200 + seed, command, ObservationSource::kSlipSlope, &z);
    }
    WARN("envelope " << lower << "-" << upper << ": n = " << z.n << ", mean z = " << z.mean()
                     << ", sd z = " << z.sd() << ", mean error = " << z.sum_err / z.n);
    REQUIRE(z.n >= 30);
    CHECK(std::fabs(z.mean()) < 3.0 * 1.2 / std::sqrt(z.n) + 0.1);
    CHECK(z.sd() < 1.2);
  }
}

TEST_CASE("slip-slope observations stay unbiased in hard acceleration (nonlinear tyre range)") {
  // 0.5–2.5 m/s² of drive: the rear slip reaches a few per cent, where the radius mismatch
  // ε no longer acts as an intercept (the Gauss–Newton fit of (μ, ε) handles it).
  const fasp::gp::FrictionField prior(Prior(0.1, 1.3, true));
  auto command = [](double t) { return 1.5 + 1.0 * std::sin(2.0 * 3.14159265358979 * t / 3.0); };
  for (double mu : {0.5, 0.8, 1.1}) {
    ZStats z;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      Drive(Constant(mu), prior, 8.0, 5.0, seed, command, ObservationSource::kSlipSlope, &z);
    }
    WARN("mu = " << mu << ", n = " << z.n << ", mean z = " << z.mean() << ", sd z = " << z.sd()
                 << ", mean error = " << z.sum_err / z.n);
    REQUIRE(z.n >= 15);
    CHECK(std::fabs(z.mean()) < 3.0 / std::sqrt(z.n) + 0.3);
    CHECK(z.sd() < 1.2);
  }
}

TEST_CASE("cruise without excitation gives no (or only weak) slip-slope observations") {
  const fasp::gp::FrictionField prior(Prior(0.1, 1.3, true));
  VehicleParams p;
  ZStats z;
  std::vector<EstimatedObservation> obs;
  // Hold speed: the command is exactly the drag (k_d V² at 15 m/s).
  const double hold = p.drag_per_m() * 15.0 * 15.0;
  Drive(
      Constant(0.8), prior, 15.0, 10.0, 5, [&](double) { return hold; }, ObservationSource::kSlipSlope, &z,
      &obs);
  for (const EstimatedObservation& o : obs) CHECK(o.observation.noise_std > 0.1);
}

TEST_CASE("many ABS observations of a constant road: the posterior converges to the truth") {
  for (bool uniform : {true, false}) {
    fasp::gp::FrictionModelOptions po = Prior(0.6, 1.0, uniform);
    const double truth = 0.72;
    std::vector<EstimatedObservation> obs;
    ZStats z;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      Drive(
          Constant(truth), fasp::gp::FrictionField(po), 25.0, 10.0, seed, [](double) { return -12.0; },
          ObservationSource::kAbs, &z, &obs);
    }
    // Four brakings over the same 0–35 m stretch: condition on all of them.
    for (const EstimatedObservation& o : obs) po.observations.push_back(o.observation);
    REQUIRE(po.observations.size() > 100);
    const fasp::gp::FrictionField posterior(po);
    INFO("uniform = " << uniform << ", n = " << po.observations.size());
    const double at = 15.0;
    CHECK(std::fabs(posterior.PosteriorMean(at, 0.0) - truth) < 0.01);
    CHECK(posterior.PosteriorStd(at, 0.0) < 0.01);
    CHECK(posterior.PosteriorStd(at, 0.0) < 0.2 * std::sqrt(posterior.PriorCovariance(at, at, 0.0)));
  }
}

TEST_CASE("the first slip-slope window after the TCS lets go is unbiased (Table I from 40 km/h)") {
  // The start of Table I entered at 40 km/h: the MPC demands ~7.7 m/s², decaying over a
  // second; the rear axle reaches its limit (TCS) and the first window starts when the TCS
  // lets go, with the rear slip still near the curve's peak (f ≈ μ). A block beyond the
  // curve's reach at the true θ confined the fit to μ̂ > f / 0.98: mean error +0.007 over
  // the closed loop (hit rate 67.5 % at α = 50 %). Samples above slip_max_slip are not used.
  const fasp::gp::FrictionField prior(Prior(0.6, 1.0, true));
  auto command = [](double t) { return 7.7 * std::exp(-t / 1.0); };
  for (double mu : {0.7, 0.84, 0.95}) {
    double sum_err = 0.0;
    int n = 0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      ZStats z;
      std::vector<EstimatedObservation> obs;
      Drive(Constant(mu), prior, 40.0 / 3.6, 2.5, seed, command, ObservationSource::kSlipSlope, &z, &obs);
      REQUIRE(!obs.empty());
      sum_err += obs.front().observation.mu - mu;
      ++n;
    }
    WARN("mu = " << mu << ": mean error of the first window " << sum_err / n);
    // The observations' own spread is ~0.001 here (stated noise 0.03): 0.003 is 3 standard errors of 5 plus a
    // margin.
    CHECK(std::fabs(sum_err / n) < 0.003);
  }
}

TEST_CASE("ABS observations across a hard friction step state their noise honestly") {
  // The calibration road aeb_07: damp 0.6–1.0 with an ice patch 0.1–0.3 at 70–76 m (1 m
  // sigmoid steps). A 1 m bin of two axles 2.7 m apart that straddles a step measures a
  // load-weighted mix of two frictions; stated as μ at one point its error has the mean
  // b = Σ w_i m(x_i) − m(x) of the envelope step, which the Matérn averaging error alone
  // did not include (z rms 3.7–3.9 in the closed loop). Now b² counts as noise.
  fasp::gp::FrictionModelOptions po = Prior(0.6, 1.0, false);
  po.envelope.steps.push_back({70.0, 1.0, 0.1, 0.3});
  po.envelope.steps.push_back({76.0, 1.0, 0.6, 1.0});
  const fasp::gp::FrictionField prior(po);
  ZStats near_step, all;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const fasp::gp::FrictionProfile truth = fasp::gp::SampleTrueFriction(po, 0.0, 200.0, 0.25, seed);
    std::vector<EstimatedObservation> obs;
    ZStats z;
    EstimationOptions eo;
    eo.enabled = true;
    VehicleParams params;
    VehiclePlant plant(params);
    plant.Reset(55.0, 18.0);
    SensorModel sensors(eo, 300 + seed);
    FrictionEstimator est(eo, params, prior);
    const double dt = 1e-3;
    for (int k = 0; k * dt < 10.0 && plant.speed_mps() > 1.5; ++k) {
      plant.Step(-12.0, dt, truth);
      est.Feed(sensors.Read(plant), dt, &obs);
    }
    for (const EstimatedObservation& o : obs) {
      if (o.source != ObservationSource::kAbs) continue;
      const double x = o.observation.at_m;
      const double err = o.observation.mu - truth.At(x);
      all.Add(err, o.observation.noise_std);
      if (std::fabs(x - 70.0) < 3.0 || std::fabs(x - 76.0) < 3.0) near_step.Add(err, o.observation.noise_std);
    }
  }
  const double rms_near = std::sqrt(near_step.sum_sq / near_step.n), rms_all = std::sqrt(all.sum_sq / all.n);
  WARN("near the steps: n = " << near_step.n << ", z rms = " << rms_near << "; all: n = " << all.n
                              << ", z mean = " << all.mean() << ", z rms = " << rms_all);
  REQUIRE(near_step.n >= 20);
  CHECK(rms_near < 1.3);
  CHECK(rms_all < 1.2);
}
