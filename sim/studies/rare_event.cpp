// Cross-entropy importance sampling of the truth's innovations (see rare_event.h).
#include "sim/studies/rare_event.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "dist/mpi_context.h"
#include "gp/normal_rng.h"
#include "results/statistics.h"
#include "sim/batch/monte_carlo.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"

namespace fasp::sim {
namespace {

constexpr std::uint64_t kLevelStream = 0x43454C4556454Cull;  // "CELEVEL"

double Dot(std::span<const double> a, std::span<const double> b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

[[noreturn]] void BadOption(const std::string& field, double value, const std::string& range) {
  std::ostringstream m;
  m << "rare-event option " << field << " = " << value << " is out of range " << range;
  throw std::invalid_argument(m.str());
}

}  // namespace

std::vector<std::vector<double>> WorkWindowBasis(const TruthGrid& truth, double from_m, double to_m,
                                                 int windows) {
  if (windows < 1) throw std::invalid_argument("WorkWindowBasis: windows must be >= 1");
  if (!(to_m > from_m)) throw std::invalid_argument("WorkWindowBasis: the stretch is empty");
  if (truth.options.spatially_uniform) return {{1.0}};
  const std::size_t n = truth.innovations() / 2;
  std::vector<std::vector<double>> basis;
  for (int w = 0; w < windows; ++w) {
    const double a = from_m + (to_m - from_m) * w / windows;
    const double b = from_m + (to_m - from_m) * (w + 1) / windows;
    std::vector<double> v = gp::NodeIntegralWeights(truth.start_m, truth.step_m, n, a, b);
    for (double& c : v) c *= gp::kGravity_mps2;
    std::vector<double> d =
        gp::TruthFunctionalGradient(truth.options, truth.start_m, truth.end_m, truth.step_m, v);
    const double norm0 = std::sqrt(Dot(d, d));
    for (const auto& e : basis) {
      const double c = Dot(d, e);
      for (std::size_t i = 0; i < d.size(); ++i) d[i] -= c * e[i];
    }
    const double norm = std::sqrt(Dot(d, d));
    if (!(norm > 1e-6 * norm0)) continue;
    for (double& x : d) x /= norm;
    basis.push_back(std::move(d));
  }
  return basis;
}

std::pair<double, double> CriticalStretch(const Scenario& s) {
  if (s.mode == Mode::kAeb) return {s.aeb.braking_start_m, s.aeb.stop_at_m};
  const double from = s.acc.lead_brake_at_m - s.acc.initial_gap_m;
  const gp::FrictionField prior(s.friction);
  const double mu = std::max(0.05, prior.PriorMean(s.acc.lead_brake_at_m));
  const double stop =
      s.acc.lead_brake_at_m + 0.5 * s.acc.lead_speed_mps * s.acc.lead_speed_mps / (gp::kGravity_mps2 * mu);
  return {from, stop + s.controller.standstill_gap_m};
}

const char* ToString(RareEventMethod method) {
  return method == RareEventMethod::kCrossEntropy ? "ce-is" : "mc";
}

std::optional<RareEventMethod> ParseRareEventMethod(std::string_view text) {
  for (RareEventMethod m : {RareEventMethod::kCrossEntropy, RareEventMethod::kMonteCarlo}) {
    if (text == ToString(m)) return m;
  }
  return std::nullopt;
}

std::vector<std::string> RareEventMethodNames() {
  return {ToString(RareEventMethod::kCrossEntropy), ToString(RareEventMethod::kMonteCarlo)};
}

void RareEventOptions::Validate() const {
  if (runs < 1) BadOption("runs", runs, "[1, inf)");
  if (level_runs < 10) BadOption("level_runs", level_runs, "[10, inf)");
  if (!(elite_fraction > 0.0 && elite_fraction <= 0.5))
    BadOption("elite_fraction", elite_fraction, "(0, 0.5]");
  if (max_levels < 1) BadOption("max_levels", max_levels, "[1, inf)");
  if (windows < 1 || windows > 16) BadOption("windows", windows, "[1, 16]");
  if (!(defensive >= 0.0 && defensive < 1.0)) BadOption("defensive", defensive, "[0, 1)");
}

namespace {

struct Weighted {
  std::vector<double> log_w;
  std::vector<std::vector<double>> projections;
  std::vector<StageSample> samples;  // ok runs only
};

// The stage's ok runs with their weights and projections (the innovations are drawn again
// from the run seeds: O(n) a run, next to a closed loop nothing).
Weighted WeighStage(const InnovationProposal& q, std::size_t count, std::uint64_t stage_seed,
                    const std::vector<StageSample>& samples, int* failed) {
  Weighted out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i].ok) {
      ++*failed;
      continue;
    }
    const std::vector<double> z = q.Draw(count, MixSeed(stage_seed, i));
    out.log_w.push_back(q.LogWeight(z));
    out.projections.push_back(q.Project(z));
    out.samples.push_back(samples[i]);
  }
  return out;
}

// One level: γ = the ρ-quantile of the margins; the elite are the runs at or below it and
// every hit. When at least ρN runs hit, the level is the last (γ = 0 reported) and the elite
// are the hits alone. The shift moves to the elite's weighted mean projection.
CeLevel CrossEntropyStep(const Weighted& stage, double rho, std::size_t dims) {
  CeLevel level;
  level.runs = static_cast<int>(stage.samples.size());
  if (stage.samples.empty()) throw std::runtime_error("rare-event: every run of a level failed");
  std::vector<double> margins;
  for (const StageSample& s : stage.samples) {
    margins.push_back(s.margin_J_per_kg);
    if (s.hit) ++level.hits;
  }
  const std::size_t k =
      std::min(margins.size() - 1, static_cast<std::size_t>(std::floor(rho * margins.size())));
  const bool last = level.hits >= static_cast<int>(std::ceil(rho * static_cast<double>(margins.size())));
  std::nth_element(margins.begin(), margins.begin() + static_cast<std::ptrdiff_t>(k), margins.end());
  level.level_J_per_kg = last ? 0.0 : margins[k];
  std::vector<double> num(dims, 0.0);
  double den = 0.0;
  for (std::size_t i = 0; i < stage.samples.size(); ++i) {
    const StageSample& s = stage.samples[i];
    const bool elite = last ? s.hit : (s.hit || s.margin_J_per_kg <= level.level_J_per_kg);
    if (!elite) continue;
    ++level.elite;
    const double w = std::exp(stage.log_w[i]);
    den += w;
    for (std::size_t d = 0; d < dims; ++d) num[d] += w * stage.projections[i][d];
  }
  level.shift_after.assign(dims, 0.0);
  if (den > 0.0) {
    for (std::size_t d = 0; d < dims; ++d) level.shift_after[d] = num[d] / den;
  }
  return level;
}

}  // namespace

RareEventResult EstimateRareEvent(const RareEventOptions& options, std::size_t innovation_count,
                                  const std::vector<std::vector<double>>& basis,
                                  const StageRunner& run_stage) {
  options.Validate();
  RareEventResult r;
  r.method = options.method;
  InnovationProposal q;
  q.basis = basis;
  q.shift.assign(basis.size(), 0.0);
  if (options.method == RareEventMethod::kCrossEntropy) {
    r.converged = false;
    for (int j = 0; j < options.max_levels; ++j) {
      const std::uint64_t stage_seed = MixSeed(options.seed, kLevelStream + static_cast<std::uint64_t>(j));
      const std::vector<StageSample> samples = run_stage(stage_seed, options.level_runs, q);
      r.runs_total += options.level_runs;
      const Weighted stage = WeighStage(q, innovation_count, stage_seed, samples, &r.runs_failed);
      CeLevel level = CrossEntropyStep(stage, options.elite_fraction, basis.size());
      q.shift = level.shift_after;
      const bool reached = level.hits >= static_cast<int>(std::ceil(options.elite_fraction * level.runs));
      r.levels.push_back(std::move(level));
      if (reached) {
        r.converged = true;
        break;
      }
    }
    q.defensive = options.defensive;
  }
  // The final stage: seed S itself, so that with a zero shift it is fasp mc --seed S.
  const std::vector<StageSample> samples = run_stage(options.seed, options.runs, q);
  r.runs_total += options.runs;
  const Weighted fin = WeighStage(q, innovation_count, options.seed, samples, &r.runs_failed);
  r.runs_final = static_cast<int>(fin.samples.size());
  r.proposal = q;
  std::vector<bool> hit, friction_hit, controller_hit, friction_event;
  for (const StageSample& s : fin.samples) {
    hit.push_back(s.hit);
    friction_hit.push_back(s.hit && s.friction_event);
    controller_hit.push_back(s.hit && !s.friction_event);
    friction_event.push_back(s.friction_event);
  }
  if (q.shifted()) {
    r.hit = results::WeightedProbabilityEstimate(fin.log_w, hit);
    r.friction_hit = results::WeightedProbabilityEstimate(fin.log_w, friction_hit);
    r.controller_hit = results::WeightedProbabilityEstimate(fin.log_w, controller_hit);
    r.friction_event = results::WeightedProbabilityEstimate(fin.log_w, friction_event);
  } else {
    auto count = [](const std::vector<bool>& v) {
      return static_cast<std::int64_t>(std::count(v.begin(), v.end(), true));
    };
    const auto n = static_cast<std::int64_t>(fin.samples.size());
    r.hit = results::BinomialProbabilityEstimate(count(hit), n);
    r.friction_hit = results::BinomialProbabilityEstimate(count(friction_hit), n);
    r.controller_hit = results::BinomialProbabilityEstimate(count(controller_hit), n);
    r.friction_event = results::BinomialProbabilityEstimate(count(friction_event), n);
  }
  return r;
}

namespace {

// The stage's samples as text (rank 0 holds the rows; every rank continues alike).
std::string EncodeSamples(const std::vector<StageSample>& samples) {
  std::string text;
  char buf[64];
  for (const StageSample& s : samples) {
    std::snprintf(buf, sizeof buf, "%d %d %d %.17g\n", s.ok ? 1 : 0, s.hit ? 1 : 0, s.friction_event ? 1 : 0,
                  s.margin_J_per_kg);
    text += buf;
  }
  return text;
}

std::vector<StageSample> DecodeSamples(const std::string& text) {
  std::vector<StageSample> out;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = text.find('\n', at);
    int ok = 0, hit = 0, fe = 0;
    double margin = 0.0;
    if (std::sscanf(text.c_str() + at, "%d %d %d %lf", &ok, &hit, &fe, &margin) != 4) {
      throw std::runtime_error("rare-event: malformed stage message from rank 0");
    }
    out.push_back({ok != 0, hit != 0, fe != 0, margin});
    at = end == std::string::npos ? text.size() : end + 1;
  }
  return out;
}

}  // namespace

RareEventRun RunRareEvent(const Scenario& scenario, const RareEventOptions& options, const McOptions& batch) {
  options.Validate();
  if (scenario.MeasuredTruth()) {
    throw std::invalid_argument(scenario.source_path +
                                ": the truth is measured (truth.profile_csv or "
                                "truth.profiles_dir): the road has no random inputs to importance-sample");
  }
  const TruthGrid truth = TruthGridOf(scenario);
  const std::size_t count = truth.innovations();
  const auto [from_m, to_m] = CriticalStretch(scenario);
  const std::vector<std::vector<double>> basis = WorkWindowBasis(truth, from_m, to_m, options.windows);
  RareEventRun out;
  int levels_run = 0;
  const bool root = dist::IsRoot();
  auto run_stage = [&](std::uint64_t stage_seed, int runs, const InnovationProposal& q) {
    const bool final_stage = stage_seed == options.seed;  // the level seeds are MixSeed(seed, ·)
    const std::string stage = final_stage ? std::string("final") : "level " + std::to_string(levels_run);
    McOptions o = batch;
    o.runs = runs;
    o.seed = stage_seed;
    o.proposal = &q;
    o.reuse = nullptr;
    o.resume = false;
    o.shard_index = 0;
    o.shard_count = 1;
    o.progress_label = (batch.progress_label.empty() ? std::string() : batch.progress_label + " ") + stage;
    McResult r = RunMonteCarlo(scenario, o, {});
    if (r.interrupted) throw RareEventInterrupted("interrupted");
    std::vector<StageSample> samples;
    if (root) {
      for (const RunRow& row : r.rows) {
        StageSample s;
        s.ok = row.status == RunStatus::kOk;
        s.hit = row.metrics.hit;
        s.friction_event = row.metrics.friction_event;
        s.margin_J_per_kg = row.metrics.margin_J_per_kg;
        samples.push_back(s);
        results::RareEventRow csv;
        csv.stage = stage;
        csv.run_index = row.run_index;
        csv.seed = row.seed;
        csv.ok = s.ok;
        csv.hit = s.hit;
        csv.friction_event = s.friction_event;
        csv.margin_J_per_kg = s.margin_J_per_kg;
        csv.log_weight = q.LogWeight(q.Draw(count, row.seed));
        out.rows.push_back(std::move(csv));
      }
    }
    if (dist::Size() > 1)
      samples = DecodeSamples(dist::BroadcastText(root ? EncodeSamples(samples) : std::string()));
    if (!final_stage) ++levels_run;
    return samples;
  };
  out.result = EstimateRareEvent(options, count, basis, run_stage);
  const RareEventResult& r = out.result;
  results::RareEventSummary& s = out.summary;
  s.batch = BatchInfoOf(scenario, options.seed);
  s.method = ToString(options.method);
  s.hit = r.hit;
  s.friction_hit = r.friction_hit;
  s.controller_hit = r.controller_hit;
  s.friction_event = r.friction_event;
  s.runs = r.runs_total;
  s.runs_final = r.runs_final;
  s.runs_failed = r.runs_failed;
  s.converged = r.converged;
  s.windows = static_cast<int>(basis.size());
  s.level_runs = options.method == RareEventMethod::kCrossEntropy ? options.level_runs : 0;
  s.elite_fraction = options.elite_fraction;
  s.defensive = r.proposal.shifted() ? r.proposal.defensive : 0.0;
  s.stretch_m = {from_m, to_m};
  for (const CeLevel& l : r.levels)
    s.levels.push_back({l.level_J_per_kg, l.runs, l.elite, l.hits, l.shift_after});
  s.final_shift = r.proposal.shift;
  return out;
}

}  // namespace fasp::sim
