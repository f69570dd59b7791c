// How long a batch took and how it was run (timing.json): kept apart from the results
// (summary.json), which do not depend on the machine, the job count or the rank count.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace fasp::results {

struct McTiming {
  double wall_time_s = 0.0;
  /// Runs computed in this invocation (resumed ones excluded) per wall second.
  double runs_per_s = 0.0;
  std::int64_t runs_resumed = 0;
  /// Runs taken from an earlier identical batch of the same process (sim::RunCache) instead
  /// of being run; written only when > 0.
  std::int64_t runs_reused = 0;
  /// MPC solves of this invocation and their solve times; nullopt (null) without solves.
  std::int64_t solves = 0;
  std::optional<double> solve_time_ms_median, solve_time_ms_p95, solve_time_ms_max;
  /// Worker threads per process and the machine's cores (of rank 0).
  std::int64_t jobs = 0;
  std::int64_t cores = 0;
  /// MPI ranks (1 without MPI); written only when > 1.
  std::int64_t ranks = 1;

  bool operator==(const McTiming&) const = default;
  /// "wall time 12.3 s, 81.2 runs/s, 2 jobs" (and ranks when > 1).
  std::string BriefReport() const;
};

nlohmann::ordered_json ToJson(const McTiming& timing);
/// Throws FileError naming the file and key.
McTiming McTimingFromJson(const nlohmann::ordered_json& j, const std::filesystem::path& file,
                          const std::string& prefix = "");
McTiming ReadMcTiming(const std::filesystem::path& file);

}  // namespace fasp::results
