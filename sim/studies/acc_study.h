// The ACC lead-model study (docs/acc_shared_road.md): every ACC road of a set of files at
// every risk it sweeps, once per lead model (acc.lead_friction, e.g. "upper" against
// "shared_road"), with the hit rate against the risk and the following distance the model
// costs: the mean gap and the mean time gap when the lead starts braking.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "controller/supervisor.h"
#include "sim/batch/monte_carlo.h"

namespace fasp::sim {

struct AccStudyOptions {
  McOptions mc;
  /// The lead models, each a batch per road and risk.
  std::vector<controller::LeadFriction> lead_models{controller::LeadFriction::kUpper,
                                                    controller::LeadFriction::kSharedRoad};
  /// Overrides controller.solver of every file when non-empty.
  std::string solver;
};

struct AccStudyRow {
  std::string road;           // file stem
  std::string name;           // scenario.name
  std::string label;          // sweep label (the risk)
  std::string lead_friction;  // "upper", "mean", "shared_road"
  double risk = 0.0;
  long runs = 0, hits = 0;
  double hit_rate = 0.0, ci95_low = 0.0, ci95_high = 0.0;
  /// α + 3 sqrt(α(1−α)/N): the largest hit rate consistent with the promise.
  double upper_tolerance = 0.0;
  bool holds = false;
  /// hit_rate >= 0.3 α (the bar for "not needlessly conservative").
  bool at_least_0_3_alpha = false;
  long friction_events = 0, hits_friction = 0, hits_controller = 0;
  /// Means over the runs in which the lead braked: the gap [m] and the time gap gap / ego
  /// speed [s] at that moment (RunMetrics::pre_braking_gap_m, cruise_time_gap_s).
  double pre_braking_gap_m = 0.0;
  double cruise_time_gap_s = 0.0;
};

/// The lead model's file value ("upper", "mean", "shared_road").
std::string LeadFrictionName(controller::LeadFriction model);

/// The ACC files among `files` (scenario.mode = "acc"), in their order.
std::vector<std::filesystem::path> AccFiles(const std::vector<std::filesystem::path>& files);

/// Runs every ACC file × its sweep rows × options.lead_models. With a non-empty out_dir each
/// batch goes to out_dir/<stem>/<model>/<row slug>/ (runs.csv, summary.json) and the rows to
/// out_dir/acc_study.csv and acc_study.json. Interrupted: the rows so far.
std::vector<AccStudyRow> RunAccStudy(const std::vector<std::filesystem::path>& files,
                                     const AccStudyOptions& options, const std::filesystem::path& out_dir,
                                     bool* interrupted = nullptr);

/// The row of one batch.
AccStudyRow AccStudyRowFrom(const std::string& road, const Scenario& scenario, const McResult& batch);

std::string AccStudyCsv(const std::vector<AccStudyRow>& rows);
nlohmann::ordered_json AccStudyJson(const std::vector<AccStudyRow>& rows);
/// Inverse of AccStudyJson; throws std::runtime_error naming the bad field.
std::vector<AccStudyRow> AccStudyRowsFromJson(const nlohmann::json& j);

}  // namespace fasp::sim
