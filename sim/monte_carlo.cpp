// Monte Carlo engine: parallel independent runs, deterministic gathering in run order,
// atomic outputs, progress, checkpoint/resume, and sweep tables.
#include "sim/monte_carlo.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <mutex>
#include <thread>

#include "gp/friction_field.h"
#include "sim/atomic_file.h"
#include "sim/closed_loop.h"
#include "sim/seeding.h"
#include "sim/statistics.h"

namespace fasp::sim {
namespace {

constexpr double kKph = 3.6;

void OnSigint(int) { InterruptFlag().store(true); }

nlohmann::ordered_json NumberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

std::string Fmt(double v, const char* fmt = "%.6f") {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// Checkpoint rows keep full precision so a resumed batch is byte-identical.
std::string CheckpointLine(const RunRow& r) {
  const RunMetrics& m = r.metrics;
  std::ostringstream o;
  const char* f = "%.17g";
  o << r.run_index << ',' << r.seed << ',' << (m.hit ? 1 : 0) << ',' << Fmt(m.pre_braking_speed_mps, f) << ','
    << Fmt(m.impact_speed_mps, f) << ',' << Fmt(m.pre_braking_gap_m, f) << ',' << Fmt(m.friction_bound, f) << ','
    << Fmt(m.true_mu_min, f) << ',' << Fmt(m.true_mu_mean, f) << ',' << Fmt(m.rms_jerk_mps3, f) << ','
    << Fmt(m.p95_abs_jerk_mps3, f) << ',' << m.solver_failures << ',' << m.fallback_steps << ','
    << Fmt(m.solve_time_s_total, f) << ',' << Fmt(m.braking_work_true_J_per_kg, f) << ','
    << Fmt(m.braking_work_quantile_J_per_kg, f) << ',' << (m.friction_event ? 1 : 0);
  return o.str();
}

double ParseOrNan(const std::string& s) {
  return s.empty() ? std::numeric_limits<double>::quiet_NaN() : std::strtod(s.c_str(), nullptr);
}

std::optional<RunRow> ParseCheckpointLine(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      f.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  f.push_back(cur);
  if (f.size() != 17) return std::nullopt;
  RunRow r;
  r.run_index = std::atoi(f[0].c_str());
  r.seed = std::strtoull(f[1].c_str(), nullptr, 10);
  r.metrics.hit = f[2] == "1";
  r.metrics.pre_braking_speed_mps = ParseOrNan(f[3]);
  r.metrics.impact_speed_mps = ParseOrNan(f[4]);
  r.metrics.pre_braking_gap_m = ParseOrNan(f[5]);
  r.metrics.friction_bound = ParseOrNan(f[6]);
  r.metrics.true_mu_min = ParseOrNan(f[7]);
  r.metrics.true_mu_mean = ParseOrNan(f[8]);
  r.metrics.rms_jerk_mps3 = ParseOrNan(f[9]);
  r.metrics.p95_abs_jerk_mps3 = ParseOrNan(f[10]);
  r.metrics.solver_failures = std::atoi(f[11].c_str());
  r.metrics.fallback_steps = std::atoi(f[12].c_str());
  r.metrics.solve_time_s_total = ParseOrNan(f[13]);
  r.metrics.braking_work_true_J_per_kg = ParseOrNan(f[14]);
  r.metrics.braking_work_quantile_J_per_kg = ParseOrNan(f[15]);
  r.metrics.friction_event = f[16] == "1";
  return r;
}

// Checkpoint extension owned by the robustness code: the fallback reasons ride as one
// trailing field "p/i/l/n/o" after CheckpointLine's columns, so those columns can grow.
std::string ReasonsField(const FallbackReasons& w) {
  return std::to_string(w.proven_infeasible) + "/" + std::to_string(w.solver_infeasible) + "/" +
         std::to_string(w.iteration_limit) + "/" + std::to_string(w.non_finite) + "/" + std::to_string(w.other);
}

std::optional<FallbackReasons> ParseReasonsField(const std::string& f) {
  FallbackReasons w;
  int* out[5] = {&w.proven_infeasible, &w.solver_infeasible, &w.iteration_limit, &w.non_finite, &w.other};
  std::size_t pos = 0;
  for (int k = 0; k < 5; ++k) {
    const std::size_t end = k < 4 ? f.find('/', pos) : f.size();
    if (end == std::string::npos || end == pos || end - pos > 9) return std::nullopt;
    int v = 0;
    for (std::size_t c = pos; c < end; ++c) {
      if (f[c] < '0' || f[c] > '9') return std::nullopt;
      v = 10 * v + (f[c] - '0');
    }
    *out[k] = v;
    pos = end + 1;
  }
  return w;
}

std::string FullCheckpointLine(const RunRow& r) {
  return CheckpointLine(r) + ',' + ReasonsField(r.metrics.fallback_reasons);
}

std::optional<RunRow> ParseFullCheckpointLine(const std::string& line) {
  const std::size_t comma = line.rfind(',');
  if (comma == std::string::npos) return std::nullopt;
  auto reasons = ParseReasonsField(line.substr(comma + 1));
  auto row = ParseCheckpointLine(line.substr(0, comma));
  if (!reasons || !row) return std::nullopt;
  row->metrics.fallback_reasons = *reasons;
  return row;
}

// First line of runs.partial.csv: which batch the rows belong to.
std::string CheckpointHeader(const Scenario& s, std::uint64_t seed, int runs) {
  return "checkpoint v2,scenario_hash=" + ContentHash(s.source_text) + ",seed=" + std::to_string(seed) +
         ",runs=" + std::to_string(runs);
}

// The metrics of a run that threw: unknown, not zero.
RunMetrics FailedRunMetrics() {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  RunMetrics m;
  m.pre_braking_speed_mps = m.impact_speed_mps = m.pre_braking_gap_m = m.friction_bound = kNaN;
  m.true_mu_min = m.true_mu_mean = m.rms_jerk_mps3 = m.p95_abs_jerk_mps3 = m.solve_time_s_total = kNaN;
  return m;
}

double MeanOf(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0.0;
  for (double x : v) s += x;
  return s / v.size();
}

std::string FormatDuration(double s) {
  char buf[32];
  if (s < 90) {
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  } else if (s < 5400) {
    std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  }
  return buf;
}

}  // namespace

const char* ToString(RunStatus status) { return status == RunStatus::kOk ? "ok" : "failed"; }

std::atomic<bool>& InterruptFlag() {
  static std::atomic<bool> flag{false};
  return flag;
}

std::string RunsCsvLine(const RunRow& r) {
  const RunMetrics& m = r.metrics;
  std::ostringstream o;
  o << r.run_index << ',' << r.seed << ',' << Fmt(m.true_mu_min) << ',' << Fmt(m.true_mu_mean) << ','
    << (m.hit ? 1 : 0) << ',' << Fmt(m.pre_braking_speed_mps * kKph) << ',' << Fmt(m.impact_speed_mps * kKph)
    << ',' << Fmt(m.pre_braking_gap_m) << ',' << Fmt(m.friction_bound) << ',' << Fmt(m.rms_jerk_mps3) << ','
    << Fmt(m.p95_abs_jerk_mps3) << ',' << m.solver_failures << ',' << m.fallback_steps;
  o << ',' << ToString(r.status);
  o << ',' << Fmt(m.braking_work_true_J_per_kg, "%.4f") << ',' << Fmt(m.braking_work_quantile_J_per_kg, "%.4f")
    << ',' << (m.friction_event ? 1 : 0) << ',' << HitCause(m);
  return o.str();
}

std::string RunsCsv(const std::vector<RunRow>& rows) {
  std::string out =
      "run_index,seed,true_mu_min,true_mu_mean,hit,pre_braking_speed_kph,impact_speed_kph,"
      "pre_braking_gap_m,friction_bound,rms_jerk_mps3,p95_abs_jerk_mps3,solver_failures,fallback_steps"
      ",status,braking_work_true_J_per_kg,braking_work_quantile_J_per_kg,friction_event,hit_cause\n";
  for (const RunRow& r : rows) out += RunsCsvLine(r) + "\n";
  return out;
}

nlohmann::ordered_json Summarize(const Scenario& s, const std::vector<RunRow>& rows, std::uint64_t seed) {
  long hits = 0;
  int failures = 0, fallbacks = 0;
  std::vector<double> pre_speed, impact, gap, bound, rms, p95;
  // Failed runs (an exception) have unknown outcomes: counted and listed, left out of the
  // statistics; "runs" is the number of completed runs, the denominator of hit_rate.
  std::vector<const RunRow*> failed_rows;
  FallbackReasons why;
  long friction_events = 0, friction_hits = 0, controller_hits = 0;
  for (const RunRow& r : rows) {
    if (r.status != RunStatus::kOk) {
      failed_rows.push_back(&r);
      continue;
    }
    const RunMetrics& m = r.metrics;
    why.proven_infeasible += m.fallback_reasons.proven_infeasible;
    why.solver_infeasible += m.fallback_reasons.solver_infeasible;
    why.iteration_limit += m.fallback_reasons.iteration_limit;
    why.non_finite += m.fallback_reasons.non_finite;
    why.other += m.fallback_reasons.other;
    if (m.friction_event) ++friction_events;
    if (m.hit) {
      ++hits;
      ++(m.friction_event ? friction_hits : controller_hits);
      if (std::isfinite(m.impact_speed_mps)) impact.push_back(m.impact_speed_mps * kKph);
    }
    if (std::isfinite(m.pre_braking_speed_mps)) pre_speed.push_back(m.pre_braking_speed_mps * kKph);
    if (std::isfinite(m.pre_braking_gap_m)) gap.push_back(m.pre_braking_gap_m);
    if (std::isfinite(m.friction_bound)) bound.push_back(m.friction_bound);
    if (std::isfinite(m.rms_jerk_mps3)) rms.push_back(m.rms_jerk_mps3);
    if (std::isfinite(m.p95_abs_jerk_mps3)) p95.push_back(m.p95_abs_jerk_mps3);
    failures += m.solver_failures;
    fallbacks += m.fallback_steps;
  }
  const bool aeb = s.mode == Mode::kAeb;
  const long completed = static_cast<long>(rows.size() - failed_rows.size());
  auto [lo, hi] = WilsonInterval(hits, completed);
  nlohmann::ordered_json j;
  j["name"] = s.name;
  j["label"] = s.label;
  j["scenario_hash"] = ContentHash(s.source_text);
  j["mode"] = aeb ? "aeb" : "acc";
  j["controller"] = s.controller_kind == ControllerKind::kMpc ? "mpc" : "rss_baseline";
  j["solver"] = s.solver;
  j["seed"] = seed;
  j["runs"] = completed;
  j["hits"] = hits;
  j["hit_rate"] = completed == 0 ? 0.0 : static_cast<double>(hits) / completed;
  j["hit_rate_ci95"] = {lo, hi};
  j["risk"] = s.controller.risk;
  j["braking_model"] = std::string(controller::ToString(s.controller.braking_model));
  // Hit attribution (issue 11, sim/run_log.h): friction events are runs whose true friction
  // work over the braking segment fell below the planner's quantile (expected <= risk).
  j["friction_events"] = friction_events;
  j["friction_event_rate"] = completed == 0 ? 0.0 : static_cast<double>(friction_events) / completed;
  j["hits_friction"] = friction_hits;
  j["hits_controller"] = controller_hits;
  j["pre_braking_speed_kph_mean"] = aeb ? NumberOrNull(MeanOf(pre_speed)) : nlohmann::ordered_json(nullptr);
  j["impact_speed_kph_mean"] = aeb ? NumberOrNull(MeanOf(impact)) : nlohmann::ordered_json(nullptr);
  j["friction_bound"] = NumberOrNull(MeanOf(bound));
  j["pre_braking_gap_m_mean"] = aeb ? nlohmann::ordered_json(nullptr) : NumberOrNull(MeanOf(gap));
  j["relative_impact_speed_kph_mean"] = aeb ? nlohmann::ordered_json(nullptr) : NumberOrNull(MeanOf(impact));
  j["rms_jerk_mps3_mean"] = NumberOrNull(MeanOf(rms));
  j["p95_jerk_mps3_mean"] = NumberOrNull(MeanOf(p95));
  j["solver_failures"] = failures;
  j["fallback_steps"] = fallbacks;
  j["fallback_reasons"] = {{"proven_infeasible", why.proven_infeasible},
                           {"solver_infeasible", why.solver_infeasible},
                           {"iteration_limit", why.iteration_limit},
                           {"non_finite", why.non_finite},
                           {"other", why.other}};
  j["runs_failed"] = failed_rows.size();
  nlohmann::ordered_json failed_list = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < failed_rows.size() && k < 100; ++k) {
    failed_list.push_back({{"run_index", failed_rows[k]->run_index},
                           {"seed", failed_rows[k]->seed},
                           {"error", failed_rows[k]->error}});
  }
  j["failed_runs"] = failed_list;  // the first 100
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
  for (const auto& [k, v] : EffectiveParameters(s)) {
    params[k] = nlohmann::ordered_json::parse(v, nullptr, false);
    if (params[k].is_discarded()) params[k] = v;
  }
  j["parameters"] = params;
  return j;
}

McResult RunMonteCarlo(const Scenario& scenario, const McOptions& options,
                       const std::filesystem::path& out_dir) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const int runs = options.runs;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int jobs = std::max(1, std::min(options.jobs > 0 ? options.jobs : cores, runs));
  const gp::FrictionField field(scenario.friction);

  std::vector<RunRow> rows(runs);
  std::unique_ptr<std::atomic<bool>[]> done(new std::atomic<bool>[runs]);
  for (int i = 0; i < runs; ++i) done[i].store(false);
  int resumed = 0;
  const std::filesystem::path partial = out_dir.empty() ? "" : out_dir / "runs.partial.csv";
  const std::string header = CheckpointHeader(scenario, options.seed, runs);
  if (options.resume && !partial.empty() && std::filesystem::exists(partial)) {
    std::ifstream in(partial);
    std::string line;
    std::getline(in, line);
    if (line != header) {
      throw std::invalid_argument(partial.string() + ":1: checkpoint belongs to another batch (scenario, seed or "
                                  "run count differ): '" + line.substr(0, 200) + "', this batch is '" + header +
                                  "'; remove it or rerun without --resume");
    }
    int line_no = 1;
    while (std::getline(in, line)) {
      ++line_no;
      auto row = ParseFullCheckpointLine(line);
      if (!row || row->run_index < 0 || row->run_index >= runs ||
          row->seed != MixSeed(options.seed, row->run_index) || done[row->run_index].load()) {
        throw std::invalid_argument(partial.string() + ":" + std::to_string(line_no) +
                                    ": not a checkpoint row of this batch (format, run index or seed)");
      }
      rows[row->run_index] = *row;
      done[row->run_index].store(true);
      ++resumed;
    }
  }
  if (!partial.empty()) {
    // Temporary files of a writer that was killed mid-write (the checkpoint itself is
    // always whole: it only ever appears by rename).
    std::error_code ec;
    const std::string prefix = partial.filename().string() + ".tmp-";
    for (std::filesystem::directory_iterator it(out_dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().filename().string().rfind(prefix, 0) == 0) std::filesystem::remove(it->path(), ec);
    }
  }

  std::atomic<bool>& interrupted = InterruptFlag();
  interrupted.store(false);
  auto previous_handler = std::signal(SIGINT, OnSigint);

  std::atomic<int> next{0};
  std::atomic<int> completed{resumed};
  std::vector<std::vector<double>> solve_times(jobs);
  std::vector<std::thread> workers;
  std::exception_ptr worker_error;
  std::mutex error_mutex;
  for (int w = 0; w < jobs; ++w) {
    workers.emplace_back([&, w]() {
      try {
        auto loop = std::make_unique<ClosedLoop>(scenario, field);
        RunOptions ro;
        ro.keep_log = false;
        ro.keep_plans = false;
        ro.solve_times_s = &solve_times[w];
        while (!interrupted.load()) {
          int i = next.fetch_add(1);
          if (i >= runs) break;
          if (done[i].load()) continue;
          const std::uint64_t seed = MixSeed(options.seed, i);
          rows[i].run_index = i;
          rows[i].seed = seed;
          try {
            if (options.before_run) options.before_run(i);
            RunLog log = loop->Run(seed, i, ro);
            rows[i].metrics = log.metrics;
            rows[i].status = RunStatus::kOk;
          } catch (const std::exception& e) {
            // One run's fault does not end the batch: record it, start the next run on
            // a fresh runner (the failed one may hold a half-updated state).
            rows[i].metrics = FailedRunMetrics();
            rows[i].status = RunStatus::kFailed;
            rows[i].error = e.what();
            loop = std::make_unique<ClosedLoop>(scenario, field);
          }
          done[i].store(true, std::memory_order_release);
          completed.fetch_add(1);
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!worker_error) worker_error = std::current_exception();
        interrupted.store(true);
      }
    });
  }

  // Completed runs only; a failed run is not checkpointed, so --resume runs it again
  // (deterministically, to the same failure) and its error text needs no escaping here.
  int checkpointed = -1;
  auto write_checkpoint = [&]() {
    if (partial.empty()) return;
    std::string text = header + "\n";
    int n = 0;
    for (int i = 0; i < runs; ++i) {
      if (done[i].load(std::memory_order_acquire)) {
        ++n;
        if (rows[i].status == RunStatus::kOk) text += FullCheckpointLine(rows[i]) + "\n";
      }
    }
    if (n == checkpointed) return;
    WriteFileAtomic(partial, text);
    checkpointed = n;
  };

  const bool tty = options.progress && ::isatty(2);
  auto last_checkpoint = Clock::now();
  double checkpoint_interval_s = options.checkpoint_interval_s;
  while (true) {
    bool all = completed.load() >= runs || interrupted.load();
    if (tty) {
      double el = std::chrono::duration<double>(Clock::now() - start).count();
      int c = completed.load();
      double rate = el > 0 ? (c - resumed) / el : 0.0;
      double eta = rate > 0 ? (runs - c) / rate : 0.0;
      std::fprintf(stderr, "\r%s runs %d/%d  %.1f runs/s  ETA %s   ", options.progress_label.c_str(), c, runs,
                   rate, FormatDuration(eta).c_str());
      std::fflush(stderr);
    }
    if (all) break;
    if (std::chrono::duration<double>(Clock::now() - last_checkpoint).count() >= checkpoint_interval_s) {
      const auto t0 = Clock::now();
      try {
        write_checkpoint();
      } catch (...) {
        // A checkpoint that cannot be written (disk full) stops the batch with the reason.
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!worker_error) worker_error = std::current_exception();
        interrupted.store(true);
        continue;
      }
      last_checkpoint = Clock::now();
      checkpoint_interval_s = std::max(options.checkpoint_interval_s,
                                       20.0 * std::chrono::duration<double>(last_checkpoint - t0).count());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (auto& t : workers) t.join();
  std::signal(SIGINT, previous_handler);
  if (tty) std::fprintf(stderr, "\n");
  if (worker_error) std::rethrow_exception(worker_error);

  McResult result;
  if (interrupted.load()) {
    write_checkpoint();
    result.interrupted = true;
    return result;
  }
  result.rows = std::move(rows);
  result.summary = Summarize(scenario, result.rows, options.seed);
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  std::vector<double> all_times;
  for (auto& v : solve_times) all_times.insert(all_times.end(), v.begin(), v.end());
  nlohmann::ordered_json t;
  t["wall_time_s"] = wall;
  t["runs_per_s"] = wall > 0 ? (runs - resumed) / wall : 0.0;
  t["runs_resumed"] = resumed;
  t["solves"] = all_times.size();
  t["solve_time_ms_median"] = NumberOrNull(Quantile(all_times, 0.5) * 1e3);
  t["solve_time_ms_p95"] = NumberOrNull(Quantile(all_times, 0.95) * 1e3);
  t["solve_time_ms_max"] = NumberOrNull(Quantile(all_times, 1.0) * 1e3);
  t["jobs"] = jobs;
  t["cores"] = cores;
  result.timing = t;
  if (!out_dir.empty()) {
    WriteFileAtomic(out_dir / "runs.csv", RunsCsv(result.rows));
    WriteFileAtomic(out_dir / "summary.json", result.summary.dump(2) + "\n");
    WriteFileAtomic(out_dir / "timing.json", result.timing.dump(2) + "\n");
    std::error_code ec;
    std::filesystem::remove(partial, ec);
  }
  return result;
}

bool RunSweep(const ScenarioSet& set, const McOptions& options, const std::filesystem::path& out_dir,
              const std::string& table_name, nlohmann::ordered_json* table_out) {
  nlohmann::ordered_json table;
  table["name"] = table_name;
  table["title"] = set.base.name;
  table["scenario_file"] = "scenario.toml";
  nlohmann::ordered_json keys = nlohmann::ordered_json::array();
  for (const auto& a : set.axes) keys.push_back(a.key);
  table["sweep_keys"] = keys;
  table["rows"] = nlohmann::ordered_json::array();
  std::string csv =
      "label,runs,hits,hit_rate,hit_rate_ci95_low,hit_rate_ci95_high,risk,pre_braking_speed_kph_mean,"
      "impact_speed_kph_mean,friction_bound,pre_braking_gap_m_mean,relative_impact_speed_kph_mean,"
      "rms_jerk_mps3_mean,p95_jerk_mps3_mean,solver_failures,fallback_steps"
      ",runs_failed,fallback_proven_infeasible,fallback_solver_infeasible,fallback_iteration_limit,"
      "fallback_non_finite,fallback_other\n";
  WriteFileAtomic(out_dir / "scenario.toml", set.base.source_text);
  int index = 0;
  for (const Scenario& s : set.combinations) {
    ++index;
    std::string slug = set.axes.empty() ? "default" : Slug(s.label);
    std::filesystem::path dir = out_dir / slug;
    std::filesystem::create_directories(dir);
    McOptions o = options;
    o.progress_label = "[" + std::to_string(index) + "/" + std::to_string(set.combinations.size()) + "] " +
                       (s.label.empty() ? s.name : s.label);
    McResult r = RunMonteCarlo(s, o, dir);
    if (r.interrupted) return false;
    nlohmann::ordered_json row;
    row["label"] = s.label.empty() ? s.name : s.label;
    row["dir"] = slug;
    nlohmann::ordered_json values = nlohmann::ordered_json::object();
    for (const auto& [k, v] : s.overrides) {
      values[k] = nlohmann::ordered_json::parse(v, nullptr, false);
      if (values[k].is_discarded()) values[k] = v;
    }
    row["values"] = values;
    row["summary"] = r.summary;
    row["timing"] = r.timing;
    table["rows"].push_back(row);
    auto num = [](const nlohmann::ordered_json& v) {
      if (v.is_null()) return std::string();
      if (v.is_number_float()) return Fmt(v.get<double>(), "%.6g");
      return v.dump();
    };
    const auto& sm = r.summary;
    std::string label = row["label"].get<std::string>();
    csv += "\"" + label + "\"," + num(sm["runs"]) + "," + num(sm["hits"]) + "," + num(sm["hit_rate"]) + "," +
           num(sm["hit_rate_ci95"][0]) + "," + num(sm["hit_rate_ci95"][1]) + "," + num(sm["risk"]) + "," +
           num(sm["pre_braking_speed_kph_mean"]) + "," + num(sm["impact_speed_kph_mean"]) + "," +
           num(sm["friction_bound"]) + "," + num(sm["pre_braking_gap_m_mean"]) + "," +
           num(sm["relative_impact_speed_kph_mean"]) + "," + num(sm["rms_jerk_mps3_mean"]) + "," +
           num(sm["p95_jerk_mps3_mean"]) + "," + num(sm["solver_failures"]) + "," + num(sm["fallback_steps"]);
    const auto& why = sm["fallback_reasons"];
    csv += "," + num(sm["runs_failed"]) + "," + num(why["proven_infeasible"]) + "," + num(why["solver_infeasible"]) +
           "," + num(why["iteration_limit"]) + "," + num(why["non_finite"]) + "," + num(why["other"]) + "\n";
  }
  WriteFileAtomic(out_dir / "table.csv", csv);
  WriteFileAtomic(out_dir / "table.json", table.dump(2) + "\n");
  if (table_out) *table_out = table;
  return true;
}

}  // namespace fasp::sim
