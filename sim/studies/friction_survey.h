// Synthetic stand-in for the paper's Fig. 2 test-track data (§V-b): the paper's Hällered
// ABS-braking data are not public, so we brake our own plant with ABS over a known
// double-sigmoid friction profile, estimate friction from the measured deceleration with
// sensor noise (μ̂ = −a_x/g while ABS is active), and average it over 5 m bins (§V-b).
#pragma once

#include <cstdint>
#include <vector>

#include "gp/friction_envelope.h"
#include "gp/friction_field.h"
#include "gp/friction_sampler.h"

namespace fasp::sim {

struct SurveyOptions {
  /// Braking starts at this speed (assumption: 100 km/h gives ~60–80 m of ABS braking) [m/s].
  double initial_speed_mps = 100.0 / 3.6;
  /// Bin length for averaging (§V-b: 5 m) [m].
  double bin_m = 5.0;
  /// Standard deviation of the accelerometer noise per 1 ms sample (assumption) [m/s²].
  double accel_noise_mps2 = 0.5;
  /// Known true profile: μ = high outside [drop_at_m, rise_at_m], low inside, sigmoid scale.
  double mu_high = 0.9, mu_low = 0.5;
  double drop_at_m = 20.0, rise_at_m = 45.0, width_m = 2.0;
  /// Prior envelope half-width (§V-b: ±0.1 around the expected level).
  double prior_half_width = 0.1;
  std::uint64_t seed = 2;
};

struct SurveyResult {
  /// The known truth on a fine grid.
  gp::FrictionProfile truth;
  /// One observation per 5 m bin with ABS active: mean of μ̂ and its standard error.
  std::vector<gp::FrictionObservation> bins;
  /// Double-sigmoid prior: envelope mid = the surface levels, ±prior_half_width.
  gp::FrictionModelOptions prior;
  double braking_distance_m = 0.0;
};

SurveyResult RunFrictionSurvey(const SurveyOptions& options);

}  // namespace fasp::sim
