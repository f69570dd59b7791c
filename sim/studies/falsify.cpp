// The search for the worst road (see falsify.h).
#include "sim/studies/falsify.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <sstream>

#include "sim/run/seeding.h"
#include "sim/studies/rare_event.h"

namespace fasp::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

// Stream tags: the candidates' draws and batches of each method, and the verifications.
constexpr std::uint64_t kTagDraw = 0x4641'4C53'4452'4157ull;    // "FALSDRAW"
constexpr std::uint64_t kTagBatch = 0x4641'4C53'4241'5443ull;   // "FALSBATC"
constexpr std::uint64_t kTagVerify = 0x4641'4C53'5645'5249ull;  // "FALSVERI"

std::uint64_t MethodTag(FalsifyMethod m) {
  return m == FalsifyMethod::kCrossEntropy ? 1 : 2;
}

// SplitMix64 stream; uniforms from the top 53 bits, normals by Box–Muller (both exact
// functions of the seed, independent of the standard library).
class Stream {
 public:
  explicit Stream(std::uint64_t seed) : state_(seed) {}
  double Uniform() {
    state_ += 0x9E3779B97F4A7C15ull;
    return static_cast<double>(SplitMix64(state_) >> 11) * 0x1.0p-53;
  }
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }

 private:
  std::uint64_t state_;
};

// The cross-entropy distribution over the free coordinates.
struct Distribution {
  std::vector<double> mean, std;                 // number coordinates
  std::vector<std::vector<double>> probability;  // choice coordinates
};

Distribution UniformMoments(const FalsifySpace& space) {
  Distribution d;
  const std::size_t n = space.dimensions.size();
  d.mean.assign(n, 0.5);
  d.std.assign(n, 1.0 / std::sqrt(12.0));
  d.probability.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const SpaceDimension& dim = space.dimensions[i];
    if (dim.choice)
      d.probability[i].assign(dim.choices.size(), 1.0 / static_cast<double>(dim.choices.size()));
  }
  return d;
}

double DrawChoice(const std::vector<double>& p, double u) {
  double acc = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    acc += p[k];
    if (u < acc) return static_cast<double>(k);
  }
  return static_cast<double>(p.size() - 1);
}

SpacePoint DrawPoint(const FalsifySpace& space, const Distribution* d, Stream& s) {
  SpacePoint p;
  p.u.assign(space.dimensions.size(), 0.0);
  for (int i : space.Free()) {
    const SpaceDimension& dim = space.dimensions[static_cast<std::size_t>(i)];
    const auto k = static_cast<std::size_t>(i);
    if (dim.choice) {
      const double u = s.Uniform();
      p.u[k] = d ? DrawChoice(d->probability[k], u)
                 : std::min(std::floor(u * static_cast<double>(dim.choices.size())),
                            static_cast<double>(dim.choices.size() - 1));
    } else if (!d) {
      p.u[k] = s.Uniform();
    } else {
      // Truncated to [0, 1] by rejection; a distribution that has all but left the box
      // (tries exhausted) puts the point on its nearest face.
      double x = d->mean[k] + d->std[k] * s.Normal();
      for (int tries = 0; tries < 64 && !(x >= 0.0 && x <= 1.0); ++tries)
        x = d->mean[k] + d->std[k] * s.Normal();
      p.u[k] = std::clamp(x, 0.0, 1.0);
    }
  }
  return p;
}

bool Better(const FalsifyCandidate& a, const FalsifyCandidate& b) {
  return WorseRoad(a.outcome, a.index, b.outcome, b.index);
}

void Update(const FalsifySpace& space, const FalsifyOptions& o,
            const std::vector<const FalsifyCandidate*>& elite, Distribution* d) {
  const double beta = o.smoothing;
  const auto m = static_cast<double>(elite.size());
  for (int i : space.Free()) {
    const auto k = static_cast<std::size_t>(i);
    const SpaceDimension& dim = space.dimensions[k];
    if (dim.choice) {
      std::vector<double> freq(dim.choices.size(), 0.0);
      for (const FalsifyCandidate* c : elite) freq[static_cast<std::size_t>(c->point.u[k])] += 1.0 / m;
      std::vector<double>& p = d->probability[k];
      double total = 0.0;
      for (std::size_t j = 0; j < p.size(); ++j) {
        p[j] = std::max((1.0 - beta) * p[j] + beta * freq[j], o.min_choice_probability);
        total += p[j];
      }
      for (double& x : p) x /= total;
    } else {
      double mean = 0.0;
      for (const FalsifyCandidate* c : elite) mean += c->point.u[k] / m;
      double var = 0.0;
      for (const FalsifyCandidate* c : elite) var += (c->point.u[k] - mean) * (c->point.u[k] - mean) / m;
      d->mean[k] = (1.0 - beta) * d->mean[k] + beta * mean;
      d->std[k] = std::max((1.0 - o.std_smoothing) * d->std[k] + o.std_smoothing * std::sqrt(var), o.min_std);
    }
  }
}

void Require(bool ok, const std::string& field, const std::string& value, const std::string& range) {
  if (!ok) throw std::invalid_argument("falsify: " + field + " = " + value + " must be " + range);
}

std::string Text(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

}  // namespace

const char* ToString(FalsifyMethod m) {
  return m == FalsifyMethod::kCrossEntropy ? "ce" : "random";
}

std::optional<FalsifyMethod> ParseFalsifyMethod(std::string_view t) {
  if (t == "ce") return FalsifyMethod::kCrossEntropy;
  if (t == "random") return FalsifyMethod::kRandom;
  return std::nullopt;
}

std::vector<std::string> FalsifyMethodNames() {
  return {"ce", "random"};
}

void FalsifyOptions::Validate() const {
  Require(runs_per_candidate >= 10 && runs_per_candidate <= 100000, "runs_per_candidate",
          std::to_string(runs_per_candidate), "in [10, 100000]");
  Require(budget_runs >= runs_per_candidate, "budget_runs", std::to_string(budget_runs),
          ">= runs_per_candidate (" + std::to_string(runs_per_candidate) + ")");
  Require(budget_runs <= 1'000'000'000LL, "budget_runs", std::to_string(budget_runs), "<= 1e9");
  Require(population >= 4 && population <= 10000, "population", std::to_string(population), "in [4, 10000]");
  Require(elite_fraction > 0.0 && elite_fraction <= 0.5, "elite_fraction", Text(elite_fraction),
          "in (0, 0.5]");
  Require(smoothing > 0.0 && smoothing <= 1.0, "smoothing", Text(smoothing), "in (0, 1]");
  Require(std_smoothing > 0.0 && std_smoothing <= 1.0, "std_smoothing", Text(std_smoothing), "in (0, 1]");
  Require(min_std > 0.0 && min_std <= 0.5, "min_std", Text(min_std), "in (0, 0.5]");
  Require(min_choice_probability >= 0.0 && min_choice_probability <= 0.5, "min_choice_probability",
          Text(min_choice_probability), "in [0, 0.5]");
}

CandidateOutcome ScoreCandidate(std::span<const double> margins, int failed, double risk, double v0) {
  if (!(risk > 0.0 && risk < 1.0))
    throw std::invalid_argument("ScoreCandidate: risk " + Text(risk) + " not in (0, 1)");
  if (!(v0 > 0.0)) throw std::invalid_argument("ScoreCandidate: initial speed " + Text(v0) + " m/s not > 0");
  CandidateOutcome o;
  o.runs = static_cast<int>(margins.size());
  o.failed = failed;
  o.risk = risk;
  for (double m : margins) o.hits += m <= 0.0 ? 1 : 0;
  if (margins.empty()) return o;
  o.objective = (o.hits + risk) / ((o.runs + 1.0) * risk);
  // k = ⌈α n⌉, guarded against α n landing a rounding error above an integer.
  const double an = risk * static_cast<double>(margins.size());
  const auto k = static_cast<std::size_t>(
      std::clamp(std::ceil(an - 1e-9 * std::max(1.0, an)), 1.0, static_cast<double>(margins.size())));
  std::vector<double> m(margins.begin(), margins.end());
  std::nth_element(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(k - 1), m.end());
  o.robustness = m[k - 1] / (0.5 * v0 * v0);
  return o;
}

bool WorseRoad(const CandidateOutcome& a, int ai, const CandidateOutcome& b, int bi) {
  if (a.objective != b.objective) return a.objective > b.objective;
  const double x = std::isnan(a.robustness) ? kInf : a.robustness;
  const double y = std::isnan(b.robustness) ? kInf : b.robustness;
  if (x != y) return x < y;
  if (std::isnan(a.robustness) != std::isnan(b.robustness)) return std::isnan(b.robustness);
  return ai < bi;
}

results::FalsifySearchSummary FalsifySearch::Summary() const {
  results::FalsifySearchSummary s;
  s.method = ToString(method);
  s.candidates = static_cast<int>(candidates.size());
  s.iterations = iterations;
  s.runs = candidates.empty() ? 0 : candidates.back().runs_spent;
  const FalsifyCandidate* best = nullptr;
  for (const FalsifyCandidate& c : candidates) {
    if (!best || Better(c, *best)) best = &c;
    if (c.outcome.hits > c.outcome.risk * c.outcome.runs) {
      ++s.exceedances;
      if (!s.runs_to_first_exceedance) s.runs_to_first_exceedance = c.runs_spent;
    }
  }
  if (best) {
    s.best_candidate = best->index;
    s.best_objective = best->outcome.objective;
    s.runs_to_best = best->runs_spent;
  }
  return s;
}

FalsifySearch RunFalsifySearch(const FalsifySpace& space, FalsifyMethod method, const FalsifyOptions& o,
                               const CandidateEvaluator& evaluate) {
  o.Validate();
  if (space.Free().empty()) throw std::invalid_argument("falsify: the space varies nothing");
  FalsifySearch out;
  out.method = method;
  const int total = o.candidates();
  const std::uint64_t draw_seed = MixSeed(MixSeed(o.seed, kTagDraw), MethodTag(method));
  const std::uint64_t batch_seed = MixSeed(MixSeed(o.seed, kTagBatch), MethodTag(method));
  const bool ce = method == FalsifyMethod::kCrossEntropy;
  Distribution dist = UniformMoments(space);
  long long spent = 0;
  for (int iteration = 0, index = 0; index < total; ++iteration) {
    Stream s(MixSeed(draw_seed, static_cast<std::uint64_t>(iteration)));
    const int n = std::min(o.population, total - index);
    const std::size_t first = out.candidates.size();
    for (int j = 0; j < n; ++j, ++index) {
      FalsifyCandidate c;
      c.index = index;
      c.iteration = iteration;
      c.point = DrawPoint(space, ce && iteration > 0 ? &dist : nullptr, s);
      c.road = DecodePoint(space, c.point);
      c.batch_seed = MixSeed(batch_seed, static_cast<std::uint64_t>(index));
      c.outcome = evaluate(c.road, c.batch_seed, o.runs_per_candidate);
      spent += o.runs_per_candidate;
      c.runs_spent = spent;
      out.candidates.push_back(std::move(c));
    }
    out.iterations = iteration + 1;
    if (!ce) continue;
    std::vector<const FalsifyCandidate*> ranked;
    for (std::size_t k = first; k < out.candidates.size(); ++k) ranked.push_back(&out.candidates[k]);
    std::sort(ranked.begin(), ranked.end(), [](const auto* a, const auto* b) { return Better(*a, *b); });
    const auto share =
        static_cast<std::size_t>(std::ceil(o.elite_fraction * static_cast<double>(ranked.size())));
    ranked.resize(std::min(ranked.size(), std::max<std::size_t>(2, share)));
    Update(space, o, ranked, &dist);
  }
  return out;
}

std::vector<FalsifyPick> WorstCandidates(const std::vector<FalsifySearch>& searches, int top) {
  std::vector<FalsifyPick> all;
  for (const FalsifySearch& s : searches) {
    for (const FalsifyCandidate& c : s.candidates) all.push_back({&s, &c});
  }
  std::stable_sort(all.begin(), all.end(), [](const FalsifyPick& a, const FalsifyPick& b) {
    return WorseRoad(a.candidate->outcome, 0, b.candidate->outcome, 0);
  });
  std::vector<FalsifyPick> out;
  std::set<std::string> seen;
  for (const FalsifyPick& p : all) {
    if (static_cast<int>(out.size()) >= top) break;
    if (seen.insert(FalsifyRoadToml(p.candidate->road, "road", "")).second) out.push_back(p);
  }
  return out;
}

std::string FalsifyRoadToml(const FalsifyRoad& road, const std::string& stem, const std::string& header,
                            int runs, std::uint64_t seed) {
  std::string text = RoadScenarioToml(BuildFalsifyRoad(road, stem), header);
  if (runs > 0)
    text += "\n[monte_carlo]\nruns = " + std::to_string(runs) + "\nseed = " + std::to_string(seed) + "\n";
  return text;
}

Scenario FalsifyScenario(const FalsifyRoad& road, const std::string& stem, const FalsifyRunOptions& options) {
  const std::string text = FalsifyRoadToml(road, stem, "# fasp falsify candidate\n");
  Scenario sc = ParseScenario(text, (options.road_folder / (stem + ".toml")).string(), options.read).base;
  if (options.test_optimism) {
    const double factor = options.test_optimism(road);
    if (!(factor >= 1.0 && std::isfinite(factor))) {
      throw std::invalid_argument("falsify: test optimism factor " + Text(factor) +
                                  " must be >= 1 and finite");
    }
    sc.truth_envelope.lower = sc.friction.envelope.lower;
    sc.truth_envelope.upper = sc.friction.envelope.upper;
    sc.friction.envelope.lower *= factor;
    sc.friction.envelope.upper *= factor;
  }
  if (options.test_braking_model) sc.controller.braking_model = *options.test_braking_model;
  return sc;
}

namespace {

McResult RunBatch(const Scenario& sc, std::uint64_t seed, int runs, const McOptions& batch) {
  McOptions o = batch;
  o.runs = runs;
  o.seed = seed;
  o.resume = false;
  o.reuse = nullptr;
  o.proposal = nullptr;
  o.shard_index = 0;
  o.shard_count = 1;
  McResult r = RunMonteCarlo(sc, o, {});
  if (r.interrupted) throw FalsifyInterrupted("interrupted");
  return r;
}

}  // namespace

CandidateEvaluator ClosedLoopEvaluator(const FalsifyRunOptions& options) {
  return [options](const FalsifyRoad& road, std::uint64_t seed, int runs) {
    const Scenario sc = FalsifyScenario(road, "candidate", options);
    const McResult r = RunBatch(sc, seed, runs, options.batch);
    std::vector<double> margins;
    int failed = 0;
    for (const RunRow& row : r.rows) {
      if (row.status == RunStatus::kOk) {
        margins.push_back(row.metrics.margin_J_per_kg);
      } else {
        ++failed;
      }
    }
    return ScoreCandidate(margins, failed, road.risk, sc.initial_speed_mps);
  };
}

std::uint64_t VerificationSeed(std::uint64_t seed, int rank) {
  // 31 bits: a scenario file's monte_carlo.seed is at most 2^31 − 1.
  return MixSeed(MixSeed(seed, kTagVerify), static_cast<std::uint64_t>(rank)) >> 33;
}

results::FalsifyVerification VerifyHitRate(const FalsifyRoad& road, const std::string& stem, int runs,
                                           std::uint64_t seed, const FalsifyRunOptions& options) {
  if (runs < 1) throw std::invalid_argument("falsify: verify runs " + std::to_string(runs) + " must be >= 1");
  const Scenario sc = FalsifyScenario(road, stem, options);
  results::FalsifyVerification v;
  v.runs = runs;
  v.seed = seed;
  v.risk = road.risk;
  if (road.risk * runs >= 10.0) {
    v.method = "mc";
    const McResult r = RunBatch(sc, seed, runs, options.batch);
    std::int64_t hits = 0, ok = 0;
    for (const RunRow& row : r.rows) {
      if (row.status != RunStatus::kOk) continue;
      ++ok;
      hits += row.metrics.hit ? 1 : 0;
    }
    if (ok > 0) {
      v.hit = results::BinomialProbabilityEstimate(hits, ok);
    } else {
      v.hit.hi = 1.0;  // every run failed: nothing is known
    }
  } else {
    v.method = ToString(RareEventMethod::kCrossEntropy);
    RareEventOptions ro;
    ro.runs = runs;
    ro.level_runs = std::max(10, runs / 2);
    ro.seed = seed;
    try {
      v.hit = RunRareEvent(sc, ro, options.batch).summary.hit;
    } catch (const RareEventInterrupted&) {
      throw FalsifyInterrupted("interrupted");
    }
  }
  v.verdict = results::FalsifyVerdict(v.hit, v.risk);
  return v;
}

}  // namespace fasp::sim
