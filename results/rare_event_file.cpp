// rare_event.json and the rare-event runs.csv (see rare_event_file.h).
#include "results/rare_event_file.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "results/atomic_file.h"
#include "results/error.h"

namespace fasp::results {
namespace {

// Text that reads back to the same double (17 significant digits).
std::string Exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

nlohmann::ordered_json ToJson(const ProbabilityEstimate& e) {
  nlohmann::ordered_json j;
  j["p"] = e.p;
  j["ci95"] = {e.lo, e.hi};
  j["relative_error"] =
      e.relative_error ? nlohmann::ordered_json(*e.relative_error) : nlohmann::ordered_json();
  j["effective_sample_size"] = e.effective_sample_size;
  j["hits"] = e.hits;
  return j;
}

nlohmann::ordered_json ToJson(const RareEventSummary& s) {
  nlohmann::ordered_json j;
  j["name"] = s.batch.name;
  j["risk"] = s.batch.risk;
  j["method"] = s.method;
  j["hit_probability"] = s.hit.p;
  j["ci95"] = {s.hit.lo, s.hit.hi};
  j["relative_error"] =
      s.hit.relative_error ? nlohmann::ordered_json(*s.hit.relative_error) : nlohmann::ordered_json();
  j["runs"] = s.runs;
  j["effective_sample_size"] = s.hit.effective_sample_size;
  j["hits"] = s.hit.hits;
  j["runs_final"] = s.runs_final;
  j["runs_failed"] = s.runs_failed;
  j["converged"] = s.converged;
  j["friction_hit"] = ToJson(s.friction_hit);
  j["controller_hit"] = ToJson(s.controller_hit);
  j["friction_event"] = ToJson(s.friction_event);
  nlohmann::ordered_json proposal;
  proposal["windows"] = s.windows;
  proposal["stretch_m"] = {s.stretch_m.first, s.stretch_m.second};
  proposal["level_runs"] = s.level_runs;
  proposal["elite_fraction"] = s.elite_fraction;
  proposal["defensive"] = s.defensive;
  proposal["final_shift"] = s.final_shift;
  nlohmann::ordered_json levels = nlohmann::ordered_json::array();
  for (const RareEventLevel& l : s.levels) {
    levels.push_back({{"level_J_per_kg", l.level_J_per_kg},
                      {"runs", l.runs},
                      {"elite", l.elite},
                      {"hits", l.hits},
                      {"shift_after", l.shift_after}});
  }
  proposal["levels"] = std::move(levels);
  j["proposal"] = std::move(proposal);
  j["scenario"] = ToJson(s.batch);
  return j;
}

nlohmann::ordered_json RareEventTableJson(const std::string& name,
                                          const std::vector<RareEventTableRow>& rows) {
  nlohmann::ordered_json j;
  j["name"] = name;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const RareEventTableRow& r : rows) {
    nlohmann::ordered_json row;
    row["label"] = r.label;
    row["dir"] = r.dir;
    const nlohmann::ordered_json summary = ToJson(r.summary);
    for (const auto& [k, v] : summary.items()) row[k] = v;
    list.push_back(std::move(row));
  }
  j["rows"] = std::move(list);
  return j;
}

std::string RareEventTableCsv(const std::vector<RareEventTableRow>& rows) {
  std::string out =
      "label,risk,method,hit_probability,ci95_lo,ci95_hi,relative_error,runs,effective_sample_size,"
      "friction_hit_probability,controller_hit_probability,converged\n";
  for (const RareEventTableRow& r : rows) {
    const RareEventSummary& s = r.summary;
    out += '"' + r.label + "\"," + Exact(s.batch.risk) + ',' + s.method + ',' + Exact(s.hit.p) + ',' +
           Exact(s.hit.lo) + ',' + Exact(s.hit.hi) + ',' +
           (s.hit.relative_error ? Exact(*s.hit.relative_error) : std::string()) + ',' +
           std::to_string(s.runs) + ',' + Exact(s.hit.effective_sample_size) + ',' + Exact(s.friction_hit.p) +
           ',' + Exact(s.controller_hit.p) + ',' + (s.converged ? "1" : "0") + '\n';
  }
  return out;
}

std::string RareEventRunsCsv(const std::vector<RareEventRow>& rows) {
  std::string out = "stage,run_index,seed,status,hit,friction_event,margin_J_per_kg,log_weight,weight\n";
  for (const RareEventRow& r : rows) {
    out += r.stage + ',' + std::to_string(r.run_index) + ',' + std::to_string(r.seed) + ',' +
           (r.ok ? "ok" : "failed") + ',';
    if (r.ok) {
      out += std::string(r.hit ? "1" : "0") + ',' + (r.friction_event ? "1" : "0") + ',' +
             Exact(r.margin_J_per_kg) + ',' + Exact(r.log_weight) + ',' + Exact(std::exp(r.log_weight));
    } else {
      out += ",,,,";
    }
    out += '\n';
  }
  return out;
}

void WriteRareEventFolder(const std::filesystem::path& dir, const RareEventSummary& summary,
                          const std::vector<RareEventRow>& rows) {
  std::filesystem::create_directories(dir);
  WriteFileAtomic(dir / "runs.csv", RareEventRunsCsv(rows));
  WriteFileAtomic(dir / "rare_event.json", ToJson(summary).dump(2) + "\n");
}

void WriteRareEventTable(const std::filesystem::path& dir, const std::string& name,
                         const std::vector<RareEventTableRow>& rows) {
  WriteFileAtomic(dir / "table.json", RareEventTableJson(name, rows).dump(2) + "\n");
  WriteFileAtomic(dir / "table.csv", RareEventTableCsv(rows));
}

namespace {

ProbabilityEstimate EstimateFromJson(const nlohmann::json& j, const std::string& where) {
  ProbabilityEstimate e;
  try {
    e.p = j.at("p").get<double>();
    e.lo = j.at("ci95").at(0).get<double>();
    e.hi = j.at("ci95").at(1).get<double>();
    if (!j.at("relative_error").is_null()) e.relative_error = j.at("relative_error").get<double>();
    e.hits = j.at("hits").get<std::int64_t>();
  } catch (const nlohmann::json::exception& x) {
    throw FileError(where + ": " + x.what());
  }
  return e;
}

}  // namespace

std::vector<RareEventTableEntry> ReadRareEventTable(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw FileError(file.string() + ": cannot be read");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("rows") || !j["rows"].is_array()) {
    throw FileError(file.string() + ": not a rare-event table (no rows)");
  }
  std::vector<RareEventTableEntry> out;
  for (const nlohmann::json& r : j["rows"]) {
    RareEventTableEntry e;
    try {
      e.label = r.at("label").get<std::string>();
      e.dir = r.at("dir").get<std::string>();
      e.name = r.at("name").get<std::string>();
      e.method = r.at("method").get<std::string>();
      e.risk = r.at("risk").get<double>();
      e.runs = r.at("runs").get<int>();
      e.converged = r.at("converged").get<bool>();
      nlohmann::json hit = {{"p", r.at("hit_probability")},
                            {"ci95", r.at("ci95")},
                            {"relative_error", r.at("relative_error")},
                            {"hits", r.at("hits")}};
      e.hit = EstimateFromJson(hit, file.string() + ": hit_probability");
      e.friction_hit = EstimateFromJson(r.at("friction_hit"), file.string() + ": friction_hit");
      e.controller_hit = EstimateFromJson(r.at("controller_hit"), file.string() + ": controller_hit");
    } catch (const nlohmann::json::exception& x) {
      throw FileError(file.string() + ": a row lacks a field (" + x.what() + ")");
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace fasp::results
