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
#include "results/atomic_file.h"
#include "results/statistics.h"
#include "sim/closed_loop.h"
#include "sim/seeding.h"

namespace fasp::sim {
namespace {


void OnSigint(int) { InterruptFlag().store(true); }

// First line of runs.partial.csv: which batch the rows belong to.
std::string CheckpointHeader(const Scenario& s, std::uint64_t seed, int runs) {
  return "checkpoint v2,scenario_hash=" + ContentHash(s.source_text) + ",seed=" + std::to_string(seed) +
         ",runs=" + std::to_string(runs);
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

std::atomic<bool>& InterruptFlag() {
  static std::atomic<bool> flag{false};
  return flag;
}

results::BatchInfo BatchInfoOf(const Scenario& s, std::uint64_t seed) {
  results::BatchInfo b;
  b.name = s.name;
  b.label = s.label;
  b.scenario_hash = ContentHash(s.source_text);
  b.mode = s.mode == Mode::kAeb ? results::Mode::kAeb : results::Mode::kAcc;
  b.controller = s.controller_kind == ControllerKind::kMpc ? results::ControllerKind::kMpc
                                                           : results::ControllerKind::kRssBaseline;
  b.solver = s.solver;
  b.seed = seed;
  b.risk = s.controller.risk;
  b.braking_model = std::string(controller::ToString(s.controller.braking_model));
  b.parameters = EffectiveParameters(s);
  return b;
}

results::McSummary Summarize(const Scenario& s, const std::vector<RunRow>& rows, std::uint64_t seed) {
  return results::Summarize(BatchInfoOf(s, seed), rows);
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
      auto row = results::ParseCheckpointLine(line);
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
    results::RemoveStaleTemporaries(partial);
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
            rows[i].metrics = results::FailedRunMetrics();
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
        if (rows[i].status == RunStatus::kOk) text += results::CheckpointLine(rows[i]) + "\n";
      }
    }
    if (n == checkpointed) return;
    results::WriteFileAtomic(partial, text);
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
  results::McTiming& t = result.timing;
  t.wall_time_s = wall;
  t.runs_per_s = wall > 0 ? (runs - resumed) / wall : 0.0;
  t.runs_resumed = resumed;
  t.solves = static_cast<std::int64_t>(all_times.size());
  auto ms = [](double v) { return std::isfinite(v) ? std::optional<double>(v * 1e3) : std::nullopt; };
  t.solve_time_ms_median = ms(results::Quantile(all_times, 0.5));
  t.solve_time_ms_p95 = ms(results::Quantile(all_times, 0.95));
  t.solve_time_ms_max = ms(results::Quantile(all_times, 1.0));
  t.jobs = jobs;
  t.cores = cores;
  if (!out_dir.empty()) {
    results::WriteFileAtomic(out_dir / "runs.csv", results::RunsCsv(result.rows));
    results::WriteFileAtomic(out_dir / "summary.json", results::ToJson(result.summary).dump(2) + "\n");
    results::WriteFileAtomic(out_dir / "timing.json", results::ToJson(result.timing).dump(2) + "\n");
    std::error_code ec;
    std::filesystem::remove(partial, ec);
  }
  return result;
}

bool RunSweep(const ScenarioSet& set, const McOptions& options, const std::filesystem::path& out_dir,
              const std::string& table_name, results::SweepTable* table_out, results::SweepTiming* timing_out) {
  results::SweepTable table;
  table.name = table_name;
  table.title = set.base.name;
  table.scenario_file = "scenario.toml";
  for (const auto& a : set.axes) table.sweep_keys.push_back(a.key);
  results::SweepTiming timing;
  timing.name = table_name;
  results::WriteFileAtomic(out_dir / "scenario.toml", set.base.source_text);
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
    results::SweepRow row;
    row.label = s.label.empty() ? s.name : s.label;
    row.dir = slug;
    for (const auto& [k, v] : s.overrides) {
      nlohmann::ordered_json value = nlohmann::ordered_json::parse(v, nullptr, false);
      if (value.is_discarded()) value = v;
      row.values[k] = std::move(value);
    }
    row.summary = std::move(r.summary);
    timing.rows.push_back({row.label, row.dir, r.timing});
    table.rows.push_back(std::move(row));
  }
  results::WriteFileAtomic(out_dir / "table.csv", results::TableCsv(table));
  results::WriteFileAtomic(out_dir / "table.json", results::ToJson(table).dump(2) + "\n");
  results::WriteFileAtomic(out_dir / "table_timing.json", results::ToJson(timing).dump(2) + "\n");
  if (table_out) *table_out = std::move(table);
  if (timing_out) *timing_out = std::move(timing);
  return true;
}

}  // namespace fasp::sim
