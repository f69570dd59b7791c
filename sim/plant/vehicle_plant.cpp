// Evaluation plant (paper §II-C): symmetric double-track vehicle with pitch, wheel spin,
// torque actuator lag, Magic Formula tyres under the true friction, torque conversion,
// PI and ABS/TCS. See vehicle_plant.h for the model and the integration scheme.
#include "sim/plant/vehicle_plant.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fasp::sim {
namespace {

constexpr double kMaxStep_s = 1e-3;

[[noreturn]] void Fail(const char* field, double value, const char* range) {
  std::ostringstream msg;
  msg.precision(17);
  msg << "VehicleParams." << field << " = " << value << " is out of range: must be " << range;
  throw std::invalid_argument(msg.str());
}

void RequirePositive(const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) Fail(field, value, "> 0 and finite");
}

void RequireNonNegative(const char* field, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) Fail(field, value, ">= 0 and finite");
}

// Magic Formula per unit μ F_z and its slope dF/dκ per unit μ F_z.
struct TireEval {
  double force = 0.0;
  double slope = 0.0;
};

inline TireEval EvalTire(double B, double C, double D, double E, double slip) {
  const double bk = B * slip;
  const double atan_bk = std::atan(bk);
  const double phi = bk - E * (bk - atan_bk);
  const double arg = C * std::atan(phi);
  const double dphi = B * (1.0 - E) + E * B / (1.0 + bk * bk);
  return {D * std::sin(arg), D * std::cos(arg) * C / (1.0 + phi * phi) * dphi};
}

// Result of the wheel's part of the linearised implicit step: Δω = p + q ΔV.
struct WheelStep {
  double p = 0.0;
  double q = 0.0;
  int brake_sign = 0;  // sign of ω' the brake torque opposes; 0: no brake or stuck
};

// Linearised backward Euler for one axle with a Coulomb brake:
//   (J/h + r a) Δω = T_d − r F − r b ΔV − T_b sgn(ω'),
// solved exactly for the set-valued sgn at ΔV = 0 (the wheel/body coupling is weak,
// J/r² ≪ m, so stick/slip is decided on the wheel alone).
inline WheelStep SolveWheel(double omega, double inertia, double h, double radius, double force, double a,
                            double b, double drive_torque, double brake_torque) {
  const double A = inertia / h + radius * a;
  const double R = drive_torque - radius * force;
  WheelStep w;
  if (brake_torque <= 0.0) {
    w.p = R / A;
    w.q = -radius * b / A;
    return w;
  }
  const double omega_free = omega + R / A;
  const double hold = brake_torque / A;
  if (omega_free > hold) {
    w.brake_sign = 1;
  } else if (omega_free < -hold) {
    w.brake_sign = -1;
  } else {
    w.p = -omega;  // the brake holds the wheel at ω' = 0
    return w;
  }
  w.p = (R - brake_torque * w.brake_sign) / A;
  w.q = -radius * b / A;
  return w;
}

}  // namespace

double VehicleParams::static_front_load_N() const {
  return mass_kg * gravity_mps2 * cog_to_rear_axle_m() / wheelbase_m;
}

double VehicleParams::static_rear_load_N() const {
  return mass_kg * gravity_mps2 * cog_to_front_axle_m / wheelbase_m;
}

double MagicFormula(const VehicleParams& p, double slip) {
  return EvalTire(p.tire_B, p.tire_C, p.tire_D, p.tire_E, slip).force;
}

double VehicleParams::peak_slip() const {
  // Peak where C atan(φ) = π/2, φ(κ) = Bκ(1 − E) + E atan(Bκ) is increasing for E <= 1.
  const double phi_peak = std::tan(std::numbers::pi / (2.0 * tire_C));
  double lo = 0.0, hi = 1.0;
  auto phi = [&](double k) { return tire_B * k * (1.0 - tire_E) + tire_E * std::atan(tire_B * k); };
  while (phi(hi) < phi_peak && hi < 1e6) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (phi(mid) < phi_peak ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void VehicleParams::Validate() const {
  RequirePositive("mass_kg", mass_kg);
  RequirePositive("wheelbase_m", wheelbase_m);
  if (!(cog_to_front_axle_m > 0.0 && cog_to_front_axle_m < wheelbase_m))
    Fail("cog_to_front_axle_m", cog_to_front_axle_m, "in (0, wheelbase_m)");
  RequirePositive("cog_height_m", cog_height_m);
  RequirePositive("pitch_inertia_kg_m2", pitch_inertia_kg_m2);
  RequirePositive("spring_rate_front_N_per_m", spring_rate_front_N_per_m);
  RequirePositive("spring_rate_rear_N_per_m", spring_rate_rear_N_per_m);
  RequireNonNegative("damping_rate_front_N_s_per_m", damping_rate_front_N_s_per_m);
  RequireNonNegative("damping_rate_rear_N_s_per_m", damping_rate_rear_N_s_per_m);
  RequirePositive("air_density_kg_per_m3", air_density_kg_per_m3);
  RequireNonNegative("drag_area_m2", drag_area_m2);
  RequirePositive("wheel_radius_m", wheel_radius_m);
  RequirePositive("wheel_inertia_kg_m2", wheel_inertia_kg_m2);
  RequirePositive("tire_B", tire_B);
  if (!(tire_C > 1.0 && tire_C <= 2.0)) Fail("tire_C", tire_C, "in (1, 2] (a single peak)");
  RequirePositive("tire_D", tire_D);
  if (!(tire_E <= 1.0) || !std::isfinite(tire_E)) Fail("tire_E", tire_E, "<= 1");
  RequirePositive("slip_regularisation_speed_mps", slip_regularisation_speed_mps);
  RequirePositive("actuator_time_constant_s", actuator_time_constant_s);
  if (!(front_brake_share >= 0.0 && front_brake_share <= 1.0))
    Fail("front_brake_share", front_brake_share, "in [0, 1]");
  RequirePositive("max_brake_torque_front_N_m", max_brake_torque_front_N_m);
  RequirePositive("max_brake_torque_rear_N_m", max_brake_torque_rear_N_m);
  RequireNonNegative("max_drive_torque_N_m", max_drive_torque_N_m);
  RequireNonNegative("pi_proportional_gain", pi_proportional_gain);
  RequireNonNegative("pi_integral_gain_per_s", pi_integral_gain_per_s);
  RequireNonNegative("pi_integral_limit_mps2", pi_integral_limit_mps2);
  if (!(abs_target_slip > 0.0 && abs_target_slip < 1.0))
    Fail("abs_target_slip", abs_target_slip, "in (0, 1)");
  if (!(abs_slip_time_constant_s > 0.5 * kMaxStep_s) || !std::isfinite(abs_slip_time_constant_s))
    Fail("abs_slip_time_constant_s", abs_slip_time_constant_s, "> 0.0005 (half the maximum step)");
  RequireNonNegative("abs_min_speed_mps", abs_min_speed_mps);
  RequireNonNegative("standstill_speed_mps", standstill_speed_mps);
  RequirePositive("gravity_mps2", gravity_mps2);
}

VehiclePlant::VehiclePlant(const VehicleParams& params) : params_(params) {
  params_.Validate();
  const VehicleParams& p = params_;
  rear_arm_m_ = p.cog_to_rear_axle_m();
  axle_inertia_front_ = 2.0 * p.wheel_inertia_kg_m2;
  axle_inertia_rear_ = 2.0 * p.wheel_inertia_kg_m2;
  equivalent_mass_kg_ =
      p.mass_kg + (axle_inertia_front_ + axle_inertia_rear_) / (p.wheel_radius_m * p.wheel_radius_m);
  const double lf2 = p.cog_to_front_axle_m * p.cog_to_front_axle_m;
  const double lr2 = rear_arm_m_ * rear_arm_m_;
  pitch_stiffness_ = 2.0 * (p.spring_rate_front_N_per_m * lf2 + p.spring_rate_rear_N_per_m * lr2);
  pitch_damping_ = 2.0 * (p.damping_rate_front_N_s_per_m * lf2 + p.damping_rate_rear_N_s_per_m * lr2);
  half_rho_cda_ = 0.5 * p.air_density_kg_per_m3 * p.drag_area_m2;
  static_front_load_N_ = p.static_front_load_N();
  static_rear_load_N_ = p.static_rear_load_N();
  Reset(0.0, 0.0);
}

void VehiclePlant::Reset(double position_m, double speed_mps) {
  if (!std::isfinite(position_m))
    throw std::invalid_argument("VehiclePlant::Reset: position_m must be finite");
  if (!(speed_mps >= 0.0) || !std::isfinite(speed_mps)) {
    std::ostringstream msg;
    msg << "VehiclePlant::Reset: speed_mps = " << speed_mps << " must be >= 0 and finite";
    throw std::invalid_argument(msg.str());
  }
  time_s_ = 0.0;
  position_m_ = position_m;
  speed_mps_ = speed_mps;
  pitch_rad_ = 0.0;  // no tyre force, drag acts at the CoG height: no pitch moment
  pitch_rate_radps_ = 0.0;
  omega_front_radps_ = speed_mps / params_.wheel_radius_m;
  omega_rear_radps_ = omega_front_radps_;
  torque_front_N_m_ = 0.0;
  torque_rear_N_m_ = 0.0;
  reference_accel_mps2_ = 0.0;
  pi_integral_mps2_ = 0.0;
  accel_mps2_ = -half_rho_cda_ * speed_mps * speed_mps / params_.mass_kg;
  front_slip_ = rear_slip_ = 0.0;
  slip_state_valid_ = false;  // the next Step computes v_den and the slips of this state
  front_force_N_ = rear_force_N_ = 0.0;
  abs_front_ = abs_rear_ = false;
  UpdateLoads();
}

double VehiclePlant::tangential_accel_mps2() const {
  return accel_mps2_ + half_rho_cda_ * speed_mps_ * std::abs(speed_mps_) / params_.mass_kg;
}

void VehiclePlant::UpdateLoads() {
  // Suspension pitch moment M = K θ + C θ̇ delivered as a couple ±M/L on the axles.
  const double transfer =
      (pitch_stiffness_ * pitch_rad_ + pitch_damping_ * pitch_rate_radps_) / params_.wheelbase_m;
  front_load_N_ = std::max(0.0, static_front_load_N_ + transfer);
  rear_load_N_ = std::max(0.0, static_rear_load_N_ - transfer);
}

void VehiclePlant::Step(double accel_command_mps2, double dt_s, const gp::FrictionProfile& true_mu) {
  if (!(dt_s > 0.0 && dt_s <= kMaxStep_s * (1.0 + 1e-12))) {
    std::ostringstream msg;
    msg.precision(17);
    msg << "VehiclePlant::Step: dt_s = " << dt_s << " is out of range: must be in (0, 0.001]";
    throw std::invalid_argument(msg.str());
  }
  if (!std::isfinite(accel_command_mps2))
    throw std::invalid_argument("VehiclePlant::Step: accel_command_mps2 must be finite");
  const VehicleParams& p = params_;
  const double h = dt_s;
  if (h != cached_dt_s_) {
    cached_dt_s_ = h;
    actuator_alpha_ = -std::expm1(-h / p.actuator_time_constant_s);  // exact for a held input
  }
  const double r = p.wheel_radius_m;
  const double V = speed_mps_;

  // --- tyres at the start of the step ---------------------------------------------
  const double mu_front = std::max(0.0, true_mu.At(position_m_ + p.cog_to_front_axle_m));
  const double mu_rear = std::max(0.0, true_mu.At(position_m_ - rear_arm_m_));
  // Axle loads are those of the current state (set by Reset / the previous step).
  // v_den, 1/v_den and the slips of this state were computed at the end of the previous
  // step by the same expressions (same bits); after Reset they are computed here.
  if (!slip_state_valid_) {
    v_den_ = std::sqrt(V * V + p.slip_regularisation_speed_mps * p.slip_regularisation_speed_mps);
    inv_v_den_ = 1.0 / v_den_;
    front_slip_ = (r * omega_front_radps_ - V) * inv_v_den_;
    rear_slip_ = (r * omega_rear_radps_ - V) * inv_v_den_;
  }
  const double v_den = v_den_;
  const double inv_v_den = inv_v_den_;
  const double slip_f = front_slip_;
  const double slip_r = rear_slip_;
  const TireEval tire_f = EvalTire(p.tire_B, p.tire_C, p.tire_D, p.tire_E, slip_f);
  // Equal slips (both wheels rolling freely or locked) give the same tyre curve value.
  const TireEval tire_r =
      slip_r == slip_f ? tire_f : EvalTire(p.tire_B, p.tire_C, p.tire_D, p.tire_E, slip_r);
  const double grip_f = mu_front * front_load_N_;
  const double grip_r = mu_rear * rear_load_N_;
  const double force_f = grip_f * tire_f.force;
  const double force_r = grip_r * tire_r.force;
  // Jacobian slopes; beyond the peak (negative slope) the step is explicit in the slip.
  const double c_f = grip_f * std::max(0.0, tire_f.slope);
  const double c_r = grip_r * std::max(0.0, tire_r.slope);

  // --- torque conversion and PI (§II-C) --------------------------------------------
  const double drag_accel = half_rho_cda_ * V * std::abs(V) / p.mass_kg;
  const double measured_tangential = accel_mps2_ + drag_accel;
  reference_accel_mps2_ += actuator_alpha_ * (accel_command_mps2 - reference_accel_mps2_);
  const double error = reference_accel_mps2_ - measured_tangential;
  // Anti-windup: freeze the integral when no axle can deliver more (every axle that
  // carries the demand is limited by ABS/TCS) or at standstill. With one axle limited
  // (e.g. the rear under the fixed 65/35 split near the friction limit) the integral
  // keeps acting and the other axle makes up the deficit.
  const bool driving = torque_rear_N_m_ > 0.0;
  const bool saturated =
      driving ? abs_rear_
              : (abs_front_ || (!p.electronic_brake_distribution && p.front_brake_share == 0.0)) &&
                    (abs_rear_ || (!p.electronic_brake_distribution && p.front_brake_share == 1.0));
  const bool freeze = saturated || V < p.standstill_speed_mps;
  if (!freeze) {
    pi_integral_mps2_ = std::clamp(pi_integral_mps2_ + p.pi_integral_gain_per_s * error * h,
                                   -p.pi_integral_limit_mps2, p.pi_integral_limit_mps2);
  }
  const double accel_total = accel_command_mps2 + p.pi_proportional_gain * error + pi_integral_mps2_;
  const double torque_total = equivalent_mass_kg_ * accel_total * r;
  double cmd_f = 0.0, cmd_r = 0.0;
  if (torque_total < 0.0) {
    const double share_f = p.electronic_brake_distribution
                               ? front_load_N_ / std::max(front_load_N_ + rear_load_N_, 1.0)
                               : p.front_brake_share;
    cmd_f = std::max(share_f * torque_total, -p.max_brake_torque_front_N_m);
    cmd_r = std::max((1.0 - share_f) * torque_total, -p.max_brake_torque_rear_N_m);
  } else {
    cmd_r = std::min(torque_total, p.max_drive_torque_N_m);  // rear-wheel drive
  }
  torque_front_N_m_ += actuator_alpha_ * (cmd_f - torque_front_N_m_);
  torque_rear_N_m_ += actuator_alpha_ * (cmd_r - torque_rear_N_m_);

  // --- ABS / TCS: limit the torque so that dκ/dt = (±κ* − κ)/τ_κ ---------------------
  const double a_prev = accel_mps2_;
  const bool limiter_on = V > p.abs_min_speed_mps;
  auto limit = [&](double torque, double slip, double force, double inertia, double& drive, double& brake,
                   bool& active) {
    drive = std::max(torque, 0.0);
    brake = std::max(-torque, 0.0);
    active = false;
    if (!limiter_on) return;
    if (brake > 0.0) {
      const double r_omega_dot =
          (1.0 + slip) * a_prev + v_den * (-p.abs_target_slip - slip) / p.abs_slip_time_constant_s;
      const double allowed = std::max(0.0, -r * force - inertia * r_omega_dot / r);
      if (brake > allowed) {
        brake = allowed;
        active = true;
      }
    } else if (drive > 0.0) {
      const double r_omega_dot =
          (1.0 + slip) * a_prev + v_den * (p.abs_target_slip - slip) / p.abs_slip_time_constant_s;
      const double allowed = std::max(0.0, r * force + inertia * r_omega_dot / r);
      if (drive > allowed) {
        drive = allowed;
        active = true;
      }
    }
  };
  double drive_f, brake_f, drive_r, brake_r;
  limit(torque_front_N_m_, slip_f, force_f, axle_inertia_front_, drive_f, brake_f, abs_front_);
  limit(torque_rear_N_m_, slip_r, force_r, axle_inertia_rear_, drive_r, brake_r, abs_rear_);

  // --- coupled linearised backward Euler for (V, ω_f, ω_r) ---------------------------
  // F_i(ω', V') ≈ F_i + a_i Δω_i + b_i ΔV with a = c r / v_den, b = c ∂κ/∂V.
  const double dv_den_dv = V * inv_v_den;
  const double a_f = c_f * r * inv_v_den;
  const double a_r = c_r * r * inv_v_den;
  const double b_f = -c_f * (1.0 + slip_f * dv_den_dv) * inv_v_den;
  const double b_r = -c_r * (1.0 + slip_r * dv_den_dv) * inv_v_den;
  const WheelStep wf =
      SolveWheel(omega_front_radps_, axle_inertia_front_, h, r, force_f, a_f, b_f, drive_f, brake_f);
  const WheelStep wr =
      SolveWheel(omega_rear_radps_, axle_inertia_rear_, h, r, force_r, a_r, b_r, drive_r, brake_r);
  const double drag = half_rho_cda_ * V * std::abs(V);
  const double drag_slope = 2.0 * half_rho_cda_ * std::abs(V);
  const double lhs = p.mass_kg - h * (b_f + b_r - drag_slope) - h * (a_f * wf.q + a_r * wr.q);
  const double rhs = h * (force_f + force_r - drag + a_f * wf.p + a_r * wr.p);
  const double dV = rhs / lhs;
  double d_omega_f = wf.p + wf.q * dV;
  double d_omega_r = wr.p + wr.q * dV;
  double omega_f = omega_front_radps_ + d_omega_f;
  double omega_r = omega_rear_radps_ + d_omega_r;
  // A braked wheel does not reverse through the ΔV coupling either.
  if (wf.brake_sign != 0 && omega_f * wf.brake_sign < 0.0) {
    omega_f = 0.0;
    d_omega_f = -omega_front_radps_;
  }
  if (wr.brake_sign != 0 && omega_r * wr.brake_sign < 0.0) {
    omega_r = 0.0;
    d_omega_r = -omega_rear_radps_;
  }
  front_force_N_ = force_f + a_f * d_omega_f + b_f * dV;
  rear_force_N_ = force_r + a_r * d_omega_r + b_r * dV;
  const double V_new = V + dV;

  // --- pitch (semi-implicit Euler), position (trapezoid) -----------------------------
  const double pitch_accel = (-p.cog_height_m * (front_force_N_ + rear_force_N_) -
                              pitch_stiffness_ * pitch_rad_ - pitch_damping_ * pitch_rate_radps_) /
                             p.pitch_inertia_kg_m2;
  pitch_rate_radps_ += h * pitch_accel;
  pitch_rad_ += h * pitch_rate_radps_;
  position_m_ += 0.5 * h * (V + V_new);
  speed_mps_ = V_new;
  omega_front_radps_ = omega_f;
  omega_rear_radps_ = omega_r;
  accel_mps2_ = dV / h;
  time_s_ += h;

  // --- outputs at the new state --------------------------------------------------------
  UpdateLoads();
  v_den_ = std::sqrt(V_new * V_new + p.slip_regularisation_speed_mps * p.slip_regularisation_speed_mps);
  inv_v_den_ = 1.0 / v_den_;
  front_slip_ = (r * omega_f - V_new) * inv_v_den_;
  rear_slip_ = (r * omega_r - V_new) * inv_v_den_;
  slip_state_valid_ = true;
}

}  // namespace fasp::sim
