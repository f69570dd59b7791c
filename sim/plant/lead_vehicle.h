// The lead vehicle of the ACC scenario (paper §X): a particle following the model (3) in
// time,
//     ṡ = V,   V̇ = a_v − k_d V|V|,   ȧ_v = (a_vd − a_v)/τ_av,
// integrated with classical RK4 at the plant step (controller/particle_model.h). Braking logic (§X): it
// cruises at its initial speed; when its position reaches `brake_at_m` it brakes at its true friction limit
// a_vd = −g μ_true(s_lead), reading the friction under itself at every RK4 stage (the demand is then a
// function of the state, so the step stays 4th order on varying friction), until its speed reaches V_f; then
// it holds V_f. Cruise/hold demands are held over a step.
//
// Choices (the paper states only "begins braking at 175 m, and stops at V_f = 5 km/h"):
//  - Cruise and hold demands are drag compensation plus a weak speed feedback,
//    a_vd = k_d V_t² + k_hold (V_t − V), with V_t the cruise speed or V_f. At the
//    initial steady state (a_v = k_d V0², set by Reset) the feedback term is zero, so the
//    cruise is exactly drag compensation. After braking the lag makes the speed undershoot
//    V_f by ≈ g μ τ_av; the feedback brings it back to V_f instead of leaving the lead
//    crawling at the undershoot speed. k_hold = 0 gives pure drag compensation.
//  - Braking ends at the first step that starts with V <= V_f.
//  - The speed never becomes negative (a braking car does not reverse): if a step ends
//    with V < 0, V is set to 0 and a negative a_v to 0.
#pragma once

#include <limits>

#include "gp/friction_field.h"
#include "gp/friction_sampler.h"
#include "sim/plant/vehicle_plant.h"

namespace fasp::sim {

struct LeadVehicleParams {
  /// τ_av, actuator lag of (3) [s]. > 0. Assumption: the ego plant's actuator time
  /// constant (0.15 s), i.e. the lead is a car like the ego (§II-B-d).
  double tau_av_s = VehicleParams{}.actuator_time_constant_s;
  /// k_d of (3) [1/m]. >= 0. Assumption: that of the ego plant, ½ρ c_d A / m.
  double drag_per_m = VehicleParams{}.drag_per_m();
  /// Lead position at which it starts braking (§X: 175 m) [m]. Finite.
  double brake_at_m = 175.0;
  /// V_f, speed it brakes down to and then holds (§X: 5 km/h) [m/s]. >= 0.
  double final_speed_mps = 5.0 / 3.6;
  /// k_hold, speed feedback of the cruise/hold demand [1/s]. >= 0. Assumption: 1 1/s
  /// (returns to V_f within a few seconds, no overshoot with τ_av = 0.15 s).
  double hold_gain_per_s = 1.0;
  /// g [m/s²]. > 0.
  double gravity_mps2 = gp::kGravity_mps2;
  /// Throws std::invalid_argument naming the bad field, its value and the allowed range.
  void Validate() const;
};

class LeadVehicle {
 public:
  enum class Phase { kCruise, kBraking, kHolding };

  /// Validates params (throws std::invalid_argument).
  explicit LeadVehicle(const LeadVehicleParams& params);

  /// Cruise at speed_mps from position_m: a_v = k_d V² (steady state), time 0.
  /// Throws std::invalid_argument if speed_mps < 0 or a value is not finite.
  void Reset(double position_m, double speed_mps);

  /// Advances by dt_s (> 0); true_mu(s) is the true friction. Throws on a bad dt_s.
  void Step(double dt_s, const gp::FrictionProfile& true_mu);

  double time_s() const { return time_s_; }
  double position_m() const { return position_m_; }
  double speed_mps() const { return speed_mps_; }
  /// dV/dt = a_v − k_d V|V| at the current state [m/s²].
  double accel_mps2() const;
  /// a_v, the tangential acceleration state of (3) [m/s²].
  double tangential_accel_mps2() const { return tangential_accel_mps2_; }
  /// a_vd at the start of the last step [m/s²].
  double demand_mps2() const { return demand_mps2_; }
  Phase phase() const { return phase_; }
  bool braking_started() const { return phase_ != Phase::kCruise; }
  /// Time/position/speed at which braking started (NaN before).
  double braking_start_time_s() const { return braking_start_time_s_; }
  double braking_start_position_m() const { return braking_start_position_m_; }
  double braking_start_speed_mps() const { return braking_start_speed_mps_; }
  /// Braking ended (speed reached V_f); time and position when it did (NaN before).
  bool final_speed_reached() const { return phase_ == Phase::kHolding; }
  double final_speed_time_s() const { return final_speed_time_s_; }
  double final_speed_position_m() const { return final_speed_position_m_; }
  const LeadVehicleParams& params() const { return params_; }

 private:
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  LeadVehicleParams params_;
  double time_s_ = 0.0;
  double position_m_ = 0.0, speed_mps_ = 0.0, tangential_accel_mps2_ = 0.0;
  double cruise_speed_mps_ = 0.0;
  double demand_mps2_ = 0.0;
  Phase phase_ = Phase::kCruise;
  double braking_start_time_s_ = kNaN, braking_start_position_m_ = kNaN;
  double braking_start_speed_mps_ = kNaN;
  double final_speed_time_s_ = kNaN, final_speed_position_m_ = kNaN;
};

}  // namespace fasp::sim
