// ABS braking survey over a known friction profile (synthetic Fig. 2 data).
#include "sim/studies/friction_survey.h"

#include <cmath>

#include "gp/normal_rng.h"
#include "sim/plant/vehicle_plant.h"

namespace fasp::sim {

SurveyResult RunFrictionSurvey(const SurveyOptions& o) {
  SurveyResult r;
  // Known truth: a double sigmoid high → low → high.
  gp::FrictionEnvelope truth_env;
  truth_env.lower = truth_env.upper = o.mu_high;
  truth_env.steps.push_back({o.drop_at_m, o.width_m, o.mu_low, o.mu_low});
  truth_env.steps.push_back({o.rise_at_m, o.width_m, o.mu_high, o.mu_high});
  r.truth.start_m = -10.0;
  r.truth.step_m = 0.25;
  for (int i = 0; i < 800; ++i) r.truth.mu.push_back(truth_env.Lower(r.truth.start_m + i * r.truth.step_m));

  // Prior: the same surface classes (the perceived levels), ±0.1 (§V-b).
  r.prior.envelope.lower = o.mu_high - o.prior_half_width;
  r.prior.envelope.upper = o.mu_high + o.prior_half_width;
  r.prior.envelope.steps.push_back(
      {o.drop_at_m, o.width_m * 2.0, o.mu_low - o.prior_half_width, o.mu_low + o.prior_half_width});
  r.prior.envelope.steps.push_back(
      {o.rise_at_m, o.width_m * 2.0, o.mu_high - o.prior_half_width, o.mu_high + o.prior_half_width});
  r.prior.length_scale_m = 15.0;  // ℓ = 15 m (§V-c)

  VehicleParams params;
  VehiclePlant plant(params);
  plant.Reset(0.0, o.initial_speed_mps);
  gp::NormalRng rng(o.seed);
  const double dt = 0.001, g = params.gravity_mps2;
  const int nbins = 40;
  std::vector<double> sum(nbins, 0.0), sum_sq(nbins, 0.0);
  std::vector<int> count(nbins, 0);
  // Full braking well beyond the friction limit: the ABS regulates slip.
  for (int k = 0; k < 20000 && plant.speed_mps() > 1.5; ++k) {
    plant.Step(-12.0, dt, r.truth);
    if (!plant.abs_active()) continue;
    const double measured = plant.accel_mps2() + o.accel_noise_mps2 * rng();
    const double mu_hat = -measured / g;
    const int b = static_cast<int>(std::floor(plant.position_m() / o.bin_m));
    if (b < 0 || b >= nbins) continue;
    sum[b] += mu_hat;
    sum_sq[b] += mu_hat * mu_hat;
    ++count[b];
  }
  r.braking_distance_m = plant.position_m();
  for (int b = 0; b < nbins; ++b) {
    if (count[b] < 20) continue;
    const double mean = sum[b] / count[b];
    const double var = std::max(0.0, sum_sq[b] / count[b] - mean * mean);
    // Observation noise of a bin mean: its standard error, floored at 0.02 (assumption:
    // the ABS estimate μ̂ = −a_x/g also carries a model error — load transfer, slip not
    // exactly at the peak — that averaging does not remove).
    r.bins.push_back({(b + 0.5) * o.bin_m, mean, std::max(0.02, std::sqrt(var / count[b]))});
  }
  return r;
}

}  // namespace fasp::sim
