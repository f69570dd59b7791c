// Friction observations from the vehicle's own sensors (see friction_estimator.h).
#include "sim/plant/friction_estimator.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fasp::sim {
namespace {

[[noreturn]] void Bad(const std::string& field, double value, const std::string& range) {
  std::ostringstream os;
  os << "EstimationOptions." << field << " = " << value << " is invalid (allowed: " << range << ")";
  throw std::invalid_argument(os.str());
}
void NonNegative(const char* name, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) Bad(name, v, ">= 0, finite");
}
void Positive(const char* name, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) Bad(name, v, "> 0, finite");
}

// Normalised Matérn-3/2 correlation k0 (14).
double K0(double lambda, double d) {
  const double r = lambda * std::fabs(d);
  return (1.0 + r) * std::exp(-r);
}

// Slope dMF/dκ of the nominal curve (central difference; the curve is smooth).
double MagicFormulaSlope(const VehicleParams& p, double slip) {
  const double h = 1e-6;
  return (MagicFormula(p, slip + h) - MagicFormula(p, slip - h)) / (2.0 * h);
}

constexpr int kMinAbsSamples = 20;  // 20 ms: fewer and the bin is dropped (assumption)
constexpr int kMinSlipBlocks = 12;  // fewer blocks (a window cut short): no regression (assumption)
constexpr std::size_t kSlipWindowBlocks = 20;  // a window spans at least 20 blocks (assumption)
constexpr double kMinSlipSpeed = 3.0;          // slip from wheel speeds is unreliable below (assumption)
constexpr std::size_t kMaxAxlePositions = 8;   // sub-sampling for the averaging error

}  // namespace

void EstimationOptions::Validate() const {
  NonNegative("wheel_speed_noise_radps", wheel_speed_noise_radps);
  NonNegative("accel_noise_mps2", accel_noise_mps2);
  NonNegative("radius_mismatch_std", radius_mismatch_std);
  Positive("abs_bin_m", abs_bin_m);
  NonNegative("abs_settle_s", abs_settle_s);
  Positive("abs_model_floor_std", abs_model_floor_std);
  Positive("slip_window_m", slip_window_m);
  Positive("slip_block_s", slip_block_s);
  Positive("slip_max_std", slip_max_std);
  if (!(slip_max_slip > 0.0 && slip_max_slip < 1.0)) Bad("slip_max_slip", slip_max_slip, "in (0, 1)");
  Positive("slip_model_floor_std", slip_model_floor_std);
  NonNegative("report_drift_per_sqrt_s", report_drift_per_sqrt_s);
}

double ReportNoiseStd(const FrictionReport& report, double drift_per_sqrt_s, double elapsed_s) {
  const double age = std::max(0.0, report.age_s + elapsed_s);
  return std::sqrt(report.noise_std * report.noise_std + drift_per_sqrt_s * drift_per_sqrt_s * age);
}

SensorModel::SensorModel(const EstimationOptions& options, std::uint64_t seed)
    : options_(options), rng_(seed) {
  radius_mismatch_ = options_.radius_mismatch_std * rng_();
}

VehicleSensors SensorModel::Read(const VehiclePlant& plant) {
  VehicleSensors s;
  s.time_s = plant.time_s();
  s.position_m = plant.position_m();
  s.speed_mps = plant.speed_mps();
  s.wheel_speed_front_radps = plant.front_wheel_speed_radps() + options_.wheel_speed_noise_radps * rng_();
  s.wheel_speed_rear_radps =
      plant.rear_wheel_speed_radps() * (1.0 + radius_mismatch_) + options_.wheel_speed_noise_radps * rng_();
  s.accel_mps2 = plant.accel_mps2() + options_.accel_noise_mps2 * rng_();
  s.front_torque_N_m = plant.front_actuator_torque_N_m();
  s.rear_torque_N_m = plant.rear_actuator_torque_N_m();
  s.abs_front = plant.abs_front_active();
  s.abs_rear = plant.abs_rear_active();
  return s;
}

FrictionEstimator::FrictionEstimator(const EstimationOptions& options, const VehicleParams& vehicle,
                                     const gp::FrictionField& prior)
    : options_(options), vehicle_(vehicle), prior_(&prior) {
  options_.Validate();
  vehicle_.Validate();
}

void FrictionEstimator::Reset() {
  pitch_rad_ = pitch_rate_radps_ = 0.0;
  abs_since_s_ = -1.0;
  abs_open_ = false;
  abs_ = AbsBin{};
  slip_open_ = false;
  slip_ = SlipWindow{};
}

double FrictionEstimator::AveragingVariance(const std::vector<double>& positions,
                                            const std::vector<double>& weights, double at_m) const {
  // The observation measures L μ = Σ w_i μ(x_i) and is stated as μ(at). Under the physical
  // prior (mean m, amplitude a0, correlation k0) the error L μ − μ(at) has
  //   mean  b = Σ w_i m(x_i) − m(at)          (a step of the envelope across the bin/axles)
  //   var   Σ_ij w_i w_j a_i a_j k0_ij − 2 Σ_i w_i a_i a_at k0_i,at + a_at².
  // Both count as noise (b² as variance rather than a correction, so that an envelope step
  // the prior places slightly wrong does not turn into a bias). Spatially uniform: k0 ≡ 1,
  // which with a constant amplitude and mean gives zero.
  const double lambda = prior_->lambda_per_m();
  const double a_at = prior_->PhysicalAmplitude(at_m);
  double mean = -prior_->PriorMean(at_m), ww = 0.0, wk = 0.0;
  std::vector<double> wa(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    wa[i] = weights[i] * prior_->PhysicalAmplitude(positions[i]);
    mean += weights[i] * prior_->PriorMean(positions[i]);
  }
  for (std::size_t i = 0; i < positions.size(); ++i) {
    wk += wa[i] * a_at * K0(lambda, positions[i] - at_m);
    for (std::size_t j = 0; j < positions.size(); ++j)
      ww += wa[i] * wa[j] * K0(lambda, positions[i] - positions[j]);
  }
  return std::max(0.0, ww - 2.0 * wk + a_at * a_at) + mean * mean;
}

void FrictionEstimator::Feed(const VehicleSensors& s, double dt_s, std::vector<EstimatedObservation>* out) {
  const VehicleParams& p = vehicle_;
  const double m = p.mass_kg, g = p.gravity_mps2, L = p.wheelbase_m, h = p.cog_height_m;
  const double lf = p.cog_to_front_axle_m, lr = p.cog_to_rear_axle_m(), r = p.wheel_radius_m;
  const double V = s.speed_mps;
  const double drag = 0.5 * p.air_density_kg_per_m3 * p.drag_area_m2 * V * std::fabs(V);
  const double a = s.accel_mps2;
  // Normal loads: static split plus the load transfer (K θ + C θ̇)/L of the car's own pitch
  // model (the plant's structure with the car's nominal parameters), driven by the measured
  // tyre force m â + F_drag; semi-implicit Euler as the plant.
  const double k_pitch = 2.0 * (p.spring_rate_front_N_per_m * lf * lf + p.spring_rate_rear_N_per_m * lr * lr);
  const double c_pitch =
      2.0 * (p.damping_rate_front_N_s_per_m * lf * lf + p.damping_rate_rear_N_s_per_m * lr * lr);
  const double tyre_force = m * a + drag;
  pitch_rate_radps_ +=
      dt_s * (-h * tyre_force - k_pitch * pitch_rad_ - c_pitch * pitch_rate_radps_) / p.pitch_inertia_kg_m2;
  pitch_rad_ += dt_s * pitch_rate_radps_;
  const double transfer = (k_pitch * pitch_rad_ + c_pitch * pitch_rate_radps_) / L;
  const double fz_front = std::max(0.0, m * g * lr / L + transfer);
  const double fz_rear = std::max(0.0, m * g * lf / L - transfer);
  const double x_front = s.position_m + lf, x_rear = s.position_m - lr;

  // --- ABS: utilised friction at the slip limit --------------------------------------
  const bool both_abs = options_.abs_observations && s.abs_front && s.abs_rear && s.front_torque_N_m < 0.0 &&
                        s.rear_torque_N_m < 0.0 && V > p.abs_min_speed_mps;
  if (!both_abs) {
    abs_since_s_ = -1.0;
    if (abs_open_) FlushAbs(s.time_s, out);
  } else {
    if (abs_since_s_ < 0.0) abs_since_s_ = s.time_s;
    if (s.time_s - abs_since_s_ >= options_.abs_settle_s - 1e-12) {
      const double vden = std::max(V, 0.1);
      const double mf_f = std::fabs(MagicFormula(p, (r * s.wheel_speed_front_radps - V) / vden));
      const double mf_r = std::fabs(MagicFormula(p, (r * s.wheel_speed_rear_radps - V) / vden));
      const double den = std::max(1.0, fz_front * mf_f + fz_rear * mf_r);
      const double mu = -(m * a + drag) / den;
      if (!abs_open_) {
        abs_ = AbsBin{};
        abs_.start_m = s.position_m;
        abs_open_ = true;
      }
      ++abs_.samples;
      abs_.sum_mu += mu;
      const double wf = fz_front * mf_f / den;
      abs_.weight_front += wf;
      abs_.sum_x += wf * x_front + (1.0 - wf) * x_rear;
      abs_.sum_inv_denominator_sq += 1.0 / (den * den);
      if (abs_.samples % 10 == 1) {
        abs_.front_m.push_back(x_front);
        abs_.rear_m.push_back(x_rear);
      }
      if (s.position_m - abs_.start_m >= options_.abs_bin_m) FlushAbs(s.time_s, out);
    }
  }

  // --- slip slope in normal driving ---------------------------------------------------
  const bool driving = options_.slip_slope_observations && s.rear_torque_N_m > 0.0 &&
                       s.front_torque_N_m >= 0.0 && !s.abs_front && !s.abs_rear && V > kMinSlipSpeed &&
                       s.wheel_speed_front_radps > 0.0 &&
                       s.wheel_speed_rear_radps / s.wheel_speed_front_radps - 1.0 <= options_.slip_max_slip;
  if (!driving) {
    if (slip_open_) FlushSlip(s.time_s, out);
    return;
  }
  if (!slip_open_) {
    slip_ = SlipWindow{};
    slip_.start_m = x_rear;
    slip_open_ = true;
  }
  // Tyre forces from the measured acceleration: m a = F_r + F_f − drag, the free-rolling
  // front axle's force F_f = −2 J_w a / r² (its spin inertia).
  const double inertia_front = 2.0 * p.wheel_inertia_kg_m2 / (r * r);
  const double force_rear = m * a + drag + inertia_front * a;
  const double force_front = -inertia_front * a;
  slip_.block_k += s.wheel_speed_rear_radps / s.wheel_speed_front_radps - 1.0;
  slip_.block_f += force_rear / std::max(1.0, fz_rear);
  slip_.block_ff += force_front / std::max(1.0, fz_front);
  slip_.block_x += x_rear;
  slip_.block_omega += s.wheel_speed_front_radps;
  const double df = (m + inertia_front) / std::max(1.0, fz_rear);
  slip_.block_df += df * df;
  ++slip_.block_samples;
  if (slip_.block_samples * dt_s >= options_.slip_block_s - 1e-12) CloseBlock();
  if (x_rear - slip_.start_m >= options_.slip_window_m && slip_.k.size() >= kSlipWindowBlocks)
    FlushSlip(s.time_s, out);
}

void FrictionEstimator::FlushAbs(double time_s, std::vector<EstimatedObservation>* out) {
  abs_open_ = false;
  const AbsBin& b = abs_;
  if (b.samples < kMinAbsSamples) return;
  const double n = b.samples;
  const double mu = b.sum_mu / n;
  const double x = b.sum_x / n;
  const double m = vehicle_.mass_kg;
  // Accelerometer noise through μ̂ = −(m â + drag)/den, averaged over n samples.
  const double sampling =
      m * m * options_.accel_noise_mps2 * options_.accel_noise_mps2 * b.sum_inv_denominator_sq / (n * n);
  const double wf = b.weight_front / n;
  std::vector<double> positions, weights;
  for (double xf : b.front_m) {
    positions.push_back(xf);
    weights.push_back(wf / b.front_m.size());
  }
  for (double xr : b.rear_m) {
    positions.push_back(xr);
    weights.push_back((1.0 - wf) / b.rear_m.size());
  }
  // Sub-sample to bound the O(k²) averaging error.
  if (positions.size() > 2 * kMaxAxlePositions) {
    std::vector<double> p2, w2;
    const std::size_t nf = b.front_m.size(), nr = b.rear_m.size();
    for (std::size_t k = 0; k < kMaxAxlePositions; ++k) {
      p2.push_back(b.front_m[k * nf / kMaxAxlePositions]);
      w2.push_back(wf / kMaxAxlePositions);
    }
    for (std::size_t k = 0; k < kMaxAxlePositions; ++k) {
      p2.push_back(b.rear_m[k * nr / kMaxAxlePositions]);
      w2.push_back((1.0 - wf) / kMaxAxlePositions);
    }
    positions.swap(p2);
    weights.swap(w2);
  }
  const double averaging = AveragingVariance(positions, weights, x);
  const double floor = options_.abs_model_floor_std;
  EstimatedObservation o;
  o.observation = {x, mu, std::sqrt(sampling + averaging + floor * floor)};
  o.source = ObservationSource::kAbs;
  o.time_s = time_s;
  out->push_back(o);
}

void FrictionEstimator::CloseBlock() {
  SlipWindow& w = slip_;
  if (w.block_samples == 0) return;
  const double n = w.block_samples;
  w.k.push_back(w.block_k / n);
  w.f.push_back(w.block_f / n);
  w.ff.push_back(w.block_ff / n);
  w.x.push_back(w.block_x / n);
  w.omega.push_back(w.block_omega / n);
  w.df.push_back(w.block_df / n);
  w.n.push_back(w.block_samples);
  w.block_samples = 0;
  w.block_k = w.block_f = w.block_ff = w.block_x = w.block_omega = w.block_df = 0.0;
}

void FrictionEstimator::FlushSlip(double time_s, std::vector<EstimatedObservation>* out) {
  slip_open_ = false;
  SlipWindow& w = slip_;
  // An unfinished block shorter than half a block is dropped (its noise differs).
  if (w.block_samples > 0 && (w.n.empty() || 2 * w.block_samples >= w.n.front())) CloseBlock();
  const std::size_t nb = w.k.size();
  if (nb < static_cast<std::size_t>(kMinSlipBlocks)) return;
  const VehicleParams& p = vehicle_;
  double fbar = 0.0, kbar = 0.0;
  for (std::size_t i = 0; i < nb; ++i) {
    fbar += w.f[i];
    kbar += w.k[i];
  }
  fbar /= nb;
  kbar /= nb;
  double sff = 0.0, sfk = 0.0, noise_ff = 0.0;
  const double sa = options_.accel_noise_mps2;
  for (std::size_t i = 0; i < nb; ++i) {
    sff += (w.f[i] - fbar) * (w.f[i] - fbar);
    sfk += (w.f[i] - fbar) * (w.k[i] - kbar);
    noise_ff += sa * sa * w.df[i] / w.n[i];  // variance of the block mean of f_r from â
  }
  // Excitation gate (independent of the estimate): the spread of the measured force.
  if (!(std::sqrt(sff / nb) >= options_.slip_min_force_spread) || !(sff > 0.0)) return;
  // Errors in variables: E[Sff] = Sff_true + (nb − 1)/nb Σ var_i.
  const double sff_true = sff - noise_ff * (nb - 1.0) / nb;
  if (!(sff_true > 0.5 * sff)) return;
  const double attenuation = sff_true / sff;
  const double slope0 = MagicFormulaSlope(p, 0.0);
  const double peak = std::fabs(MagicFormula(p, p.peak_slip()));
  // Inverse of the nominal curve on (−peak, peak) (Newton from the linear guess).
  auto inverse = [&](double y, double* slope) {
    if (!(std::fabs(y) < 0.98 * peak)) return std::numeric_limits<double>::quiet_NaN();
    double k = y / slope0;
    for (int it = 0; it < 30; ++it) {
      const double e = MagicFormula(p, k) - y;
      const double d = MagicFormulaSlope(p, k);
      k -= e / d;
      if (std::fabs(e) < 1e-14) break;
    }
    *slope = MagicFormulaSlope(p, k);
    return k;
  };
  // Start: the linear fit κ̂ ≈ ε + f θ / MF'(0).
  double theta = sfk / sff_true * slope0;
  double eps = kbar - fbar * theta / slope0;
  if (!(theta > 0.0)) return;
  // Residuals and normal equations at (θ, ε); false when a block's force is beyond the
  // curve's reach at this θ.
  double j00 = 0.0, j01 = 0.0, j11 = 0.0, ss = 0.0, b0 = 0.0, b1 = 0.0;
  auto evaluate = [&](double th, double ep) {
    j00 = j01 = j11 = ss = b0 = b1 = 0.0;
    for (std::size_t i = 0; i < nb; ++i) {
      double dr = 0.0, df = 0.0;
      const double kr = inverse(th * w.f[i], &dr);
      const double kf = inverse(th * w.ff[i], &df);
      if (!std::isfinite(kr) || !std::isfinite(kf)) return false;
      const double h = (1.0 + kr) * (1.0 + ep) / (1.0 + kf) - 1.0;
      const double dkr = w.f[i] / dr, dkf = w.ff[i] / df;  // ∂K/∂θ
      const double g0 = (1.0 + ep) * (dkr * (1.0 + kf) - (1.0 + kr) * dkf) / ((1.0 + kf) * (1.0 + kf));
      const double g1 = (1.0 + kr) / (1.0 + kf);
      const double e = w.k[i] - h;
      j00 += g0 * g0;
      j01 += g0 * g1;
      j11 += g1 * g1;
      b0 += g0 * e;
      b1 += g1 * e;
      ss += e * e;
    }
    return true;
  };
  // Keep the start inside the curve's reach.
  double fmax = 0.0;
  for (std::size_t i = 0; i < nb; ++i) fmax = std::max(fmax, std::fabs(w.f[i]));
  theta = std::min(theta, 0.9 * peak / std::max(fmax, 1e-12));
  if (!evaluate(theta, eps)) return;
  // Gauss–Newton with step halving (a step may leave the curve's reach or raise the
  // residual).
  bool ok = false;
  for (int it = 0; it < 30; ++it) {
    const double det = j00 * j11 - j01 * j01;
    if (!(det > 0.0)) return;
    const double d0 = (j11 * b0 - j01 * b1) / det, d1 = (j00 * b1 - j01 * b0) / det;
    const double ss_old = ss;
    double step = 1.0;
    bool moved = false;
    for (int h = 0; h < 12; ++h, step *= 0.5) {
      const double th = theta + step * d0, ep = eps + step * d1;
      if (th > 0.0 && evaluate(th, ep) && ss <= ss_old * (1.0 + 1e-12)) {
        theta = th;
        eps = ep;
        moved = true;
        break;
      }
    }
    if (!moved) {
      if (!evaluate(theta, eps)) return;
      ok = true;  // no descent left: converged to rounding
      break;
    }
    if (std::fabs(step * d0) < 1e-10 * theta && std::fabs(step * d1) < 1e-12) {
      ok = true;
      break;
    }
  }
  if (!ok) return;
  // The attenuation of the slope by the noise in f applies to θ as well.
  theta /= attenuation;
  const double det = j00 * j11 - j01 * j01;
  const double se_theta = std::sqrt(ss / (nb - 2.0) * (j00 > 0.0 ? j11 / det : 0.0)) / attenuation;
  if (!std::isfinite(se_theta)) return;
  // θ̂ is unbiased to first order; μ̂ = 1/θ̂ has E ≈ μ (1 + (se/θ)²): removed.
  const double cv = se_theta / theta;
  const double mu = (1.0 / theta) / (1.0 + cv * cv);
  // The estimate is a weighted average of θ over the blocks: θ̂ ≈ Σ w_i θ_i with
  // w_i = (f_i − f̄) f_i / Sff (Σ w_i = 1; weights may be negative when the force ramps).
  // Its averaging error is taken at the position x (among the blocks) where it is smallest.
  std::vector<double> positions, weights;
  const std::size_t stride = std::max<std::size_t>(1, nb / (2 * kMaxAxlePositions));
  for (std::size_t i0 = 0; i0 < nb; i0 += stride) {
    double wt = 0.0, xs = 0.0, wabs = 0.0;
    for (std::size_t i = i0; i < std::min(nb, i0 + stride); ++i) {
      const double wi = (w.f[i] - fbar) * w.f[i] / sff;
      wt += wi;
      wabs += std::fabs(wi);
      xs += std::fabs(wi) * w.x[i];
    }
    positions.push_back(wabs > 0.0 ? xs / wabs : w.x[i0]);
    weights.push_back(wt);
  }
  double x = positions.front(), averaging = std::numeric_limits<double>::infinity();
  for (double cand : positions) {
    const double v = AveragingVariance(positions, weights, cand);
    if (v < averaging) {
      averaging = v;
      x = cand;
    }
  }
  const double floor = options_.slip_model_floor_std;
  // Gate on the noise with the prior mean in place of μ̂ (so the gate does not select on
  // the estimate); the stated noise uses μ̂ (delta method: sd(1/θ̂) = se_θ / θ²).
  const double prior_mu = prior_->PriorMean(x);
  const double se_prior = se_theta * prior_mu * prior_mu;
  if (!(std::sqrt(se_prior * se_prior + averaging + floor * floor) <= options_.slip_max_std)) return;
  const double se_mu = se_theta * mu * mu;
  if (!std::isfinite(mu) || !(mu > 0.0)) return;
  EstimatedObservation o;
  o.observation = {x, mu, std::sqrt(se_mu * se_mu + averaging + floor * floor)};
  o.source = ObservationSource::kSlipSlope;
  o.time_s = time_s;
  out->push_back(o);
}

}  // namespace fasp::sim
