// The summary of one Monte Carlo batch (summary.json), typed like Ceres' Solver::Summary:
// counts, the hit rate with its Wilson interval, the means of the run metrics, the solver
// fallbacks by reason, the failed runs and the effective parameters. Results only: the
// timings are McTiming (timing.json), so summary.json is byte-identical for the same seed
// whatever the job count, rank count or sharding.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "results/batch_kinds.h"
#include "results/run_record.h"
#include "results/statistics.h"

namespace fasp::results {

// Mode and ControllerKind: results/batch_kinds.h.

struct FailedRun {
  int run_index = 0;
  std::uint64_t seed = 0;
  std::string error;
  bool operator==(const FailedRun&) const = default;
};

/// What the batch was (the scenario's identity and the parameters it ran with).
struct BatchInfo {
  std::string name, label, scenario_hash;
  Mode mode = Mode::kAeb;
  ControllerKind controller = ControllerKind::kMpc;
  std::string solver;
  std::uint64_t seed = 0;
  double risk = 0.0;
  std::string braking_model;
  /// Dotted key → value text (a JSON literal, or plain text kept as a string), in order.
  std::vector<std::pair<std::string, std::string>> parameters;
  bool operator==(const BatchInfo&) const = default;
};

/// BatchInfo as JSON (a shard records it so `fasp merge` needs no scenario file).
nlohmann::ordered_json ToJson(const BatchInfo& batch);
BatchInfo BatchInfoFromJson(const nlohmann::ordered_json& j, const std::filesystem::path& file,
                            const std::string& prefix = "");

struct McSummary {
  std::string name, label, scenario_hash;
  Mode mode = Mode::kAeb;
  ControllerKind controller = ControllerKind::kMpc;
  std::string solver;
  std::uint64_t seed = 0;
  /// Completed runs (failed runs excluded), the denominator of hit_rate.
  std::int64_t runs = 0;
  std::int64_t hits = 0;
  double hit_rate = 0.0;
  Interval hit_rate_ci95{0.0, 1.0};
  double risk = 0.0;  // α_T
  std::string braking_model;
  // Hit attribution: friction events are runs whose true friction work over the
  // braking segment fell below the planner's quantile (expected <= risk).
  std::int64_t friction_events = 0;
  double friction_event_rate = 0.0;
  std::int64_t hits_friction = 0, hits_controller = 0;
  // Means over the completed runs; nullopt (null in the file) when the metric does not
  // apply to the mode or has no samples.
  std::optional<double> pre_braking_speed_kph_mean, impact_speed_kph_mean, friction_bound,
      pre_braking_gap_m_mean, relative_impact_speed_kph_mean, rms_jerk_mps3_mean, p95_jerk_mps3_mean;
  std::int64_t solver_failures = 0, fallback_steps = 0;
  FallbackReasons fallback_reasons;
  std::int64_t runs_failed = 0;
  /// The first 100 failed runs.
  std::vector<FailedRun> failed_runs;
  /// Every effective scenario parameter, dotted key → value, in the scenario's order.
  nlohmann::ordered_json parameters = nlohmann::ordered_json::object();

  bool operator==(const McSummary&) const = default;
  /// One line: "name: 20 runs, 3 hits, hit rate 15.00 % (95 % CI 5.24–36.04 %) at risk 10.00 %".
  std::string BriefReport() const;
};

/// The summary of a batch's records (in run order).
McSummary Summarize(const BatchInfo& batch, const std::vector<RunRecord>& records);

/// summary.json's object (fixed key order).
nlohmann::ordered_json ToJson(const McSummary& summary);
/// Reads summary.json's object; throws FileError "<file>: key '<prefix>k': ..." naming the
/// field. Fields written by newer versions only (label, braking_model, attribution counts,
/// fallback_reasons, failed runs) default when absent.
McSummary McSummaryFromJson(const nlohmann::ordered_json& j, const std::filesystem::path& file,
                            const std::string& prefix = "");
McSummary ReadMcSummary(const std::filesystem::path& file);

}  // namespace fasp::results
