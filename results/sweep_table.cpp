// table.json / table.csv / table_timing.json: writing and reading (see sweep_table.h).
#include "results/sweep_table.h"

#include <cmath>
#include <cstdio>

#include "results/json_file.h"

namespace fasp::results {
namespace {

using OJson = nlohmann::ordered_json;

std::string G6(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string G6(const std::optional<double>& v) {
  return v ? G6(*v) : std::string();
}
std::string I(std::int64_t v) {
  return std::to_string(v);
}

}  // namespace

OJson ToJson(const SweepTable& t, bool with_summaries) {
  OJson j;
  j["name"] = t.name;
  j["title"] = t.title;
  if (!t.scenario_file.empty()) j["scenario_file"] = t.scenario_file;
  j["sweep_keys"] = t.sweep_keys;
  j["rows"] = OJson::array();
  for (const SweepRow& r : t.rows) {
    OJson row;
    row["label"] = r.label;
    row["dir"] = r.dir;
    row["values"] = r.values;
    if (with_summaries) row["summary"] = ToJson(r.summary);
    j["rows"].push_back(std::move(row));
  }
  return j;
}

std::string TableCsv(const SweepTable& t) {
  std::string csv =
      "label,runs,hits,hit_rate,hit_rate_ci95_low,hit_rate_ci95_high,risk,pre_braking_speed_kph_mean,"
      "impact_speed_kph_mean,friction_bound,pre_braking_gap_m_mean,relative_impact_speed_kph_mean,"
      "rms_jerk_mps3_mean,p95_jerk_mps3_mean,solver_failures,fallback_steps"
      ",runs_failed,fallback_proven_infeasible,fallback_solver_infeasible,fallback_iteration_limit,"
      "fallback_non_finite,fallback_other\n";
  for (const SweepRow& r : t.rows) {
    const McSummary& s = r.summary;
    const FallbackReasons& why = s.fallback_reasons;
    csv += "\"" + r.label + "\"," + I(s.runs) + "," + I(s.hits) + "," + G6(s.hit_rate) + "," +
           G6(s.hit_rate_ci95.lo) + "," + G6(s.hit_rate_ci95.hi) + "," + G6(s.risk) + "," +
           G6(s.pre_braking_speed_kph_mean) + "," + G6(s.impact_speed_kph_mean) + "," + G6(s.friction_bound) +
           "," + G6(s.pre_braking_gap_m_mean) + "," + G6(s.relative_impact_speed_kph_mean) + "," +
           G6(s.rms_jerk_mps3_mean) + "," + G6(s.p95_jerk_mps3_mean) + "," + I(s.solver_failures) + "," +
           I(s.fallback_steps) + "," + I(s.runs_failed) + "," + I(why.proven_infeasible) + "," +
           I(why.solver_infeasible) + "," + I(why.iteration_limit) + "," + I(why.non_finite) + "," +
           I(why.other) + "\n";
  }
  return csv;
}

SweepTable SweepTableFromJson(const OJson& ordered, const std::filesystem::path& file) {
  const nlohmann::json j(ordered);
  const Fields f(j, file);
  SweepTable t;
  t.name = f.String("name");
  t.title = f.StringOr("title", t.name);
  if (f.Has("scenario_file")) t.scenario_file = CheckedRelativePath(f, "scenario_file");
  const nlohmann::json& keys = f.Array("sweep_keys");
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (!keys[i].is_string()) f.Fail("sweep_keys[" + std::to_string(i) + "]", "expected a string");
    t.sweep_keys.push_back(keys[i].get<std::string>());
  }
  const nlohmann::json& rows = f.Array("rows");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Fields r = f.Element("rows", i);
    const std::string where = "rows[" + std::to_string(i) + "].";
    SweepRow row;
    row.label = r.String("label");
    row.dir = CheckedRelativePath(r, "dir");
    if (r.Has("values")) {
      r.Object("values");
      row.values = ordered.at("rows")[i].at("values");
    }
    if (r.Has("summary")) {
      r.Object("summary");
      row.summary = McSummaryFromJson(ordered.at("rows")[i].at("summary"), file, where + "summary.");
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

SweepTable ReadSweepTable(const std::filesystem::path& file) {
  return SweepTableFromJson(ReadOrderedJsonFile(file), file);
}

std::string SweepTable::BriefReport() const {
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-44s %6s %6s %9s %17s %7s\n", "row", "runs", "hits", "hit rate", "95 % CI",
                "risk");
  out += buf;
  for (const SweepRow& r : rows) {
    const McSummary& s = r.summary;
    std::snprintf(buf, sizeof buf, "%-44s %6lld %6lld %8.2f%% %7.2f–%6.2f%% %6.1f%%\n", r.label.c_str(),
                  static_cast<long long>(s.runs), static_cast<long long>(s.hits), 100 * s.hit_rate,
                  100 * s.hit_rate_ci95.lo, 100 * s.hit_rate_ci95.hi, 100 * s.risk);
    out += buf;
  }
  return out;
}

OJson ToJson(const SweepTiming& t) {
  OJson j;
  j["name"] = t.name;
  j["rows"] = OJson::array();
  for (const SweepTimingRow& r : t.rows) {
    OJson row;
    row["label"] = r.label;
    row["dir"] = r.dir;
    row["timing"] = ToJson(r.timing);
    j["rows"].push_back(std::move(row));
  }
  return j;
}

SweepTiming SweepTimingFromJson(const OJson& ordered, const std::filesystem::path& file) {
  const nlohmann::json j(ordered);
  const Fields f(j, file);
  SweepTiming t;
  t.name = f.String("name");
  const nlohmann::json& rows = f.Array("rows");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Fields r = f.Element("rows", i);
    r.Object("timing");
    t.rows.push_back({r.String("label"), CheckedRelativePath(r, "dir"),
                      McTimingFromJson(ordered.at("rows")[i].at("timing"), file,
                                       "rows[" + std::to_string(i) + "].timing.")});
  }
  return t;
}

SweepTiming ReadSweepTiming(const std::filesystem::path& file) {
  return SweepTimingFromJson(ReadOrderedJsonFile(file), file);
}

}  // namespace fasp::results
