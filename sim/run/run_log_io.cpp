// CSV/JSON output of a single closed-loop run.
#include "sim/run/run_log_io.h"

#include <cmath>
#include <cstdio>

#include "results/atomic_file.h"

namespace fasp::sim {
namespace {

void Num(std::string& out, double v, const char* fmt = "%.6f") {
  if (std::isfinite(v)) {
    char buf[48];
    std::snprintf(buf, sizeof buf, fmt, v);
    out += buf;
  }
}

nlohmann::ordered_json OrNull(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

std::string PlantLogCsv(const RunLog& log) {
  std::string out =
      "time_s,position_m,speed_mps,accel_mps2,command_mps2,pitch_rad,front_load_N,rear_load_N,front_slip,"
      "rear_slip,true_mu_front,true_mu_rear,abs_active,lead_position_m,lead_speed_mps,gap_m\n";
  for (const PlantSample& p : log.samples) {
    for (double v :
         {p.time_s, p.position_m, p.speed_mps, p.accel_mps2, p.command_mps2, p.pitch_rad, p.front_load_N,
          p.rear_load_N, p.front_slip, p.rear_slip, p.true_mu_front, p.true_mu_rear}) {
      Num(out, v);
      out += ',';
    }
    out += p.abs_active ? "1," : "0,";
    Num(out, p.lead_position_m);
    out += ',';
    Num(out, p.lead_speed_mps);
    out += ',';
    Num(out, p.gap_m);
    out += '\n';
  }
  return out;
}

std::string ControlLogCsv(const RunLog& log) {
  std::string out =
      "time_s,position_m,speed_mps,command_mps2,mode,status,fallback,iterations,solve_time_ms,"
      "available_distance_m,tail_from_m,tail_to_m,tail_work_mean_J_per_kg,tail_work_std_J_per_kg,"
      "terminal_speed_bound_mps,planned_terminal_speed_mps\n";
  for (const ControlRecord& c : log.controls) {
    for (double v : {c.time_s, c.position_m, c.speed_mps, c.command_mps2}) {
      Num(out, v);
      out += ',';
    }
    out += std::string(results::ToString(c.mode)) + "," + results::ToString(c.status) + "," +
           (c.fallback ? "1" : "0") + "," + std::to_string(c.iterations) + ",";
    Num(out, c.solve_time_s * 1e3, "%.4f");
    out += ',';
    Num(out, c.available_distance_m);
    out += ',';
    if (c.has_tail) {
      for (double v : {c.tail_from_m, c.tail_to_m, c.tail_work_mean_J_per_kg, c.tail_work_std_J_per_kg,
                       c.terminal_speed_bound_mps}) {
        Num(out, v);
        out += ',';
      }
    } else {
      out += ",,,,,";
    }
    if (!c.plan.empty()) Num(out, c.plan.back().speed_mps);
    out += '\n';
  }
  return out;
}

nlohmann::ordered_json RunSummaryJson(const RunLog& log) {
  const RunMetrics& m = log.metrics;
  nlohmann::ordered_json j;
  j["scenario"] = log.scenario_name;
  j["run_index"] = log.run_index;
  j["seed"] = log.seed;
  j["hit"] = m.hit;
  j["pre_braking_speed_kph"] = OrNull(m.pre_braking_speed_mps * 3.6);
  j["impact_speed_kph"] = OrNull(m.impact_speed_mps * 3.6);
  j["pre_braking_gap_m"] = OrNull(m.pre_braking_gap_m);
  j["friction_bound"] = OrNull(m.friction_bound);
  j["true_mu_min"] = OrNull(m.true_mu_min);
  j["true_mu_mean"] = OrNull(m.true_mu_mean);
  j["rms_jerk_mps3"] = OrNull(m.rms_jerk_mps3);
  j["p95_abs_jerk_mps3"] = OrNull(m.p95_abs_jerk_mps3);
  j["solver_failures"] = m.solver_failures;
  j["fallback_steps"] = m.fallback_steps;
  j["control_updates"] = log.controls.size();
  return j;
}

void WriteRunLog(const RunLog& log, const std::filesystem::path& dir) {
  results::WriteFileAtomic(dir / "log.csv", PlantLogCsv(log));
  results::WriteFileAtomic(dir / "control.csv", ControlLogCsv(log));
  results::WriteFileAtomic(dir / "summary.json", RunSummaryJson(log).dump(2) + "\n");
}

}  // namespace fasp::sim
