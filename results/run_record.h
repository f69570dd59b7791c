// What one closed-loop run produces for the batch (RunMetrics), one row of runs.csv
// (RunRecord), the enums of a run log's control records, and their text forms: runs.csv
// (rounded, for people and the report) and the checkpoint line (full precision, so a
// resumed batch, a merged set of shards or an MPI gather is byte-identical).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace fasp::results {

/// Why the supervisor fell back to full braking, per control update.
/// The counts sum to RunMetrics::fallback_steps.
struct FallbackReasons {
  int proven_infeasible = 0;  // the supervisor proved the problem infeasible (no solve)
  int solver_infeasible = 0;  // the solver reported infeasible
  int iteration_limit = 0;    // iteration or time budget exhausted
  int non_finite = 0;         // NaN/Inf in the data, the iterates or the plan
  int other = 0;              // any other solver failure
  bool operator==(const FallbackReasons&) const = default;
};

struct RunMetrics {
  bool hit = false;
  double pre_braking_speed_mps = 0.0;  // AEB: speed at braking start; ACC: NaN
  double impact_speed_mps = 0.0;       // AEB: speed at the stop point; ACC: relative speed at first violation
  double pre_braking_gap_m = 0.0;      // ACC: gap when the lead starts braking
  /// ACC: the time gap at the end of the cruise, gap / ego speed when the lead starts braking
  /// [s]; NaN in AEB, when the lead never brakes or the ego is not faster than V_f. In the checkpoint and
  /// record lines, not a runs.csv column.
  double cruise_time_gap_s = 0.0;
  double friction_bound = 0.0;  // m_lower used at braking start
  double true_mu_min = 0.0, true_mu_mean = 0.0;
  double rms_jerk_mps3 = 0.0, p95_abs_jerk_mps3 = 0.0;
  int solver_failures = 0;
  int fallback_steps = 0;
  FallbackReasons fallback_reasons;
  double solve_time_s_total = 0.0;
  // Hit attribution. The braking segment is where the stop had to happen:
  // AEB [braking_start_m, stop_at_m]; ACC from the ego's position when the lead starts
  // braking to where the lead actually reaches V_f minus Δd_min. The quantile is the
  // planner's W_q = m_W − z_{1−α} σ_W (25) of the friction work over that segment as
  // predicted at its start (camera from the ego there; ACC: to the lead's predicted stop
  // point (28)-(29)). friction_event: the true work fell below the quantile — an outcome
  // in the α tail the user accepted (P <= α by construction). A hit with a friction
  // event is a "friction" hit, without one a "controller" hit.
  double braking_work_true_J_per_kg = 0.0;
  double braking_work_quantile_J_per_kg = 0.0;
  bool friction_event = false;
  /// Energy margin of the outcome [J/kg], the score the rare-event levels descend on. A hit:
  /// minus the kinetic energy per mass it still had to lose, −½(V² − V_f²) at the AEB stop
  /// point, −(½V_rel² + g μ (Δd_min − gap)) when the ACC gap closed (μ the truth under the
  /// ego). Not a hit: the friction reserve over the braking segment, W_true − ½(V_start² −
  /// V_f²) (V_start the speed at its start; an AEB run that reached V_f before the segment:
  /// its final speed), negative for a near miss in which the car still stopped in time (so
  /// the sign alone is not the outcome: `hit` is); +inf when an ACC lead never braked.
  double margin_J_per_kg = 0.0;
};

/// "friction", "controller", or "" when the run did not hit.
inline const char* HitCause(const RunMetrics& m) {
  return !m.hit ? "" : (m.friction_event ? "friction" : "controller");
}

/// The metrics of a run that threw: unknown (NaN), not zero.
RunMetrics FailedRunMetrics();

enum class RunStatus {
  kOk,
  /// The run threw (a broken precondition or a numerical fault that escaped the
  /// solver's status path); its metrics are unknown and it is left out of the statistics.
  kFailed,
};
/// "ok", "failed".
const char* ToString(RunStatus status);
/// Inverse of ToString; nullopt for any other text.
std::optional<RunStatus> ParseRunStatus(std::string_view text);

/// One row of runs.csv.
struct RunRecord {
  int run_index = 0;
  std::uint64_t seed = 0;
  RunMetrics metrics;
  RunStatus status = RunStatus::kOk;
  /// kFailed: what the exception said.
  std::string error;
};

/// Bitwise equality (NaN equals NaN): what "the same result" means for determinism and
/// round-trip checks.
bool SameRecord(const RunRecord& a, const RunRecord& b);

/// The supervisor's mode of one control update in a run log.
enum class ControlMode { kTail, kInHorizonStop, kFullBraking, kRss };
/// "tail", "in_horizon_stop", "full_braking", "rss".
const char* ToString(ControlMode mode);

/// What the solver reported at one control update; kNone when no solve was attempted.
enum class SolverStatus { kNone, kSolved, kInfeasible, kIterationLimit, kNonFinite, kFailure };
/// "none", "solved", "infeasible", "iteration_limit", "non_finite", "failure".
const char* ToString(SolverStatus status);

/// runs.csv header line (no newline).
const char* RunsCsvHeader();
/// The runs.csv line of one record (no newline): speeds in km/h, 6 decimals.
std::string RunsCsvLine(const RunRecord& record);
/// runs.csv text: header + one line per record.
std::string RunsCsv(const std::vector<RunRecord>& records);
/// Parses runs.csv text (as RunsCsv writes it; the header must match). Values are those of
/// the file (rounded); solve_time_s_total and fallback_reasons are not in runs.csv (0) and
/// a failed run's error text is not either (""). Throws FileError "<file>:<line>: ...".
std::vector<RunRecord> ParseRunsCsv(const std::string& text, const std::filesystem::path& file);
/// ParseRunsCsv of a file.
std::vector<RunRecord> ReadRunsCsv(const std::filesystem::path& file);

/// One record's metrics at full precision (%.17g, so they read back bit for bit), the
/// line format of runs.partial.csv ("checkpoint v4"); status and error are not in it (only
/// completed runs are checkpointed).
std::string CheckpointLine(const RunRecord& record);
/// Inverse of CheckpointLine (status kOk); nullopt when the line is malformed.
std::optional<RunRecord> ParseCheckpointLine(const std::string& line);

/// Every field of a record, completed or failed, in one line (shards, the MPI gather):
/// CheckpointLine, then the status and the error text percent-encoded (no ',' or newline).
std::string RecordLine(const RunRecord& record);
/// Inverse of RecordLine; nullopt when the line is malformed.
std::optional<RunRecord> ParseRecordLine(const std::string& line);

/// What a rank sends rank 0 under MPI: "solves N\n", then one RecordLine per record.
std::string EncodeRecordMessage(long long solves, const std::vector<RunRecord>& records);
/// Inverse of EncodeRecordMessage (appends to *records); false when malformed.
bool DecodeRecordMessage(const std::string& text, long long* solves, std::vector<RunRecord>* records);

}  // namespace fasp::results
