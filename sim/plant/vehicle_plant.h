// The evaluation plant of the simulation environment (paper §II-C, Fig. 1): a straight-road
// double-track vehicle reduced by left/right symmetry to one front and one rear "axle"
// (each carries two wheels' worth of load, inertia and torque), with
//   - longitudinal motion s, V, aerodynamic drag ½ ρ c_d A V|V| (slope and rolling
//     resistance neglected, §II-B-b);
//   - body pitch θ, θ̇ on a suspension spring–damper; the suspension pitch moment is
//     delivered to the axles as a couple ±M/L, which is the dynamic load transfer;
//   - wheel spin ω_f, ω_r with a Magic Formula longitudinal tyre force
//     F = μ(s_axle)·F_z·D·sin(C·atan(Bκ − E(Bκ − atan Bκ))), where each axle reads the
//     true friction at its own road position (front s + l_f, rear s − l_r);
//   - a first-order torque actuator lag per axle;
//   - torque conversion (demand → m_eq·a·r at the wheels, fixed front/rear brake split,
//     rear-wheel drive), a PI controller on the acceleration error, and an ABS/TCS that
//     limits wheel torque so that |κ| settles just below the Magic Formula peak slip.
// This is *not* the MPC's particle model (3); it is the "truth" the MPC is evaluated on.
//
// Convention for the demand (shared with the particle model (3)): the acceleration
// command is the tangential acceleration a_v produced by the tyres, drag excluded, so that
// V̇ = a_v − k_d V² holds for the plant as it does for (3). Torque conversion therefore
// does not add drag compensation; the PI compares the demand with the measured
// tangential acceleration V̇ + k_d V² (ideal accelerometer plus the drag the vehicle
// knows it has). A controller that wants to hold speed commands k_d V².
//
// Integration (fixed step, dt <= 1 ms): the stiff tyre–wheel–body coupling (V, ω_f, ω_r)
// is advanced by one linearised backward-Euler step (the 3×3 system has arrow structure
// and is solved in closed form), with the brake modelled as Coulomb friction on the
// wheel solved exactly for the linearised step (a brake holds a wheel at ω = 0 instead of
// reversing it). Slip is regularised as κ = (rω − V)/sqrt(V² + v_ε²). Pitch uses
// semi-implicit Euler, position the trapezoidal rule. This is stable at standstill:
// with a braking command the wheels stick and V decays to zero without creeping.
#pragma once

#include "gp/friction_field.h"
#include "gp/friction_sampler.h"

namespace fasp::sim {

/// Parameters of the evaluation plant. Vehicle data describe a compact electric SUV like
/// the paper's Volvo EX40 (§II-C); the paper gives none of these numbers, so each one is
/// either cited or marked as an assumption with its reason.
struct VehicleParams {
  // --- body -------------------------------------------------------------------------
  /// m, total vehicle mass incl. wheels [kg]. > 0. Source: Volvo's figure for the
  /// twin-motor XC40 Recharge is 2,150–2,250 kg depending on equipment (press reports of
  /// the 2019 launch); the single-motor EX40 is lighter. Assumption: 2,100 kg, the
  /// paper's vehicle class (the issue's ≈ 2,100 kg).
  double mass_kg = 2100.0;
  /// L, wheelbase [m]. > 0. Source: Volvo XC40/EX40 manufacturer data, 2,702 mm.
  double wheelbase_m = 2.702;
  /// l_f, CoG to front axle [m]. In (0, wheelbase_m). Assumption: 51 % static front
  /// load (l_f = 0.489 L) because the floor battery centres the mass and the single
  /// rear motor of the EX40 offsets the front crash structure; no published split.
  double cog_to_front_axle_m = 1.32;
  /// h, CoG height above ground [m]. > 0. Assumption: 0.60 m, a typical value for a
  /// compact SUV lowered by a floor battery (ICE SUVs ≈ 0.65–0.70 m).
  double cog_height_m = 0.60;
  /// I_y, pitch moment of inertia of the body [kg m²]. > 0. Assumption: m·k² with a
  /// pitch radius of gyration k ≈ 1.29 m (≈ 0.48 L), the usual range 0.45–0.5 L.
  double pitch_inertia_kg_m2 = 3500.0;
  /// Suspension wheel rate per front corner [N/m]. > 0. Assumption: 32 kN/m, which with
  /// the rear rate gives a 1.3 Hz pitch frequency, typical for passenger SUVs.
  double spring_rate_front_N_per_m = 32000.0;
  /// Suspension wheel rate per rear corner [N/m]. > 0. Assumption: as front (flat ride
  /// tuning varies rear by ±10 %; the pitch model only needs the sum k_f l_f² + k_r l_r²).
  double spring_rate_rear_N_per_m = 32000.0;
  /// Damping rate per front corner [N s/m]. >= 0. Assumption: 3.1 kN s/m, giving a pitch
  /// damping ratio ≈ 0.4 (comfort-oriented passenger cars: 0.3–0.5).
  double damping_rate_front_N_s_per_m = 3100.0;
  /// Damping rate per rear corner [N s/m]. >= 0. Assumption: as front.
  double damping_rate_rear_N_s_per_m = 3100.0;
  // --- aerodynamics -----------------------------------------------------------------
  /// ρ, air density [kg/m³]. > 0. Assumption: 1.2 (ISA sea level at ≈ 20 °C).
  double air_density_kg_per_m3 = 1.2;
  /// c_d A, drag area [m²]. >= 0. Assumption: c_d ≈ 0.33 times A ≈ 2.6 m² (0.85 ×
  /// 1.863 m body width × 1.652 m height of the XC40); no published c_d for the EX40.
  double drag_area_m2 = 0.86;
  // --- wheels and tyres -------------------------------------------------------------
  /// r, effective rolling radius [m]. > 0. Assumption: 235/50 R19 (XC40 Recharge
  /// fitment) has 0.359 m unloaded radius; rolling radius ≈ 0.97 of it.
  double wheel_radius_m = 0.35;
  /// J_w, spin inertia of ONE wheel (rim, tyre, disc, hub, half-shaft) [kg m²]. > 0.
  /// Assumption: 1.3 kg m², typical for 19" passenger-car wheels with brake discs;
  /// the rear motor's reflected inertia is neglected.
  double wheel_inertia_kg_m2 = 1.3;
  /// B, Magic Formula stiffness factor [-]. > 0. Source: the widely used "dry tarmac"
  /// set (B, C, D, E) = (10, 1.9, 1, 0.97) of typical longitudinal coefficients after
  /// Pacejka (Tire and Vehicle Dynamics), as listed with the MathWorks Simscape
  /// "Tire-Road Interaction (Magic Formula)" block. The road friction enters as the scale
  /// μ(s) on D, so B, C, E only shape the curve; its peak slip is ≈ 0.18.
  double tire_B = 10.0;
  /// C, Magic Formula shape factor [-]. In (1, 2): a peak exists. Source: as tire_B.
  double tire_C = 1.9;
  /// D, Magic Formula peak factor relative to μ F_z [-]. > 0. Source: as tire_B; D = 1 so
  /// that the peak force equals μ(s)·F_z and μ is the friction coefficient of the paper.
  double tire_D = 1.0;
  /// E, Magic Formula curvature factor [-]. <= 1. Source: as tire_B.
  double tire_E = 0.97;
  /// v_ε, slip regularisation speed in κ = (rω − V)/sqrt(V² + v_ε²) [m/s]. > 0.
  /// Assumption: 0.3 m/s; changes κ by < 0.1 % above 7 m/s and makes the tyre a pure
  /// viscous damper between wheel and road at standstill (no spring, so no oscillation).
  double slip_regularisation_speed_mps = 0.3;
  // --- actuation --------------------------------------------------------------------
  /// Torque actuator lag time constant (brake and drive, per axle) [s]. > 0.
  /// Assumption: 0.15 s, the middle of the 0.1–0.2 s range of brake-by-wire chains;
  /// it plays the role of τ_av of (3) for the plant.
  double actuator_time_constant_s = 0.15;
  /// Share of the total brake torque on the front axle [-]. In [0, 1]. Assumption: 0.65,
  /// a common fixed front bias; the ideal split at 0.8 g for this CoG is ≈ 0.69, so
  /// the rear axle over-brakes slightly on high μ and its ABS intervenes.
  double front_brake_share = 0.65;
  /// Electronic brake-force distribution: when true the brake torque is split in
  /// proportion to the current axle loads (equal friction utilisation on both axles, the
  /// "ideal" distribution EBD approximates) instead of the fixed front_brake_share.
  /// Assumption: EBD is standard on current cars (and the EX40); without it the rear
  /// axle saturates below the friction limit under load transfer (at μ ≲ 0.9 and 0.8 g)
  /// and the plant cannot deliver the deceleration the MPC plans at its bound.
  bool electronic_brake_distribution = true;
  /// Maximum brake torque of the front axle (two wheels) [N m]. > 0. Assumption: enough
  /// to lock the wheels on μ = 1.2 with full load transfer (≈ 6.5 kN m).
  double max_brake_torque_front_N_m = 8000.0;
  /// Maximum brake torque of the rear axle (two wheels) [N m]. > 0. Assumption: as front.
  double max_brake_torque_rear_N_m = 4000.0;
  /// Maximum drive torque at the rear axle [N m]. >= 0. Source for rear drive: the
  /// single-motor EX40 (MY2024 on) drives the rear axle (Autocar long-term review).
  /// Assumption for the value: 420 N m motor torque × ≈ 10 reduction ≈ 4 kN m.
  double max_drive_torque_N_m = 4000.0;
  /// K_p, PI proportional gain on the acceleration error [-]. >= 0. Assumption: 0.2.
  /// The demand passes through a reference lag with the actuator time constant before it
  /// is compared with the measurement, so the PI corrects model error (load transfer,
  /// wheel inertia, tyre slip) and does not integrate the expected lag transient.
  double pi_proportional_gain = 0.2;
  /// K_i, PI integral gain [1/s]. >= 0. Assumption: 2.0 1/s; with the lag the loop
  /// τ s² + (1 + K_p) s + K_i has damping ratio ≈ 1.1 (no overshoot).
  double pi_integral_gain_per_s = 2.0;
  /// Clamp of the PI integral state [m/s²]. >= 0. Assumption: 1.0 m/s², model errors
  /// are smaller; the integral is frozen while every loaded axle is ABS/TCS-limited
  /// (no more force to get) and at standstill.
  double pi_integral_limit_mps2 = 1.0;
  // --- ABS / TCS ----------------------------------------------------------------------
  /// κ*, slip the ABS (braking) and TCS (drive) regulate to when they limit torque [-].
  /// In (0, 1). Assumption: 0.15, just below the Magic Formula peak slip (≈ 0.18 for the
  /// default B, C, E), where the force is > 99.8 % of the peak.
  double abs_target_slip = 0.15;
  /// τ_κ, time constant with which the limiter pulls the slip to κ* [s]. > 0.
  /// Assumption: 20 ms (ABS modulators act within 10–30 ms); must exceed dt/2.
  double abs_slip_time_constant_s = 0.02;
  /// Below this speed the ABS is off and the wheels may lock [m/s]. >= 0.
  /// Assumption: 1.0 m/s (3.6 km/h), production ABS cut-outs are at 3–7 km/h.
  double abs_min_speed_mps = 1.0;
  /// Speed below which the PI integral is frozen (standstill) [m/s]. >= 0. Assumption.
  double standstill_speed_mps = 0.3;
  /// g [m/s²]. > 0.
  double gravity_mps2 = gp::kGravity_mps2;

  /// l_r = L − l_f [m].
  double cog_to_rear_axle_m() const { return wheelbase_m - cog_to_front_axle_m; }
  /// k_d = ½ ρ c_d A / m [1/m], the drag coefficient of the particle model (3) that
  /// matches this plant.
  double drag_per_m() const { return 0.5 * air_density_kg_per_m3 * drag_area_m2 / mass_kg; }
  /// Static axle loads [N].
  double static_front_load_N() const;
  double static_rear_load_N() const;
  /// Slip at which the Magic Formula force peaks (for these B, C, E), found numerically.
  double peak_slip() const;
  /// Throws std::invalid_argument naming the bad field, its value and the allowed range.
  void Validate() const;
};

/// Magic Formula longitudinal force per unit (μ F_z): D sin(C atan(Bκ − E(Bκ − atan Bκ))).
double MagicFormula(const VehicleParams& p, double slip);

class VehiclePlant {
 public:
  /// Validates params (throws std::invalid_argument).
  explicit VehiclePlant(const VehicleParams& params);

  /// Starts at rest state for that speed: wheels rolling freely, pitch at static
  /// equilibrium, actuators at zero, time 0. Throws std::invalid_argument if speed < 0
  /// or a value is not finite.
  void Reset(double position_m, double speed_mps);

  /// Advances by dt_s (0 < dt_s <= 1 ms) holding accel_command_mps2 (tangential
  /// acceleration demand a_vd, drag excluded, see the file comment); true_mu(s) gives
  /// the true friction at road position s. Throws std::invalid_argument on a bad dt_s or
  /// a non-finite command.
  void Step(double accel_command_mps2, double dt_s, const gp::FrictionProfile& true_mu);

  double time_s() const { return time_s_; }
  /// s, CoG position [m].
  double position_m() const { return position_m_; }
  double speed_mps() const { return speed_mps_; }
  /// Actual longitudinal acceleration dV/dt over the last step [m/s²] (drag included).
  double accel_mps2() const { return accel_mps2_; }
  /// Tangential acceleration from the tyres, dV/dt + k_d V² [m/s²]: the a_v of (3).
  double tangential_accel_mps2() const;
  /// θ, pitch angle, positive nose down [rad].
  double pitch_rad() const { return pitch_rad_; }
  double pitch_rate_radps() const { return pitch_rate_radps_; }
  /// Axle loads (two wheels) [N].
  double front_load_N() const { return front_load_N_; }
  double rear_load_N() const { return rear_load_N_; }
  /// Longitudinal slip κ of each axle (negative when braking).
  double front_slip() const { return front_slip_; }
  double rear_slip() const { return rear_slip_; }
  /// Wheel angular speeds [rad/s].
  double front_wheel_speed_radps() const { return omega_front_radps_; }
  double rear_wheel_speed_radps() const { return omega_rear_radps_; }
  /// Tyre forces of the axles over the last step [N] (positive forward).
  double front_tire_force_N() const { return front_force_N_; }
  double rear_tire_force_N() const { return rear_force_N_; }
  /// Actuator torque states (signed: > 0 drive, < 0 brake) [N m].
  double front_actuator_torque_N_m() const { return torque_front_N_m_; }
  double rear_actuator_torque_N_m() const { return torque_rear_N_m_; }
  /// True if the ABS (or TCS) limited the torque of either axle in the last step.
  bool abs_active() const { return abs_front_ || abs_rear_; }
  bool abs_front_active() const { return abs_front_; }
  bool abs_rear_active() const { return abs_rear_; }
  /// Road positions of the axles, s + l_f and s − l_r [m].
  double front_axle_position_m() const { return position_m_ + params_.cog_to_front_axle_m; }
  double rear_axle_position_m() const { return position_m_ - rear_arm_m_; }
  const VehicleParams& params() const { return params_; }

 private:
  void UpdateLoads();

  VehicleParams params_;
  // Derived constants.
  double rear_arm_m_ = 0.0;          // l_r
  double axle_inertia_front_ = 0.0;  // 2 J_w
  double axle_inertia_rear_ = 0.0;
  double equivalent_mass_kg_ = 0.0;  // m + 4 J_w / r²
  double pitch_stiffness_ = 0.0;     // k_f l_f² + k_r l_r² (axle rates) [N m/rad]
  double pitch_damping_ = 0.0;       // c_f l_f² + c_r l_r² [N m s/rad]
  double half_rho_cda_ = 0.0;
  double static_front_load_N_ = 0.0, static_rear_load_N_ = 0.0;
  double cached_dt_s_ = -1.0, actuator_alpha_ = 0.0;
  // State.
  double time_s_ = 0.0;
  double position_m_ = 0.0, speed_mps_ = 0.0;
  double pitch_rad_ = 0.0, pitch_rate_radps_ = 0.0;
  double omega_front_radps_ = 0.0, omega_rear_radps_ = 0.0;
  double torque_front_N_m_ = 0.0, torque_rear_N_m_ = 0.0;
  double reference_accel_mps2_ = 0.0;  // demand through the reference lag
  double pi_integral_mps2_ = 0.0;
  // Outputs of the last step.
  double accel_mps2_ = 0.0;
  double front_load_N_ = 0.0, rear_load_N_ = 0.0;
  double front_slip_ = 0.0, rear_slip_ = 0.0;
  // sqrt(V² + v_ε²), its inverse and the slips above for the current state, valid after a
  // Step (Reset reports zero slips and leaves them to the next Step).
  double v_den_ = 1.0, inv_v_den_ = 1.0;
  bool slip_state_valid_ = false;
  double front_force_N_ = 0.0, rear_force_N_ = 0.0;
  bool abs_front_ = false, abs_rear_ = false;
};

}  // namespace fasp::sim
