// Scenario files (TOML, read with toml++): typed options with defaults, units and
// validation, `extends = "base.toml"` composition, the vehicle (`scenario.vehicle` and
// [vehicle]), and `[[sweep]]` expansion into a full factorial of scenarios.
// Every key is described once, in sim/scenario/scenario_schema.cpp (docs/scenarios.md is generated
// from it). Errors name file:line:column of the file the value came from, the key, the
// value and the allowed range (ScenarioError; `fasp` exits 2).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "controller/rss_baseline.h"
#include "controller/supervisor.h"
#include "gp/friction_field.h"
#include "gp/friction_sampler.h"
#include "results/batch_kinds.h"
#include "sim/plant/friction_estimator.h"
#include "sim/plant/vehicle_plant.h"

namespace fasp::sim {

/// A bad scenario file: message is "file:line:column: key 'a.b': ..." (or "file: ...").
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "aeb" or "acc" (one list of names: results::kModes).
using Mode = results::Mode;

/// Smallest accepted risk (controller.risk, --risk) [-]. Assumption, not from the paper:
/// the quantile z_{1−ε} is computed from 1 − ε, which double precision resolves only to
/// ~1.1e-16, so below 1e-12 ε is off by more than 1e-4 of itself (and 1e-320 gives z = inf).
inline constexpr double kMinRisk = 1e-12;

/// `controller.braking_model` when a file does not set it (see controller::BrakingModel and
/// docs/calibration.md for the measurement that chose it). The paper's files set "paper".
inline constexpr controller::BrakingModel kDefaultBrakingModel = controller::BrakingModel::kFullStop;
/// "mpc" or "rss_baseline" (one list of names: results::kControllerKinds).
using ControllerKind = results::ControllerKind;

/// AEB reading of §IX: until braking_start_m the controller must always be able to stop
/// within cruise_stopping_distance_m; from there S*(s) = stop_at_m − s (eq. 27).
struct AebOptions {
  /// Braking begins at 50 m (§IX) [m].
  double braking_start_m = 50.0;
  /// V_f must be reached by 80 m (§IX) [m]. > braking_start_m.
  double stop_at_m = 80.0;
  /// S* = 30 m during the cruise phase (§IX) [m]. > 0.
  double cruise_stopping_distance_m = 30.0;
};

struct AccOptions {
  /// Initial ego–lead distance 50 m (§X) [m]. > 0.
  double initial_gap_m = 50.0;
  /// Lead speed 60 km/h (§X) [m/s]. > 0.
  double lead_speed_mps = 60.0 / 3.6;
  /// The lead starts braking at 175 m (§X) [m].
  double lead_brake_at_m = 175.0;
};

struct RssOptions {
  /// k1, k2 of (44) (§X-B: [15, 0.2]).
  double k1 = 15.0;
  double k2 = 0.2;
  /// Reading of (41)-(44): rss.clip = "lower_bound" (−m̄_lower g, as written),
  /// "ego_lower_bound" (−m_lower(s) g) or "none" (tyres/ABS only); rss.window = "to_lead"
  /// ([s, s_lead], as written) or "to_stop" (the ego's stopping stretch of (29)). See
  /// controller/rss_baseline.h and table4_acc_baseline.toml.
  controller::RssReading reading;
};

struct SimOptions {
  /// Plant integration step [s]. (0, 0.001].
  double plant_step_s = 0.001;
  /// MPC update rate (assumption: 20 Hz, the paper gives none) [Hz]. > 0.
  double control_rate_hz = 20.0;
  /// Decimation of the plant log [s]. >= plant_step_s.
  double log_step_s = 0.01;
  /// Upper bound on simulated time [s]. > 0.
  double max_time_s = 60.0;
  /// Spacing of the sampled true friction [m]. > 0.
  double friction_grid_step_m = 0.25;
  /// Length of road (from the start position) on which truth is sampled [m]. > 0.
  double road_length_m = 400.0;
};

/// `[road]`: the road (its friction envelopes and length) from an OpenDRIVE file
/// (sim/scenario/opendrive.h). Unused when `opendrive` is "".
struct RoadOptions {
  /// The .xodr file as written (relative to the file that names it); "" = none.
  std::string opendrive;
  /// `<road id>` of the first road driven.
  std::string road_id;
  /// `<lane id>` driven (OpenDRIVE's numbering: negative to the right of the reference line).
  int lane_id = -1;
  /// How many roads to follow after the first through <link><successor> records.
  int follow_successors = 0;
  /// A material's `friction` ± friction_half_width (false), or its `surface` through the
  /// class table (true).
  bool by_surface = false;
  double friction_half_width = 0.1;
  /// The class table as written ("" = the shipped one, ReadOptions::surface_classes).
  std::string surface_classes;
  /// Sigmoid scale of each change between material records [m].
  double transition_width_m = 1.0;
};

struct MonteCarloOptions {
  /// Runs per scenario (§IX: 1,000). >= 1.
  int runs = 1000;
  /// Base seed; run k uses MixSeed(seed, k).
  std::uint64_t seed = 1;
};

/// A measured friction profile (`[truth] profile_csv`, one file of `profiles_dir`) on the
/// scenario's truth grid.
struct MeasuredRoad {
  /// The file as read (for messages and reports).
  std::string file;
  gp::FrictionProfile profile;
};

/// `[[friction.alternatives]]`: a class the road may be instead of the stated one (a row of
/// the road-surface classifier's confusion matrix, paper §XI-f). An alternative is one
/// envelope for the whole road (no transitions of its own): the classifier's label as a
/// whole may be wrong. The stated class keeps probability 1 − Σ probability.
struct FrictionAlternative {
  /// μ_envL of the class [-]. 0 < lower <= upper.
  double lower = 0.1;
  /// μ_envU of the class [-].
  double upper = 0.3;
  /// P(true class = this one | the stated label) [-]. In [0, 1]; the sum over the
  /// alternatives <= 1.
  double probability = 0.0;
};

struct Scenario {
  std::string name;
  std::string description;
  Mode mode = Mode::kAeb;
  /// V_0 [m/s].
  double initial_speed_mps = 60.0 / 3.6;
  double initial_position_m = 0.0;
  gp::FrictionModelOptions friction;
  /// `[[friction.reports]]`: fleet/cloud observations of the road ahead;
  /// they condition the planning posterior whenever present.
  std::vector<FrictionReport> reports;
  /// `friction.observations_csv`: a CSV file of observations (path as written, relative to
  /// the file that names it; "" = none). Its rows are appended to friction.observations
  /// (columns at_m, mu, noise_std) or, when it has an age_s column, to reports (mu given).
  std::string observations_csv;
  /// How many entries at the end of friction.observations / reports came from that file
  /// (the effective parameters name the file instead of listing them).
  std::size_t observations_from_csv = 0;
  std::size_t reports_from_csv = 0;
  /// `[[friction.alternatives]]`: the classes the road may be instead (docs/misclassification.md).
  std::vector<FrictionAlternative> alternatives;
  /// The stated class's probability, 1 − Σ alternatives' probabilities.
  double StatedProbability() const {
    double p = 1.0;
    for (const FrictionAlternative& a : alternatives) p -= a.probability;
    return p;
  }
  /// Whether some alternative has a nonzero probability (the Monte Carlo draws a true class
  /// per run, and a mixture planner has more than one class).
  bool HasLiveAlternatives() const {
    for (const FrictionAlternative& a : alternatives) {
      if (a.probability > 0.0) return true;
    }
    return false;
  }
  /// `[estimation]`: the vehicle's own friction observations; off by default.
  EstimationOptions estimation;
  /// `[truth]`: lower/upper of the envelope the Monte Carlo truth is sampled from (the
  /// prior's transitions kept); by default the prior's own (the paper). Differing: a prior
  /// that is wrong on purpose. Only lower and upper are used.
  gp::FrictionEnvelope truth_envelope;
  /// truth_envelope's lower/upper differ from the prior's.
  bool TruthDiffersFromPrior() const {
    return truth_envelope.lower != friction.envelope.lower || truth_envelope.upper != friction.envelope.upper;
  }
  /// `truth.profile_csv` / `truth.profiles_dir` as written ("" = none): measured roads.
  std::string truth_profile_csv;
  std::string truth_profiles_dir;
  /// The measured roads on the truth grid (TruthGridOf), in the order the runs drive them:
  /// run k drives road k mod n. Null: every run samples its truth from the envelope.
  std::shared_ptr<const std::vector<MeasuredRoad>> measured_truth;
  bool MeasuredTruth() const { return measured_truth && !measured_truth->empty(); }
  ControllerKind controller_kind = ControllerKind::kMpc;
  /// A name of controller::kSolverBackends (controller/solver_factory.h).
  std::string solver = "fast";
  controller::SupervisorOptions controller;
  AebOptions aeb;
  AccOptions acc;
  RssOptions rss;
  SimOptions sim;
  RoadOptions road;
  /// The roads driven from the OpenDRIVE file, in order (empty without one).
  std::vector<std::string> opendrive_roads;
  MonteCarloOptions monte_carlo;
  /// `scenario.vehicle`: the vehicle file it names ("" = none: the built-in defaults of
  /// VehicleParams, which assets/vehicles/suv.toml repeats).
  std::string vehicle_name;
  /// The evaluation plant's vehicle: the vehicle file, then the [vehicle] keys over it.
  VehicleParams vehicle;
  /// Where it came from, and its text (for reports and the content hash). For a file that
  /// uses other files (extends, a vehicle file) the text is the resolved scenario: every
  /// key of the chain in one self-contained TOML file, headed by comments that name each
  /// file used and its content hash (so a change in any of them changes the hash).
  std::string source_path;
  std::string source_text;
  /// The scenario's identity hash (ScenarioHash): of source_text for a file that uses no other
  /// file; for a composed one, of the resolved TOML and the content hashes of the files read,
  /// in order, not of their names or places (the same for every checkout, install and
  /// spelling of the path). Empty when not read from a file: ScenarioHash hashes source_text.
  std::string source_hash;
  /// Content hashes (ContentHash) of the data files a key names, by dotted key
  /// ("friction.observations_csv"); a folder of profiles: of its files' names and hashes.
  /// The effective parameters list each as "<key>_content_hash", so two scenarios that name
  /// files of one name but different contents are different batches.
  std::map<std::string, std::string> data_hashes;
  /// The files read, the scenario file first, then its bases (extends), then vehicle files.
  std::vector<std::string> source_files;
  /// Human label of the sweep combination ("" when not from a sweep).
  std::string label;
  /// Dotted keys and values this combination overrides (for tables).
  std::vector<std::pair<std::string, std::string>> overrides;
};

/// One axis of a sweep: a dotted key and its values (TOML source kept for errors).
struct SweepAxis {
  std::string key;
  std::vector<std::string> labels;
};

/// A parsed file: the base scenario and, if it declares [[sweep]], its expansion.
struct ScenarioSet {
  Scenario base;
  std::vector<SweepAxis> axes;
  /// Full factorial of the axes, first axis slowest; just {base} without sweeps.
  std::vector<Scenario> combinations;
};

/// Where named vehicles (`vehicle = "suv"`) are looked up, after the folders `vehicles/`
/// and `../vehicles/` next to the scenario file.
struct ReadOptions {
  std::vector<std::filesystem::path> vehicle_dirs;
  /// The surface class table `road.mapping = "surface"` uses when `road.surface_classes` is
  /// not given (the shipped assets/roads/surface_classes.toml); empty: none.
  std::filesystem::path surface_classes;
};

/// Reads and validates a scenario file. Throws ScenarioError.
ScenarioSet LoadScenarioFile(const std::filesystem::path& path, const ReadOptions& options = {});
/// The same from text; `source_name` is used in messages and `extends` and vehicle paths
/// are relative to its folder.
ScenarioSet ParseScenario(const std::string& text, const std::string& source_name,
                          const ReadOptions& options = {});

/// FNV-1a 64-bit of the text, as 16 hex digits (the scenario's content hash).
std::string ContentHash(const std::string& text);
/// scenario.source_hash, or ContentHash(source_text) when it is empty: the scenario_hash of
/// results, checkpoints and shards.
std::string ScenarioHash(const Scenario& scenario);

/// All effective parameters as dotted key → JSON value text, in file units, for reports:
/// every field of every table (sim/scenario/scenario_schema.h) read from the struct itself, so a
/// scenario changed in code reports what it runs.
std::vector<std::pair<std::string, std::string>> EffectiveParameters(const Scenario& s);

/// "camera 60 % · occluded" → "camera-60-occluded": a folder name for a label.
std::string Slug(const std::string& label);

}  // namespace fasp::sim
