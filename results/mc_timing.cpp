// timing.json: writing and reading (see mc_timing.h).
#include "results/mc_timing.h"

#include <cstdio>

#include "results/json_file.h"

namespace fasp::results {

using OJson = nlohmann::ordered_json;

OJson ToJson(const McTiming& t) {
  auto or_null = [](const std::optional<double>& v) { return v ? OJson(*v) : OJson(nullptr); };
  OJson j;
  j["wall_time_s"] = t.wall_time_s;
  j["runs_per_s"] = t.runs_per_s;
  j["runs_resumed"] = t.runs_resumed;
  if (t.runs_reused > 0) j["runs_reused"] = t.runs_reused;
  j["solves"] = t.solves;
  j["solve_time_ms_median"] = or_null(t.solve_time_ms_median);
  j["solve_time_ms_p95"] = or_null(t.solve_time_ms_p95);
  j["solve_time_ms_max"] = or_null(t.solve_time_ms_max);
  j["jobs"] = t.jobs;
  j["cores"] = t.cores;
  if (t.ranks > 1) j["ranks"] = t.ranks;
  return j;
}

McTiming McTimingFromJson(const OJson& ordered, const std::filesystem::path& file,
                          const std::string& prefix) {
  const nlohmann::json j(ordered);
  const Fields f(j, file, prefix);
  McTiming t;
  t.wall_time_s = f.Number("wall_time_s");
  t.runs_per_s = f.Number("runs_per_s");
  t.runs_resumed = f.Has("runs_resumed") ? f.Integer("runs_resumed") : 0;
  t.runs_reused = f.Has("runs_reused") ? f.Integer("runs_reused") : 0;
  t.solves = f.Integer("solves");
  t.solve_time_ms_median = f.NumberOrNull("solve_time_ms_median");
  t.solve_time_ms_p95 = f.NumberOrNull("solve_time_ms_p95");
  t.solve_time_ms_max = f.NumberOrNull("solve_time_ms_max");
  t.jobs = f.Integer("jobs");
  t.cores = f.Integer("cores");
  t.ranks = f.Has("ranks") ? f.Integer("ranks") : 1;
  if (t.ranks < 1) f.Fail("ranks", std::to_string(t.ranks) + " is not >= 1");
  return t;
}

McTiming ReadMcTiming(const std::filesystem::path& file) {
  return McTimingFromJson(ReadOrderedJsonFile(file), file);
}

std::string McTiming::BriefReport() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "wall time %.1f s, %.1f runs/s", wall_time_s, runs_per_s);
  std::string out = buf;
  if (ranks > 1) out += ", " + std::to_string(ranks) + " ranks";
  return out;
}

}  // namespace fasp::results
