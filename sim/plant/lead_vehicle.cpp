// Lead vehicle of §X: particle model (3) in time, RK4, braking at its true friction limit
// from `brake_at_m` down to V_f. See lead_vehicle.h for the braking logic choices.
#include "sim/plant/lead_vehicle.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "controller/particle_model.h"

namespace fasp::sim {
namespace {

[[noreturn]] void FailLead(const char* field, double value, const char* range) {
  std::ostringstream msg;
  msg.precision(17);
  msg << "LeadVehicleParams." << field << " = " << value << " is out of range: must be " << range;
  throw std::invalid_argument(msg.str());
}

}  // namespace

void LeadVehicleParams::Validate() const {
  if (!(tau_av_s > 0.0) || !std::isfinite(tau_av_s)) FailLead("tau_av_s", tau_av_s, "> 0 and finite");
  if (!(drag_per_m >= 0.0) || !std::isfinite(drag_per_m))
    FailLead("drag_per_m", drag_per_m, ">= 0 and finite");
  if (!std::isfinite(brake_at_m)) FailLead("brake_at_m", brake_at_m, "finite");
  if (!(final_speed_mps >= 0.0) || !std::isfinite(final_speed_mps))
    FailLead("final_speed_mps", final_speed_mps, ">= 0 and finite");
  if (!(hold_gain_per_s >= 0.0) || !std::isfinite(hold_gain_per_s))
    FailLead("hold_gain_per_s", hold_gain_per_s, ">= 0 and finite");
  if (!(gravity_mps2 > 0.0) || !std::isfinite(gravity_mps2))
    FailLead("gravity_mps2", gravity_mps2, "> 0 and finite");
}

LeadVehicle::LeadVehicle(const LeadVehicleParams& params) : params_(params) {
  params_.Validate();
  Reset(0.0, 0.0);
}

void LeadVehicle::Reset(double position_m, double speed_mps) {
  if (!std::isfinite(position_m))
    throw std::invalid_argument("LeadVehicle::Reset: position_m must be finite");
  if (!(speed_mps >= 0.0) || !std::isfinite(speed_mps)) {
    std::ostringstream msg;
    msg << "LeadVehicle::Reset: speed_mps = " << speed_mps << " must be >= 0 and finite";
    throw std::invalid_argument(msg.str());
  }
  time_s_ = 0.0;
  position_m_ = position_m;
  speed_mps_ = speed_mps;
  cruise_speed_mps_ = speed_mps;
  tangential_accel_mps2_ = params_.drag_per_m * speed_mps * speed_mps;
  demand_mps2_ = tangential_accel_mps2_;
  phase_ = Phase::kCruise;
  braking_start_time_s_ = braking_start_position_m_ = braking_start_speed_mps_ = kNaN;
  final_speed_time_s_ = final_speed_position_m_ = kNaN;
}

double LeadVehicle::accel_mps2() const {
  return controller::ParticleSpeedRate(params_.drag_per_m, speed_mps_, tangential_accel_mps2_);
}

void LeadVehicle::Step(double dt_s, const gp::FrictionProfile& true_mu) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    std::ostringstream msg;
    msg << "LeadVehicle::Step: dt_s = " << dt_s << " must be > 0 and finite";
    throw std::invalid_argument(msg.str());
  }
  const LeadVehicleParams& p = params_;
  if (phase_ == Phase::kCruise && position_m_ >= p.brake_at_m) {
    phase_ = Phase::kBraking;
    braking_start_time_s_ = time_s_;
    braking_start_position_m_ = position_m_;
    braking_start_speed_mps_ = speed_mps_;
  }
  if (phase_ == Phase::kBraking && speed_mps_ <= p.final_speed_mps) {
    phase_ = Phase::kHolding;
    final_speed_time_s_ = time_s_;
    final_speed_position_m_ = position_m_;
  }
  switch (phase_) {
    case Phase::kCruise:
      demand_mps2_ = p.drag_per_m * cruise_speed_mps_ * cruise_speed_mps_ +
                     p.hold_gain_per_s * (cruise_speed_mps_ - speed_mps_);
      break;
    case Phase::kBraking:
      demand_mps2_ = -p.gravity_mps2 * std::max(0.0, true_mu.At(position_m_));
      break;
    case Phase::kHolding:
      demand_mps2_ = p.drag_per_m * p.final_speed_mps * p.final_speed_mps +
                     p.hold_gain_per_s * (p.final_speed_mps - speed_mps_);
      break;
  }
  // RK4 of (3) on x = (s, V, a_v) (controller/particle_model.h). While braking the demand
  // is a function of the state, a_vd = −g μ(s), evaluated at every stage; otherwise it is
  // held over the step.
  const bool braking = phase_ == Phase::kBraking;
  auto demand = [&](double s) {
    return braking ? -p.gravity_mps2 * std::max(0.0, true_mu.At(s)) : demand_mps2_;
  };
  const controller::ParticleState x{position_m_, speed_mps_, tangential_accel_mps2_};
  controller::ParticleState next;
  // Equilibrium under a held demand (the lead cruising before it brakes): V̇ = 0 and ȧ_v = 0
  // at the start make every RK4 stage start from (V, a_v) itself, so every slope is the
  // same zero and the step returns V and a_v unchanged and s + h/6 (V + 2V + 2V + V): the
  // values ParticleRk4Step computes then, bit for bit, without its four stages. V > 0 and
  // a_v > 0 keep signed zeros out of it (V + 0 = V, a_v + 0 = a_v exactly).
  const double inv_tau = 1.0 / p.tau_av_s;
  if (!braking && x.speed_mps > 0.0 && x.accel_mps2 > 0.0 &&
      controller::ParticleSpeedRate(p.drag_per_m, x.speed_mps, x.accel_mps2) == 0.0 &&
      controller::ParticleAccelRate(inv_tau, x.accel_mps2, demand_mps2_) == 0.0) {
    const double v = x.speed_mps;
    next.position_m = x.position_m + dt_s / 6.0 * (v + 2.0 * v + 2.0 * v + v);
    next.speed_mps = v;
    next.accel_mps2 = x.accel_mps2;
  } else {
    next = controller::ParticleRk4Step(p.drag_per_m, p.tau_av_s, dt_s, x, demand_mps2_, demand);
  }
  position_m_ = next.position_m;
  speed_mps_ = next.speed_mps;
  tangential_accel_mps2_ = next.accel_mps2;
  if (speed_mps_ < 0.0) {
    speed_mps_ = 0.0;
    if (tangential_accel_mps2_ < 0.0) tangential_accel_mps2_ = 0.0;
  }
  time_s_ += dt_s;
}

}  // namespace fasp::sim
