// The calibration suite: every combination of every road file as a Monte Carlo
// batch, compared with its prescribed risk. See calibration.h.
#include "sim/studies/calibration.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>

#include "dist/mpi_context.h"
#include "results/atomic_file.h"
#include "results/error.h"
#include "results/json_file.h"
#include "results/statistics.h"
#include "sim/scenario/scenario.h"

namespace fasp::sim {
namespace {

std::string Num(double v, const char* fmt) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

void ApplyOverrides(const CalibrationOptions& o, Scenario* s) {
  if (o.braking_model) s->controller.braking_model = *o.braking_model;
  if (!o.solver.empty()) s->solver = o.solver;
}

}  // namespace

std::vector<std::filesystem::path> SuiteFiles(const std::filesystem::path& suite_dir, bool with_regression) {
  std::error_code ec;
  if (!std::filesystem::is_directory(suite_dir, ec)) {
    throw ScenarioError(suite_dir.string() + ": calibration suite folder does not exist");
  }
  auto tomls = [](const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> found;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.is_regular_file() && e.path().extension() == ".toml") found.push_back(e.path());
    }
    std::sort(found.begin(), found.end());
    return found;
  };
  std::vector<std::filesystem::path> files = tomls(suite_dir);
  if (files.empty()) throw ScenarioError(suite_dir.string() + ": no *.toml road files in the suite");
  const std::filesystem::path regression = suite_dir / "regression";
  if (with_regression && std::filesystem::is_directory(regression, ec)) {
    for (auto& f : tomls(regression)) files.push_back(std::move(f));
  }
  return files;
}

CalibrationRow CalibrationRowFrom(const std::string& road, const Scenario& s, const results::McSummary& sm) {
  CalibrationRow r;
  r.road = road;
  r.name = s.name;
  r.label = s.label;
  r.mode = results::ToString(s.mode);
  r.spatially_uniform = s.friction.spatially_uniform;
  r.braking_model = std::string(controller::ToString(s.controller.braking_model));
  r.risk = s.controller.risk;
  r.runs = sm.runs;
  r.hits = sm.hits;
  r.hit_rate = r.runs > 0 ? static_cast<double>(r.hits) / r.runs : 0.0;
  const results::Interval ci =
      r.runs > 0 ? results::WilsonInterval(r.hits, r.runs) : results::Interval{0.0, 1.0};
  r.ci95_low = ci.lo;
  r.ci95_high = ci.hi;
  r.friction_events = sm.friction_events;
  r.hits_friction = sm.hits_friction;
  r.hits_controller = sm.hits_controller;
  r.pre_braking =
      (s.mode == Mode::kAeb ? sm.pre_braking_speed_kph_mean : sm.pre_braking_gap_m_mean).value_or(NAN);
  r.solver_failures = sm.solver_failures;
  r.fallback_steps = sm.fallback_steps;
  const double sigma = r.runs > 0 ? std::sqrt(r.risk * (1.0 - r.risk) / r.runs) : 0.0;
  r.upper_tolerance = r.risk + 3.0 * sigma;
  r.holds = r.hit_rate <= r.upper_tolerance;
  r.too_conservative = r.spatially_uniform && r.hit_rate < 0.3 * r.risk - 3.0 * sigma;
  return r;
}

CalibrationResult RunCalibration(const std::vector<std::filesystem::path>& files,
                                 const CalibrationOptions& options, const std::filesystem::path& out_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  CalibrationResult result;
  const bool writes = dist::IsRoot();  // under MPI every rank runs every batch, rank 0 writes
  if (writes) std::filesystem::create_directories(out_dir);
  // The resume marker: the command's identity and the batch folders finished so far (relative
  // to out_dir). --resume needs it and takes exactly those folders from disk; everything else
  // runs again, so rows left from an older run in the same folder are never mixed in.
  const std::filesystem::path marker = out_dir / "calibration.resume.json";
  std::set<std::string> finished;
  nlohmann::ordered_json record;
  McOptions mc_base = options.mc;
  if (writes) {
    if (options.mc.resume) {
      if (!std::filesystem::exists(marker)) {
        throw std::invalid_argument(marker.string() +
                                    ": missing: there is no interrupted fasp calibrate to resume in " +
                                    out_dir.string() +
                                    " (the file is written when a suite starts and removed when "
                                    "it ends); rerun without --resume");
      }
      try {
        record = results::ReadOrderedJsonFile(marker);
        if (record.at("identity").get<std::string>() != options.resume_identity) {
          throw std::invalid_argument(marker.string() +
                                      ": the interrupted suite was another command or build ('" +
                                      record.at("identity").get<std::string>() + "', this one is '" +
                                      options.resume_identity + "'); rerun without --resume");
        }
        for (const auto& d : record.at("finished"))
          finished.insert((out_dir / d.get<std::string>()).lexically_normal().string());
      } catch (const results::FileError& e) {
        throw std::invalid_argument(std::string(e.what()) + " (under --resume; rerun without it)");
      } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument(marker.string() + ": not a resume record of fasp calibrate (" + e.what() +
                                    "); rerun without --resume");
      }
    } else {
      // A suite started afresh abandons any earlier one in this folder: its checkpoints go, so
      // that a later --resume of this suite cannot continue from them.
      std::error_code ec;
      for (auto it = std::filesystem::recursive_directory_iterator(out_dir, ec);
           !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
        if (it->path().filename() == "runs.partial.csv") std::filesystem::remove(it->path(), ec);
      }
      record = {{"identity", options.resume_identity}, {"finished", nlohmann::ordered_json::array()}};
      results::WriteFileAtomic(marker, record.dump(2) + "\n");
    }
    mc_base.finished_batches = &finished;
    mc_base.on_batch_written = [&](const std::filesystem::path& dir) {
      record["finished"].push_back(dir.lexically_relative(out_dir).generic_string());
      results::WriteFileAtomic(marker, record.dump(2) + "\n");
    };
  }
  nlohmann::ordered_json timing;
  timing["roads"] = nlohmann::ordered_json::array();
  for (const std::filesystem::path& file : files) {
    ScenarioSet set = LoadScenarioFile(file);
    ApplyOverrides(options, &set.base);
    for (Scenario& c : set.combinations) ApplyOverrides(options, &c);
    const std::string road = file.stem().string();
    McOptions mc = mc_base;
    mc.progress_label = road;
    if (writes) std::filesystem::create_directories(out_dir / road);
    const auto r0 = std::chrono::steady_clock::now();
    if (set.axes.empty()) {
      McResult r = RunMonteCarlo(set.base, mc, writes ? out_dir / road : std::filesystem::path());
      if (r.interrupted) {
        result.interrupted = true;
        return result;
      }
      result.rows.push_back(CalibrationRowFrom(road, set.base, r.summary));
    } else {
      results::SweepTable table;
      if (!RunSweep(set, mc, out_dir / road, road, &table)) {
        result.interrupted = true;
        return result;
      }
      for (std::size_t k = 0; k < set.combinations.size(); ++k) {
        result.rows.push_back(CalibrationRowFrom(road, set.combinations[k], table.rows[k].summary));
      }
    }
    timing["roads"].push_back(
        {{"road", road},
         {"wall_time_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count()}});
  }
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  timing["wall_time_s"] = result.wall_time_s;
  timing["jobs"] = options.mc.jobs;
  if (!writes) return result;
  results::WriteFileAtomic(out_dir / "calibration.csv", CalibrationCsv(result.rows));
  results::WriteFileAtomic(out_dir / "calibration.json", CalibrationJson(result.rows).dump(2) + "\n");
  results::WriteFileAtomic(out_dir / "calibration_timing.json", timing.dump(2) + "\n");
  std::error_code ec;
  std::filesystem::remove(marker, ec);
  return result;
}

std::string CalibrationCsv(const std::vector<CalibrationRow>& rows) {
  std::string out =
      "road,label,mode,uniform,braking_model,risk,runs,hits,hit_rate,ci95_low,ci95_high,"
      "upper_tolerance,holds,too_conservative,friction_events,hits_friction,hits_controller,"
      "pre_braking,solver_failures,fallback_steps\n";
  for (const CalibrationRow& r : rows) {
    out += r.road + ',' + r.label + ',' + r.mode + ',' + (r.spatially_uniform ? "1" : "0") + ',' +
           r.braking_model + ',' + Num(r.risk, "%.4f") + ',' + std::to_string(r.runs) + ',' +
           std::to_string(r.hits) + ',' + Num(r.hit_rate, "%.6f") + ',' + Num(r.ci95_low, "%.6f") + ',' +
           Num(r.ci95_high, "%.6f") + ',' + Num(r.upper_tolerance, "%.6f") + ',' + (r.holds ? "1" : "0") +
           ',' + (r.too_conservative ? "1" : "0") + ',' + std::to_string(r.friction_events) + ',' +
           std::to_string(r.hits_friction) + ',' + std::to_string(r.hits_controller) + ',' +
           Num(r.pre_braking, "%.4f") + ',' + std::to_string(r.solver_failures) + ',' +
           std::to_string(r.fallback_steps) + '\n';
  }
  return out;
}

nlohmann::ordered_json CalibrationJson(const std::vector<CalibrationRow>& rows) {
  nlohmann::ordered_json j;
  j["rows"] = nlohmann::ordered_json::array();
  long holds = 0;
  for (const CalibrationRow& r : rows) {
    holds += r.holds ? 1 : 0;
    nlohmann::ordered_json o;
    o["road"] = r.road;
    o["name"] = r.name;
    o["label"] = r.label;
    o["mode"] = r.mode;
    o["spatially_uniform"] = r.spatially_uniform;
    o["braking_model"] = r.braking_model;
    o["risk"] = r.risk;
    o["runs"] = r.runs;
    o["hits"] = r.hits;
    o["hit_rate"] = r.hit_rate;
    o["hit_rate_ci95"] = {r.ci95_low, r.ci95_high};
    o["upper_tolerance"] = r.upper_tolerance;
    o["holds"] = r.holds;
    o["too_conservative"] = r.too_conservative;
    o["friction_events"] = r.friction_events;
    o["hits_friction"] = r.hits_friction;
    o["hits_controller"] = r.hits_controller;
    o["pre_braking"] = std::isfinite(r.pre_braking) ? nlohmann::ordered_json(r.pre_braking)
                                                    : nlohmann::ordered_json(nullptr);
    o["solver_failures"] = r.solver_failures;
    o["fallback_steps"] = r.fallback_steps;
    j["rows"].push_back(o);
  }
  j["rows_total"] = rows.size();
  j["rows_holding"] = holds;
  return j;
}

std::vector<CalibrationRow> CalibrationRowsFromJson(const nlohmann::json& j) {
  std::vector<CalibrationRow> rows;
  try {
    for (const auto& o : j.at("rows")) {
      CalibrationRow r;
      r.road = o.at("road").get<std::string>();
      r.name = o.at("name").get<std::string>();
      r.label = o.at("label").get<std::string>();
      r.mode = o.at("mode").get<std::string>();
      r.spatially_uniform = o.at("spatially_uniform").get<bool>();
      r.braking_model = o.at("braking_model").get<std::string>();
      r.risk = o.at("risk").get<double>();
      r.runs = o.at("runs").get<long>();
      r.hits = o.at("hits").get<long>();
      r.hit_rate = o.at("hit_rate").get<double>();
      r.ci95_low = o.at("hit_rate_ci95").at(0).get<double>();
      r.ci95_high = o.at("hit_rate_ci95").at(1).get<double>();
      r.upper_tolerance = o.at("upper_tolerance").get<double>();
      r.holds = o.at("holds").get<bool>();
      r.too_conservative = o.at("too_conservative").get<bool>();
      r.friction_events = o.at("friction_events").get<long>();
      r.hits_friction = o.at("hits_friction").get<long>();
      r.hits_controller = o.at("hits_controller").get<long>();
      r.pre_braking = o.at("pre_braking").is_number() ? o.at("pre_braking").get<double>() : NAN;
      r.solver_failures = o.at("solver_failures").get<long>();
      r.fallback_steps = o.at("fallback_steps").get<long>();
      rows.push_back(std::move(r));
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("calibration.json: ") + e.what());
  }
  return rows;
}

}  // namespace fasp::sim
