// The ACC lead-model study: every ACC road × its sweep rows × lead model as a Monte Carlo
// batch (see acc_study.h).
#include "sim/studies/acc_study.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "dist/mpi_context.h"
#include "results/atomic_file.h"
#include "sim/scenario/scenario.h"

namespace fasp::sim {
namespace {

constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

std::string StudyNum(double v, const char* fmt) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

nlohmann::ordered_json NumberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

// Mean of the finite values of one metric over the completed runs (NaN when none).
template <typename Get>
double FiniteMean(const std::vector<RunRow>& rows, Get get) {
  double sum = 0.0;
  long n = 0;
  for (const RunRow& r : rows) {
    if (r.status != results::RunStatus::kOk) continue;
    const double v = get(r.metrics);
    if (!std::isfinite(v)) continue;
    sum += v;
    ++n;
  }
  return n > 0 ? sum / n : kMissing;
}

}  // namespace

std::string LeadFrictionName(controller::LeadFriction model) {
  switch (model) {
    case controller::LeadFriction::kUpper:
      return "upper";
    case controller::LeadFriction::kMean:
      return "mean";
    case controller::LeadFriction::kSharedRoad:
      return "shared_road";
  }
  return "upper";
}

std::vector<std::filesystem::path> AccFiles(const std::vector<std::filesystem::path>& files) {
  std::vector<std::filesystem::path> out;
  for (const auto& f : files) {
    if (LoadScenarioFile(f).base.mode == Mode::kAcc) out.push_back(f);
  }
  return out;
}

AccStudyRow AccStudyRowFrom(const std::string& road, const Scenario& s, const McResult& batch) {
  const results::McSummary& sm = batch.summary;
  AccStudyRow r;
  r.road = road;
  r.name = s.name;
  r.label = s.label;
  r.lead_friction = LeadFrictionName(s.controller.lead_friction);
  r.risk = s.controller.risk;
  r.runs = sm.runs;
  r.hits = sm.hits;
  r.hit_rate = r.runs > 0 ? static_cast<double>(r.hits) / r.runs : 0.0;
  r.ci95_low = sm.hit_rate_ci95.lo;
  r.ci95_high = sm.hit_rate_ci95.hi;
  r.upper_tolerance = r.runs > 0 ? r.risk + 3.0 * std::sqrt(r.risk * (1.0 - r.risk) / r.runs) : 1.0;
  r.holds = r.hit_rate <= r.upper_tolerance;
  r.at_least_0_3_alpha = r.hit_rate >= 0.3 * r.risk;
  r.friction_events = sm.friction_events;
  r.hits_friction = sm.hits_friction;
  r.hits_controller = sm.hits_controller;
  r.pre_braking_gap_m =
      FiniteMean(batch.rows, [](const results::RunMetrics& m) { return m.pre_braking_gap_m; });
  r.cruise_time_gap_s =
      FiniteMean(batch.rows, [](const results::RunMetrics& m) { return m.cruise_time_gap_s; });
  return r;
}

std::vector<AccStudyRow> RunAccStudy(const std::vector<std::filesystem::path>& files,
                                     const AccStudyOptions& options, const std::filesystem::path& out_dir,
                                     bool* interrupted) {
  if (interrupted != nullptr) *interrupted = false;
  const bool writes = !out_dir.empty() && dist::IsRoot();
  std::vector<AccStudyRow> rows;
  for (const std::filesystem::path& file : AccFiles(files)) {
    const ScenarioSet set = LoadScenarioFile(file);
    const std::string road = file.stem().string();
    const std::vector<Scenario> combos =
        set.axes.empty() ? std::vector<Scenario>{set.base} : set.combinations;
    for (controller::LeadFriction model : options.lead_models) {
      for (Scenario c : combos) {
        c.controller.lead_friction = model;
        if (!options.solver.empty()) c.solver = options.solver;
        const std::string name = LeadFrictionName(model);
        McOptions mc = options.mc;
        mc.progress_label = road + " · " + name + " · " + c.label;
        const std::filesystem::path dir =
            writes ? out_dir / road / name / Slug(c.label.empty() ? "batch" : c.label)
                   : std::filesystem::path();
        if (writes) std::filesystem::create_directories(dir);
        const McResult r = RunMonteCarlo(c, mc, dir);
        if (r.interrupted) {
          if (interrupted != nullptr) *interrupted = true;
          return rows;
        }
        rows.push_back(AccStudyRowFrom(road, c, r));
      }
    }
  }
  if (writes) {
    results::WriteFileAtomic(out_dir / "acc_study.csv", AccStudyCsv(rows));
    results::WriteFileAtomic(out_dir / "acc_study.json", AccStudyJson(rows).dump(2) + "\n");
  }
  return rows;
}

std::string AccStudyCsv(const std::vector<AccStudyRow>& rows) {
  std::string out =
      "road,label,lead_friction,risk,runs,hits,hit_rate,ci95_low,ci95_high,upper_tolerance,holds,"
      "at_least_0_3_alpha,friction_events,hits_friction,hits_controller,pre_braking_gap_m,cruise_time_gap_"
      "s\n";
  for (const AccStudyRow& r : rows) {
    out += r.road + ',' + r.label + ',' + r.lead_friction + ',' + StudyNum(r.risk, "%.4f") + ',' +
           std::to_string(r.runs) + ',' + std::to_string(r.hits) + ',' + StudyNum(r.hit_rate, "%.6f") + ',' +
           StudyNum(r.ci95_low, "%.6f") + ',' + StudyNum(r.ci95_high, "%.6f") + ',' +
           StudyNum(r.upper_tolerance, "%.6f") + ',' + (r.holds ? "1" : "0") + ',' +
           (r.at_least_0_3_alpha ? "1" : "0") + ',' + std::to_string(r.friction_events) + ',' +
           std::to_string(r.hits_friction) + ',' + std::to_string(r.hits_controller) + ',' +
           StudyNum(r.pre_braking_gap_m, "%.4f") + ',' + StudyNum(r.cruise_time_gap_s, "%.4f") + '\n';
  }
  return out;
}

nlohmann::ordered_json AccStudyJson(const std::vector<AccStudyRow>& rows) {
  nlohmann::ordered_json j;
  j["rows"] = nlohmann::ordered_json::array();
  for (const AccStudyRow& r : rows) {
    nlohmann::ordered_json o;
    o["road"] = r.road;
    o["name"] = r.name;
    o["label"] = r.label;
    o["lead_friction"] = r.lead_friction;
    o["risk"] = r.risk;
    o["runs"] = r.runs;
    o["hits"] = r.hits;
    o["hit_rate"] = r.hit_rate;
    o["hit_rate_ci95"] = {r.ci95_low, r.ci95_high};
    o["upper_tolerance"] = r.upper_tolerance;
    o["holds"] = r.holds;
    o["at_least_0_3_alpha"] = r.at_least_0_3_alpha;
    o["friction_events"] = r.friction_events;
    o["hits_friction"] = r.hits_friction;
    o["hits_controller"] = r.hits_controller;
    o["pre_braking_gap_m"] = NumberOrNull(r.pre_braking_gap_m);
    o["cruise_time_gap_s"] = NumberOrNull(r.cruise_time_gap_s);
    j["rows"].push_back(o);
  }
  return j;
}

std::vector<AccStudyRow> AccStudyRowsFromJson(const nlohmann::json& j) {
  std::vector<AccStudyRow> rows;
  try {
    for (const auto& o : j.at("rows")) {
      AccStudyRow r;
      r.road = o.at("road").get<std::string>();
      r.name = o.at("name").get<std::string>();
      r.label = o.at("label").get<std::string>();
      r.lead_friction = o.at("lead_friction").get<std::string>();
      r.risk = o.at("risk").get<double>();
      r.runs = o.at("runs").get<long>();
      r.hits = o.at("hits").get<long>();
      r.hit_rate = o.at("hit_rate").get<double>();
      r.ci95_low = o.at("hit_rate_ci95").at(0).get<double>();
      r.ci95_high = o.at("hit_rate_ci95").at(1).get<double>();
      r.upper_tolerance = o.at("upper_tolerance").get<double>();
      r.holds = o.at("holds").get<bool>();
      r.at_least_0_3_alpha = o.at("at_least_0_3_alpha").get<bool>();
      r.friction_events = o.at("friction_events").get<long>();
      r.hits_friction = o.at("hits_friction").get<long>();
      r.hits_controller = o.at("hits_controller").get<long>();
      r.pre_braking_gap_m =
          o.at("pre_braking_gap_m").is_number() ? o.at("pre_braking_gap_m").get<double>() : kMissing;
      r.cruise_time_gap_s =
          o.at("cruise_time_gap_s").is_number() ? o.at("cruise_time_gap_s").get<double>() : kMissing;
      rows.push_back(std::move(r));
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("acc_study.json: ") + e.what());
  }
  return rows;
}

}  // namespace fasp::sim
