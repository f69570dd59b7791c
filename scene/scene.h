// The abstract scene between sim and render (MuJoCo's mjv_updateScene → mjr_render split):
// plain data — polylines, bands, markers, vehicle poses, labels and axis
// ranges — that scene/builders.h computes from run logs, the scenario and gp's field, and
// that render/ only draws. Nothing in this header knows about sim, gp or OpenGL, so render
// depends on these types alone. All quantities are SI (positions [m], speeds [m/s],
// accelerations [m/s²], friction [−]); unit conversion for axes (km/h) is render's.
// No paper equations here; the builders cite theirs.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace fasp::scene {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// y over x, both the same length; NaN in y breaks the line (e.g. no true friction known).
struct Polyline {
  std::vector<double> x, y;
  bool empty() const { return x.empty(); }
};

/// What a band shows; render chooses its colour and legend text from this.
enum class BandKind {
  kEnvelope,         // friction envelopes μ_envL … μ_envU (8)-(10)
  kPriorBounds,      // Fig. 2: the prior's bounds (envelope of the survey prior)
  kPosterior,        // GP posterior mean ± z·σ (16), two-sided probability `level`
  kPosteriorBounds,  // posterior bounds (37)-(38) at risk `level`
  kSafeSpeed,        // Fig. 3: the safe speed envelope [0, √(2 g m_lower (s_stop − s))]
};

/// A filled region lower(x) … upper(x) (all three the same length).
struct Band {
  BandKind kind = BandKind::kEnvelope;
  /// kPosterior: the two-sided probability of mean ± z σ (0.95 ⇒ z = 1.96);
  /// kPosteriorBounds: the risk α of (37)-(38). NaN otherwise.
  double level = kNaN;
  std::vector<double> x, lower, upper;
  bool empty() const { return x.empty(); }
};

/// Points (x, y); error bars are lower … upper at x (same length as x).
struct Markers {
  std::vector<double> x, y;
  std::vector<double> lower, upper;  // empty: no error bars
  std::size_t size() const { return x.size(); }
};

struct AxisRange {
  double min = 0.0, max = 1.0;
};

/// One vehicle at one instant. `s_m` is the logged position in sim's convention: the ego's
/// front bumper and the lead's rear bumper (gap = lead.s_m − ego.s_m).
struct VehiclePose {
  double s_m = 0.0;
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
};

// ---- Fig. 2: GP regression on binned ABS friction data ----------------------------------

struct GpRegressionScene {
  AxisRange x;
  Band prior_bounds;        // kPriorBounds: the survey prior's envelope (±0.1)
  Band posterior;           // kPosterior at level 0.95
  Polyline prior_mean;      // double-sigmoid prior mean (8)
  Polyline truth;           // the known true profile
  Polyline posterior_mean;  // posterior mean (16)
  Markers bins;             // binned ABS estimates with ±z·s.e. error bars (z of `posterior`)
};

// ---- Fig. 3: one AEB run -------------------------------------------------------------------

struct AebRunScene {
  AxisRange x;
  Polyline speed;                     // v(s) of the plant [m/s]
  Polyline accel, command;            // a(s), command(s) [m/s²]
  Band safe_speed;                    // kSafeSpeed over the control updates [m/s]
  std::vector<Polyline> predictions;  // MPC speed plans v(s), the first at or after every 10 m
  Polyline bound;                     // m_lower at each control update (first plan node)
  Band envelope;                      // kEnvelope on a fine grid over x
  Polyline truth;                     // true friction on the same grid
  double braking_start_m = 0.0, stop_m = 0.0;
  bool hit = false;
  double risk = 0.0;
  double impact_speed_mps = kNaN;  // NaN: the run stopped before the stop point
};

// ---- Fig. 4: one ACC run -------------------------------------------------------------------

struct AccSnapshot {
  double time_s = 0.0;
  VehiclePose ego;
  std::optional<VehiclePose> lead;
  double gap_m = kNaN;
  Band posterior_bounds;  // kPosteriorBounds (37)-(38) seen from the ego over the camera range
  Polyline camera;        // camera confidence c_cam(s − ego) (11) over 1.5 × the view distance
};

struct AccRunScene {
  AxisRange x;
  Band envelope;  // kEnvelope over x
  Polyline truth;
  double risk = 0.0;
  std::vector<AccSnapshot> snapshots;  // five, evenly spaced in time over the run
};

// ---- One video frame -----------------------------------------------------------------------

struct FrameScene {
  // Header.
  bool aeb = true;
  double time_s = 0.0;
  std::string mode;  // supervisor mode of the control update in force ("" before the first)
  double risk = 0.0;
  double gap_m = kNaN;  // ACC only
  bool abs_active = false;
  std::string scenario_name;
  int run_index = 0;

  // Road strip: true friction in cells over the road window `road_x`.
  AxisRange road_x;
  std::vector<double> cell_edges_m;   // n + 1
  std::vector<double> cell_mu;        // n; NaN when the true friction is not logged
  std::optional<double> stop_m;       // AEB stop point
  std::optional<double> tail_from_m;  // horizon end / start of the tail of the current plan
  VehiclePose ego;
  std::optional<VehiclePose> lead;

  // Friction ahead: bands in drawing order (the envelope first; a friction estimator's
  // posterior band can follow), the truth, the bound m_lower of the current plan.
  std::vector<Band> friction_bands;
  Polyline truth;
  Polyline plan_mu_lower;
  /// Closed-loop estimation: the friction observations available at this time
  /// on the road window, with ±2 noise_std bars (empty without estimation).
  Markers observations;
  AxisRange friction_y;

  // Speed over position.
  Polyline speed_so_far;
  Polyline lead_speed_so_far;  // ACC only
  Polyline plan_speed;         // current MPC prediction
  /// (s at the horizon end, terminal speed bound (32)) of the update in force, whenever the
  /// tail is active and the bound is finite, with or without a plan.
  std::optional<std::pair<double, double>> tail_bound;
  /// Why plan_speed is empty at an update that is in force, for the legend: the lines say
  /// which command replaced the plan and why (a full-braking fallback after a failed or
  /// infeasible solve, the full-braking mode, the RSS baseline). Empty when a plan is shown
  /// and before the first update.
  std::vector<std::string> no_plan_reason;
  AxisRange speed_y;

  // Acceleration over time.
  Polyline accel, command;
  AxisRange time_x;
};

/// The frames of one run: the scene at any simulated time. render::WriteRunFrames calls At
/// from several threads at once, so implementations must be safe for concurrent const use.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Simulated time of the last logged sample [s] (frames cover [0, end_time_s]).
  virtual double end_time_s() const = 0;
  virtual FrameScene At(double t_s) const = 0;
};

// ---- Closed-loop friction estimation --------------------------------------------------------

/// One moment of a run: prior and posterior bands (37)-(38) along the road, the posterior
/// mean, the truth, the observations available then by source (±2 noise_std bars).
struct EstimationPanel {
  double time_s = 0.0;
  double ego_m = 0.0;
  int observation_count = 0;
  Band prior;      // kPriorBounds: prior m ± z_{1−α} σ
  Band posterior;  // kPosteriorBounds at risk α
  Polyline posterior_mean, truth;
  Markers abs, slip_slope, reports;
};

struct EstimationScene {
  std::string title;
  std::vector<EstimationPanel> panels;
  AxisRange x, y;
};

// ---- Calibration suite ---------------------------------------------------------------------

struct CalibrationSuitePoint {
  std::string road;
  bool acc = false;
  double risk = 0.0;
  double hit_rate = 0.0;
  double ci95_low = 0.0, ci95_high = 0.0;
  long hits = 0, runs = 0;
  bool holds = true;
};

}  // namespace fasp::scene
