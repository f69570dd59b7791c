// Closed-loop friction estimation (the paper leaves it open, §XI-h): friction
// observations from the vehicle's own sensors, each with a position and a noise standard
// deviation, for the planning posterior (16).
//
// The estimator sees only what a car sees: the two axles' wheel speeds and longitudinal
// acceleration, each with sensor noise (VehicleSensors), the actuator torque signs and
// ABS flags of the brake ECU, the ego position and speed the controller already uses, and
// the car's own nominal parameters (mass, geometry, the tyre curve shape). Never the
// true friction.
//
//  - ABS (high information, §V-b): while both axles are ABS-limited (after a settling
//    time), the tyres transmit what the road allows: the utilised friction
//      μ̂ = −(m â + F_drag(V)) / (F̂_zf MF(κ̂_f) + F̂_zr MF(κ̂_r)),
//    F̂_z from the static loads plus the load transfer of the car's own pitch model (its
//    nominal suspension, driven by the measured tyre force m â + F_drag: the steady
//    m â h / L overshoots by ~25 % in the under-damped pitch mode when the demand
//    changes, which biased slip-slope estimates by +5 % at the start of an acceleration),
//    κ̂ from the wheel speeds. μ̂ averaged over abs_bin_m of travel is one observation at the load-weighted
//    axle position.
//  - Slip slope (normal driving, low excitation): while the rear (driven) axle drives and
//    neither axle brakes or is limited, the measured slip κ̂ = ω̂_r/ω̂_f − 1 is regressed on
//    the measured tyre force f_r = F̂_r / F̂_zr over slip_window_m of travel and at least
//    20 blocks of slip_block_s. The model is the tyre's own: κ̂ = (1 + K(θ f_r))(1 + ε) /
//    (1 + K(θ f_f)) − 1 with θ = 1/μ, K the inverse of the nominal Magic Formula, ε the
//    unknown rear/front rolling-radius mismatch and f_f the free-rolling front axle's
//    (negative) force from its spin inertia; Gauss–Newton fits (θ, ε), μ̂ = 1/θ̂ with its
//    second-order bias removed. Slip is the dependent variable on purpose: on a road whose
//    μ varies along the window, slip varies with μ at a given force, so a regression of
//    force on slip (the usual slip-slope form, and this estimator's first version) has its
//    regressor correlated with the local μ and is biased low wherever the force varies
//    little (ACC following: mean z −2.0 over Table II); slip on force keeps μ's variation in
//    the residual, where the averaging error below accounts for it. The slope's attenuation
//    by the accelerometer noise in f_r is removed (errors in variables, known sensor
//    noise). Windows are gated on quantities independent of the estimate: the spread of
//    f_r across blocks (slip_min_force_spread) and the noise standard deviation computed
//    with the prior mean in place of μ̂ (slip_max_std).
//
// noise_std of every observation: the sampling error of its own average (from the sensor
// noise and, for slip slope, the regression residuals), the error of treating the average
// of μ over the bin or window (and over the two axles) as μ at one point, computed from the
// prior's Matérn-3/2 kernel with the physical amplitude a0(x) at each position (this is zero
// on a spatially uniform road) plus the square of its mean Σ w_i m(x_i) − m(x) (an envelope
// step across the bin or the two axles, which made ABS bins at a hard damp→ice step
// overconfident, z rms 3.7), and a model floor (abs_model_floor_std, slip_model_floor_std:
// assumptions, checked by tests/sim/friction_estimator_test.cpp over μ in [0.2, 1.2]).
// The errors of different observations are independent (the GP (16) assumes it): no
// per-run sensor bias is simulated (a shared bias would need a bias state in the GP).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "gp/friction_field.h"
#include "gp/normal_rng.h"
#include "sim/plant/vehicle_plant.h"

namespace fasp::sim {

/// `[estimation]` of a scenario file (docs/estimation.md). All noise values are
/// assumptions (the paper has no estimator), chosen as typical for production sensors.
struct EstimationOptions {
  /// Own-vehicle friction observations enter the planning posterior (16). false: the
  /// paper's planner (no observation ahead or behind).
  bool enabled = false;
  /// White noise on each wheel speed sample (1 ms) [rad/s]. >= 0. Assumption: 0.02 rad/s
  /// (≈ 0.04 % at 60 km/h), a 48-tooth sensor with edge timing.
  double wheel_speed_noise_radps = 0.02;
  /// White noise on each longitudinal acceleration sample (1 ms) [m/s²]. >= 0.
  /// Assumption: 0.05 m/s², an automotive MEMS accelerometer at 1 kHz.
  double accel_noise_mps2 = 0.05;
  /// Relative mismatch of the rear rolling radius against the front, drawn per run
  /// (tyre wear, pressure) [-]. >= 0. Assumption: 1e-3 after the ESC's radius adaptation.
  double radius_mismatch_std = 1e-3;
  /// ABS observations on/off.
  bool abs_observations = true;
  /// Travel per ABS observation [m]. > 0. Assumption: 1 m (the paper's Fig. 2 averages over
  /// 5 m; ℓ = 15 m loses little at 1 m and the observation is more local).
  double abs_bin_m = 1.0;
  /// ABS must have been active on both axles this long before samples count [s]. >= 0.
  /// Assumption: 0.1 s, five slip time constants (the slip settles at κ*).
  double abs_settle_s = 0.1;
  /// Model floor of an ABS observation's noise [-]. > 0. Assumption: 0.01 (load transfer
  /// from the steady formula while the body pitches, slip cycling near the peak).
  double abs_model_floor_std = 0.01;
  /// Slip-slope observations on/off. (The first version, a regression of force on slip, was
  /// biased low on roads whose μ varies along the window and was off by default; the
  /// regression of slip on force is unbiased there, tests/sim/friction_estimator_test.cpp.)
  bool slip_slope_observations = true;
  /// Travel per slip-slope regression window [m]. > 0. Assumption: 5 m.
  double slip_window_m = 5.0;
  /// Block averaging before the regression [s]. > 0. Assumption: 0.05 s.
  double slip_block_s = 0.05;
  /// Excitation gate: a window whose spread (standard deviation across blocks) of the
  /// measured f = F_r / F_zr is below this is dropped [-]. >= 0. Assumption: 0.01.
  double slip_min_force_spread = 0.01;
  /// A window is dropped when its noise standard deviation, computed with the prior mean in
  /// place of μ̂ (so the gate does not select on the estimate), exceeds this [-]. > 0.
  /// Assumption: 0.25 (less informative than the damp prior's own ±0.1 amplitude is hardly
  /// worth it).
  double slip_max_std = 0.25;
  /// Samples whose measured rear slip κ̂ = ω̂_r/ω̂_f − 1 exceeds this are not used (the
  /// window is cut there) [-]. In (0, 1). Near the peak of the tyre curve the slip says
  /// little about μ and the inverse curve K is ill-conditioned; a block beyond the curve's
  /// reach at the true θ (right after the TCS lets go, f ≈ μ) confines the fit to
  /// μ̂ > f / reach, which biased the first window of Table I from 40 km/h by +0.007.
  /// Assumption: 0.09, half the nominal curve's peak slip (0.18), where its slope is still
  /// 1/7 of the initial slope (MF = 0.93 of the peak).
  double slip_max_slip = 0.09;
  /// Model floor of a slip-slope observation's noise [-]. > 0. Assumption: 0.01 (steady
  /// load transfer, the free-rolling front wheel's slip taken as zero, tyre curve shape; the
  /// open-loop tests give sd z 0.14–0.83 with it). It was 0.03, which dominated every window's
  /// noise (stated 0.030–0.032 whether the window's error was 0.003 or 0.012): the weights
  /// were wrong, and because the car's speed and so its later, noisier windows depend on
  /// what the first showed, the posterior median was biased (Table I at α = 50 %: 57 % hits
  /// over 300 runs, P(truth < m_post) 55 %; with 0.01: 52.7 %, 51.3 %).
  double slip_model_floor_std = 0.01;
  /// Fleet reports: noise grows with age as σ² = noise_std² + drift² · age (road friction
  /// drifts like a random walk in time) [1/√s]. >= 0. Assumption: 0.002 1/√s, an extra
  /// ±0.05 after 10 minutes.
  double report_drift_per_sqrt_s = 0.002;
  /// Own observations (and reports) at least this far behind the ego enter the Kalman
  /// filter along s (O(1) each, gp::SequentialPrefix); nearer ones condition each update
  /// explicitly [m]. >= 0. Assumption: 10 m, more than an observation's position lags its
  /// arrival (the slip window is 5 m, an ABS bin 1 m).
  double freeze_margin_m = 10.0;
  bool operator==(const EstimationOptions&) const = default;
  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// `[[friction.reports]]`: a fleet/cloud observation of the road ahead.
struct FrictionReport {
  double at_m = 0.0;
  /// The reported friction; NaN: simulate it from the run's true road (truth at at_m plus
  /// noise of the report's standard deviation at the time it is used).
  double mu = std::numeric_limits<double>::quiet_NaN();
  /// Noise standard deviation when it was measured [-]. > 0.
  double noise_std = 0.05;
  /// Age at the start of the run [s]. >= 0.
  double age_s = 0.0;
};

/// The report's noise after age_s + elapsed_s: sqrt(noise² + drift² (age + elapsed)).
double ReportNoiseStd(const FrictionReport& report, double drift_per_sqrt_s, double elapsed_s);

/// What the car's sensors give at one plant step.
struct VehicleSensors {
  double time_s = 0.0;
  /// The ego position and speed the controller uses (odometry) [m], [m/s].
  double position_m = 0.0;
  double speed_mps = 0.0;
  double wheel_speed_front_radps = 0.0;
  double wheel_speed_rear_radps = 0.0;
  /// Longitudinal acceleration dV/dt [m/s²].
  double accel_mps2 = 0.0;
  /// Actuator torque per axle (signed: > 0 drive, < 0 brake) [N m] (the ECU's signal).
  double front_torque_N_m = 0.0;
  double rear_torque_N_m = 0.0;
  bool abs_front = false;
  bool abs_rear = false;
};

/// Reads the plant's state through noisy sensors (per-run RNG, independent of the truth's).
class SensorModel {
 public:
  SensorModel(const EstimationOptions& options, std::uint64_t seed);
  VehicleSensors Read(const VehiclePlant& plant);
  /// The run's rear/front rolling-radius mismatch (for tests).
  double radius_mismatch() const { return radius_mismatch_; }

 private:
  EstimationOptions options_;
  gp::NormalRng rng_;
  double radius_mismatch_ = 0.0;
};

/// Which estimator produced an observation.
enum class ObservationSource { kAbs, kSlipSlope, kReport, kStatic };

struct EstimatedObservation {
  gp::FrictionObservation observation;
  ObservationSource source = ObservationSource::kAbs;
  double time_s = 0.0;  // when it was produced
};

/// The estimator: feed one sensor sample per plant step; completed observations are
/// appended to the output vector of Feed.
class FrictionEstimator {
 public:
  /// `prior` gives the physical amplitude a0 and λ for the averaging error; `vehicle` is
  /// the car's nominal data (the plant's own parameters: the car knows its mass,
  /// geometry and tyre curve shape).
  FrictionEstimator(const EstimationOptions& options, const VehicleParams& vehicle,
                    const gp::FrictionField& prior);
  void Reset();
  void Feed(const VehicleSensors& sensors, double dt_s, std::vector<EstimatedObservation>* out);

 private:
  struct AbsBin {
    int samples = 0;
    double sum_mu = 0.0, sum_x = 0.0;
    double sum_inv_denominator_sq = 0.0;  // Σ (1/denominator)² for the noise of the mean
    double start_m = 0.0;
    std::vector<double> front_m, rear_m;  // axle positions (sub-sampled)
    double weight_front = 0.0;            // Σ F̂_zf MF / Σ denominator
  };
  struct SlipWindow {
    double start_m = 0.0;
    // current block: sums of κ̂, f_r, f_f, rear position, ω̂_f, the accelerometer's weight
    // in f_r (∂f_r/∂â) squared
    int block_samples = 0;
    double block_k = 0.0, block_f = 0.0, block_ff = 0.0, block_x = 0.0, block_omega = 0.0, block_df = 0.0;
    // block means
    std::vector<double> k, f, ff, x, omega, df;
    std::vector<int> n;
  };
  void FlushAbs(double time_s, std::vector<EstimatedObservation>* out);
  void FlushSlip(double time_s, std::vector<EstimatedObservation>* out);
  void CloseBlock();
  // Mean square of (weighted average of μ at positions) − μ(at) under the physical prior:
  // its variance plus its squared mean (an envelope step across the positions).
  double AveragingVariance(const std::vector<double>& positions, const std::vector<double>& weights,
                           double at_m) const;

  EstimationOptions options_;
  VehicleParams vehicle_;
  const gp::FrictionField* prior_;
  // The car's pitch model (nominal suspension), for the load transfer.
  double pitch_rad_ = 0.0, pitch_rate_radps_ = 0.0;
  double abs_since_s_ = -1.0;
  bool abs_open_ = false;
  AbsBin abs_;
  bool slip_open_ = false;
  SlipWindow slip_;
};

}  // namespace fasp::sim
