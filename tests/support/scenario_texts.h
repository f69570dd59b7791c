// The small AEB scenario many tests run: 60 km/h on friction uniform in [0.6, 1.0] along
// the road (one value per run), short enough for end-to-end tests of batches, sweeps,
// shards, MPI ranks and bad input. The layout is fixed: tests name its lines and columns.
#pragma once

#include <string>

namespace fasp::testing {

/// The scenario named `name` at risk `risk` (its text, e.g. "0.1"), then `extra` (more
/// tables, a [[sweep]]) after the risk's line:
///   line 1 [scenario], 2 name, 3 mode, 4 initial_speed_kph, 6 [friction], 7 lower,
///   8 upper, 9 spatially_uniform, 11 [controller], 12 risk.
inline std::string TinyAebText(const std::string& name, const std::string& risk,
                               const std::string& extra = "") {
  return "[scenario]\nname = \"" + name +
         "\"\nmode = \"aeb\"\ninitial_speed_kph = 60\n\n"
         "[friction]\nlower = 0.6\nupper = 1.0\nspatially_uniform = true\n\n"
         "[controller]\nrisk = " +
         risk + "\n" + extra;
}

/// A sweep over two risks (10 % and 50 %), to append to TinyAebText.
inline const std::string kTwoRiskSweep = R"(
[[sweep]]
key = "controller.risk"
values = [0.1, 0.5]
labels = ["risk 10 %", "risk 50 %"]
)";

/// A small AEB sweep (two risks) for end-to-end tests of how batches are split and put back
/// together (shards, MPI ranks).
inline const std::string kTinyRiskSweep = TinyAebText("tiny risk sweep", "0.2", kTwoRiskSweep);

/// kTinyRiskSweep without its sweep: one batch.
inline std::string TinyRiskBatch() {
  return TinyAebText("tiny risk sweep", "0.2", "\n");
}

/// The results files (timing apart) that `fasp mc` writes for kTinyRiskSweep.
inline const char* const kTinyRiskSweepFiles[] = {
    "table.json",           "table.csv",        "scenario.toml",       "risk-10/runs.csv",
    "risk-10/summary.json", "risk-50/runs.csv", "risk-50/summary.json"};

}  // namespace fasp::testing
