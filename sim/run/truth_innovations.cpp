#include "sim/run/truth_innovations.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "gp/normal_rng.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"

namespace fasp::sim {
namespace {

constexpr std::uint64_t kMixtureStream = 0x4D4958545552ull;  // "MIXTURE"

double ProposalDot(std::span<const double> a, std::span<const double> b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// log(exp(a) + exp(b)) without overflow.
double ProposalLogAddExp(double a, double b) {
  const double m = std::max(a, b);
  if (m == -INFINITY) return m;
  return m + std::log(std::exp(a - m) + std::exp(b - m));
}

}  // namespace

bool InnovationProposal::shifted() const {
  return std::any_of(shift.begin(), shift.end(), [](double t) { return t != 0.0; });
}

std::vector<double> InnovationProposal::Draw(std::size_t count, std::uint64_t run_seed) const {
  std::vector<double> z = gp::DrawInnovations(count, run_seed);
  if (!shifted()) return z;
  if (defensive > 0.0) {
    gp::NormalRng pick(MixSeed(run_seed, kMixtureStream));
    if (pick.Uniform() < defensive) return z;
  }
  for (std::size_t k = 0; k < basis.size(); ++k) {
    for (std::size_t i = 0; i < z.size(); ++i) z[i] += shift[k] * basis[k][i];
  }
  return z;
}

std::vector<double> InnovationProposal::Project(std::span<const double> z) const {
  std::vector<double> p(basis.size());
  for (std::size_t k = 0; k < basis.size(); ++k) p[k] = ProposalDot(basis[k], z);
  return p;
}

double InnovationProposal::LogWeight(std::span<const double> z) const {
  if (!shifted()) return 0.0;
  // N(z; Dt, I) / N(z; 0, I) = exp(tᵀDᵀz − |t|²/2) for orthonormal D.
  const std::vector<double> p = Project(z);
  const double log_ratio = ProposalDot(shift, p) - 0.5 * ProposalDot(shift, shift);
  if (defensive <= 0.0) return -log_ratio;
  return -ProposalLogAddExp(std::log(defensive), std::log1p(-defensive) + log_ratio);
}

std::size_t TruthGrid::innovations() const {
  return gp::TruthInnovationCount(options, start_m, end_m, step_m);
}

gp::FrictionProfile TruthGrid::Realise(std::span<const double> z) const {
  return gp::TrueFrictionFromInnovations(options, start_m, end_m, step_m, z);
}

TruthGrid TruthGridOf(const Scenario& scenario) {
  TruthGrid t;
  t.options = scenario.friction;
  if (scenario.TruthDiffersFromPrior()) {
    t.options.envelope.lower = scenario.truth_envelope.lower;
    t.options.envelope.upper = scenario.truth_envelope.upper;
    t.options.observations.clear();
  }
  t.start_m = scenario.initial_position_m - 10.0;
  t.end_m = scenario.initial_position_m + scenario.sim.road_length_m;
  t.step_m = scenario.sim.friction_grid_step_m;
  return t;
}

TruthGrid TruthGridOf(const Scenario& scenario, int true_class) {
  TruthGrid t = TruthGridOf(scenario);
  if (true_class == 0) return t;
  if (true_class < 0 || true_class > static_cast<int>(scenario.alternatives.size())) {
    throw std::invalid_argument("TruthGridOf: no class " + std::to_string(true_class));
  }
  const FrictionAlternative& a = scenario.alternatives[static_cast<std::size_t>(true_class - 1)];
  t.options.envelope = gp::FrictionEnvelope{};
  t.options.envelope.lower = a.lower;
  t.options.envelope.upper = a.upper;
  t.options.observations.clear();
  return t;
}

int TrueClassOf(const Scenario& scenario, std::uint64_t run_seed) {
  if (!scenario.HasLiveAlternatives()) return 0;
  const std::uint64_t bits = SplitMix64(MixSeed(run_seed, 0x434C415353ull));  // "CLASS"
  const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;
  double cumulative = scenario.StatedProbability();
  if (u < cumulative) return 0;
  for (std::size_t i = 0; i < scenario.alternatives.size(); ++i) {
    cumulative += scenario.alternatives[i].probability;
    if (u < cumulative && scenario.alternatives[i].probability > 0.0) return static_cast<int>(i) + 1;
  }
  // Rounding left u at or above the last sum: the last alternative of nonzero probability.
  for (std::size_t i = scenario.alternatives.size(); i-- > 0;) {
    if (scenario.alternatives[i].probability > 0.0) return static_cast<int>(i) + 1;
  }
  return 0;
}

}  // namespace fasp::sim
