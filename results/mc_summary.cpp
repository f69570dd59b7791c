// Batch summary: computing it from run records, its JSON form and reading it back.
#include "results/mc_summary.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <unordered_map>

#include "results/error.h"
#include "results/json_file.h"

namespace fasp::results {
namespace {

using OJson = nlohmann::ordered_json;
constexpr double kKph = 3.6;

OJson OrNull(const std::optional<double>& v) {
  return v ? OJson(*v) : OJson(nullptr);
}

std::optional<double> MeanOf(const std::vector<double>& v) {
  if (v.empty()) return std::nullopt;
  double s = 0.0;
  for (double x : v) s += x;
  const double m = s / v.size();
  if (!std::isfinite(m)) return std::nullopt;
  return m;
}

// Parameter values are JSON literals when they parse as one, text otherwise. Appended to
// the object's storage directly: keyed insertion into an ordered_json is a linear search,
// quadratic over a scenario with thousands of friction observations.
OJson ParametersJson(const std::vector<std::pair<std::string, std::string>>& params) {
  OJson out = OJson::object();
  auto& storage = out.get_ref<OJson::object_t&>();
  std::unordered_map<std::string, std::size_t> where;
  where.reserve(params.size());
  for (const auto& [k, v] : params) {
    OJson value = OJson::parse(v, nullptr, false);
    if (value.is_discarded()) value = v;
    const auto [it, fresh] = where.emplace(k, storage.size());
    if (fresh) {
      storage.Container::emplace_back(k, std::move(value));
    } else {
      storage.Container::operator[](it->second).second = std::move(value);  // the last one wins
    }
  }
  return out;
}

}  // namespace

OJson ToJson(const BatchInfo& b) {
  OJson j;
  j["name"] = b.name;
  j["label"] = b.label;
  j["scenario_hash"] = b.scenario_hash;
  j["mode"] = ToString(b.mode);
  j["controller"] = ToString(b.controller);
  j["solver"] = b.solver;
  j["seed"] = b.seed;
  j["risk"] = b.risk;
  j["braking_model"] = b.braking_model;
  OJson params = OJson::array();
  for (const auto& [k, v] : b.parameters) params.push_back({k, v});
  j["parameters"] = std::move(params);
  return j;
}

BatchInfo BatchInfoFromJson(const OJson& ordered, const std::filesystem::path& file,
                            const std::string& prefix) {
  const nlohmann::json j(ordered);
  const Fields f(j, file, prefix);
  BatchInfo b;
  b.name = f.String("name");
  b.label = f.String("label");
  b.scenario_hash = f.String("scenario_hash");
  const auto m = ParseMode(f.String("mode"));
  if (!m) f.Fail("mode", "not \"aeb\" or \"acc\"");
  b.mode = *m;
  const auto c = ParseControllerKind(f.String("controller"));
  if (!c) f.Fail("controller", "not \"mpc\" or \"rss_baseline\"");
  b.controller = *c;
  b.solver = f.String("solver");
  b.seed = f.Unsigned("seed");
  b.risk = f.Number("risk");
  b.braking_model = f.String("braking_model");
  const nlohmann::json& params = f.Array("parameters");
  for (std::size_t i = 0; i < params.size(); ++i) {
    const nlohmann::json& p = params[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_string() || !p[1].is_string()) {
      f.Fail("parameters[" + std::to_string(i) + "]", "expected [key, value], two strings");
    }
    b.parameters.emplace_back(p[0].get<std::string>(), p[1].get<std::string>());
  }
  return b;
}

McSummary Summarize(const BatchInfo& b, const std::vector<RunRecord>& records) {
  std::vector<double> pre_speed, impact, gap, bound, rms, p95;
  McSummary s;
  s.name = b.name;
  s.label = b.label;
  s.scenario_hash = b.scenario_hash;
  s.mode = b.mode;
  s.controller = b.controller;
  s.solver = b.solver;
  s.seed = b.seed;
  s.risk = b.risk;
  s.braking_model = b.braking_model;
  // Failed runs (an exception) have unknown outcomes: counted and listed, left out of the
  // statistics; "runs" is the number of completed runs, the denominator of hit_rate.
  for (const RunRecord& r : records) {
    if (r.status != RunStatus::kOk) {
      if (s.failed_runs.size() < 100) s.failed_runs.push_back({r.run_index, r.seed, r.error});
      ++s.runs_failed;
      continue;
    }
    const RunMetrics& m = r.metrics;
    FallbackReasons& why = s.fallback_reasons;
    why.proven_infeasible += m.fallback_reasons.proven_infeasible;
    why.solver_infeasible += m.fallback_reasons.solver_infeasible;
    why.iteration_limit += m.fallback_reasons.iteration_limit;
    why.non_finite += m.fallback_reasons.non_finite;
    why.other += m.fallback_reasons.other;
    if (m.friction_event) ++s.friction_events;
    if (m.hit) {
      ++s.hits;
      ++(m.friction_event ? s.hits_friction : s.hits_controller);
      if (std::isfinite(m.impact_speed_mps)) impact.push_back(m.impact_speed_mps * kKph);
    }
    if (std::isfinite(m.pre_braking_speed_mps)) pre_speed.push_back(m.pre_braking_speed_mps * kKph);
    if (std::isfinite(m.pre_braking_gap_m)) gap.push_back(m.pre_braking_gap_m);
    if (std::isfinite(m.friction_bound)) bound.push_back(m.friction_bound);
    if (std::isfinite(m.rms_jerk_mps3)) rms.push_back(m.rms_jerk_mps3);
    if (std::isfinite(m.p95_abs_jerk_mps3)) p95.push_back(m.p95_abs_jerk_mps3);
    s.solver_failures += m.solver_failures;
    s.fallback_steps += m.fallback_steps;
  }
  s.runs = static_cast<std::int64_t>(records.size()) - s.runs_failed;
  s.hit_rate = s.runs == 0 ? 0.0 : static_cast<double>(s.hits) / s.runs;
  s.hit_rate_ci95 = s.runs == 0 ? Interval{0.0, 1.0} : WilsonInterval(s.hits, s.runs);
  s.friction_event_rate = s.runs == 0 ? 0.0 : static_cast<double>(s.friction_events) / s.runs;
  const bool aeb = b.mode == Mode::kAeb;
  if (aeb) {
    s.pre_braking_speed_kph_mean = MeanOf(pre_speed);
    s.impact_speed_kph_mean = MeanOf(impact);
  } else {
    s.pre_braking_gap_m_mean = MeanOf(gap);
    s.relative_impact_speed_kph_mean = MeanOf(impact);
  }
  s.friction_bound = MeanOf(bound);
  s.rms_jerk_mps3_mean = MeanOf(rms);
  s.p95_jerk_mps3_mean = MeanOf(p95);
  s.parameters = ParametersJson(b.parameters);
  return s;
}

OJson ToJson(const McSummary& s) {
  OJson j;
  j["name"] = s.name;
  j["label"] = s.label;
  j["scenario_hash"] = s.scenario_hash;
  j["mode"] = ToString(s.mode);
  j["controller"] = ToString(s.controller);
  j["solver"] = s.solver;
  j["seed"] = s.seed;
  j["runs"] = s.runs;
  j["hits"] = s.hits;
  j["hit_rate"] = s.hit_rate;
  j["hit_rate_ci95"] = {s.hit_rate_ci95.lo, s.hit_rate_ci95.hi};
  j["risk"] = s.risk;
  j["braking_model"] = s.braking_model;
  j["friction_events"] = s.friction_events;
  j["friction_event_rate"] = s.friction_event_rate;
  j["hits_friction"] = s.hits_friction;
  j["hits_controller"] = s.hits_controller;
  j["pre_braking_speed_kph_mean"] = OrNull(s.pre_braking_speed_kph_mean);
  j["impact_speed_kph_mean"] = OrNull(s.impact_speed_kph_mean);
  j["friction_bound"] = OrNull(s.friction_bound);
  j["pre_braking_gap_m_mean"] = OrNull(s.pre_braking_gap_m_mean);
  j["relative_impact_speed_kph_mean"] = OrNull(s.relative_impact_speed_kph_mean);
  j["rms_jerk_mps3_mean"] = OrNull(s.rms_jerk_mps3_mean);
  j["p95_jerk_mps3_mean"] = OrNull(s.p95_jerk_mps3_mean);
  j["solver_failures"] = s.solver_failures;
  j["fallback_steps"] = s.fallback_steps;
  const FallbackReasons& why = s.fallback_reasons;
  j["fallback_reasons"] = {{"proven_infeasible", why.proven_infeasible},
                           {"solver_infeasible", why.solver_infeasible},
                           {"iteration_limit", why.iteration_limit},
                           {"non_finite", why.non_finite},
                           {"other", why.other}};
  j["runs_failed"] = s.runs_failed;
  OJson failed = OJson::array();
  for (const FailedRun& f : s.failed_runs) {
    failed.push_back({{"run_index", f.run_index}, {"seed", f.seed}, {"error", f.error}});
  }
  j["failed_runs"] = failed;  // the first 100
  j["parameters"] = s.parameters;
  return j;
}

McSummary McSummaryFromJson(const nlohmann::ordered_json& ordered, const std::filesystem::path& file,
                            const std::string& prefix) {
  const nlohmann::json j(ordered);
  const Fields f(j, file, prefix);
  McSummary s;
  s.name = f.String("name");
  s.label = f.StringOr("label", "");
  s.scenario_hash = f.StringOr("scenario_hash", "");
  const std::string mode = f.String("mode");
  const auto m = ParseMode(mode);
  if (!m) f.Fail("mode", "'" + mode + "' is not \"aeb\" or \"acc\"");
  s.mode = *m;
  const std::string controller = f.String("controller");
  const auto c = ParseControllerKind(controller);
  if (!c) f.Fail("controller", "'" + controller + "' is not \"mpc\" or \"rss_baseline\"");
  s.controller = *c;
  s.solver = f.StringOr("solver", "");
  s.seed = f.Unsigned("seed");
  s.runs = f.Integer("runs");
  s.hits = f.Integer("hits");
  if (s.runs < 0) f.Fail("runs", std::to_string(s.runs) + " is not >= 0");
  if (s.hits < 0 || s.hits > s.runs) {
    f.Fail("hits", std::to_string(s.hits) + " is not in [0, runs = " + std::to_string(s.runs) + "]");
  }
  s.hit_rate = f.Number("hit_rate");
  const nlohmann::json& ci = f.Array("hit_rate_ci95");
  if (ci.size() != 2 || !ci[0].is_number() || !ci[1].is_number())
    f.Fail("hit_rate_ci95", "expected [lo, hi], two numbers");
  s.hit_rate_ci95 = {ci[0].get<double>(), ci[1].get<double>()};
  s.risk = f.Number("risk");
  s.braking_model = f.StringOr("braking_model", "");
  auto count_or_zero = [&](const char* key) -> std::int64_t { return f.Has(key) ? f.Integer(key) : 0; };
  s.friction_events = count_or_zero("friction_events");
  s.friction_event_rate = f.Has("friction_event_rate") ? f.Number("friction_event_rate") : 0.0;
  s.hits_friction = count_or_zero("hits_friction");
  s.hits_controller = count_or_zero("hits_controller");
  s.pre_braking_speed_kph_mean = f.NumberOrNull("pre_braking_speed_kph_mean");
  s.impact_speed_kph_mean = f.NumberOrNull("impact_speed_kph_mean");
  s.friction_bound = f.NumberOrNull("friction_bound");
  s.pre_braking_gap_m_mean = f.NumberOrNull("pre_braking_gap_m_mean");
  s.relative_impact_speed_kph_mean = f.NumberOrNull("relative_impact_speed_kph_mean");
  s.rms_jerk_mps3_mean = f.NumberOrNull("rms_jerk_mps3_mean");
  s.p95_jerk_mps3_mean = f.NumberOrNull("p95_jerk_mps3_mean");
  s.solver_failures = f.Integer("solver_failures");
  s.fallback_steps = f.Integer("fallback_steps");
  if (f.Has("fallback_reasons")) {
    const Fields w = f.Nested("fallback_reasons");
    auto reason = [&](const char* key) { return static_cast<int>(w.Integer(key)); };
    s.fallback_reasons = {reason("proven_infeasible"), reason("solver_infeasible"), reason("iteration_limit"),
                          reason("non_finite"), reason("other")};
  }
  s.runs_failed = count_or_zero("runs_failed");
  if (f.Has("failed_runs")) {
    const nlohmann::json& list = f.Array("failed_runs");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const Fields e = f.Element("failed_runs", i);
      s.failed_runs.push_back(
          {static_cast<int>(e.Integer("run_index")), e.Unsigned("seed"), e.String("error")});
    }
  }
  f.Object("parameters");
  s.parameters = ordered.at("parameters");  // in the file's order, the scenario's
  return s;
}

McSummary ReadMcSummary(const std::filesystem::path& file) {
  return McSummaryFromJson(ReadOrderedJsonFile(file), file);
}

std::string McSummary::BriefReport() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s: %lld runs, %lld hits, hit rate %.2f %% (95 %% CI %.2f–%.2f %%) at risk %.2f %%",
                name.c_str(), static_cast<long long>(runs), static_cast<long long>(hits), 100 * hit_rate,
                100 * hit_rate_ci95.lo, 100 * hit_rate_ci95.hi, 100 * risk);
  std::string out = buf;
  if (runs_failed > 0) out += "; " + std::to_string(runs_failed) + " run(s) failed";
  return out;
}

}  // namespace fasp::results
