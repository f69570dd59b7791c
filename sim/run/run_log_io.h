// Writing one run's log: log.csv (decimated plant samples), control.csv (one row per
// control update) and the run's summary JSON.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/run/run_log.h"

namespace fasp::sim {

std::string PlantLogCsv(const RunLog& log);
std::string ControlLogCsv(const RunLog& log);
nlohmann::ordered_json RunSummaryJson(const RunLog& log);
/// Writes log.csv, control.csv and summary.json into dir (atomically, each).
void WriteRunLog(const RunLog& log, const std::filesystem::path& dir);

}  // namespace fasp::sim
