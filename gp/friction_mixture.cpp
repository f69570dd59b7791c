// Mixtures of normals for the class-mixture planner (gp/friction_mixture.h).
#include "gp/friction_mixture.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "gp/normal.h"

namespace fasp::gp {
namespace {

constexpr double kInvSqrt2Pi = 0.3989422804014327;

double CheckedTotal(std::span<const MixtureComponent> c) {
  double total = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (!(c[k].weight >= 0.0) || !std::isfinite(c[k].weight) || !(c[k].std >= 0.0) ||
        !std::isfinite(c[k].mean)) {
      std::ostringstream os;
      os << "mixture component " << k << ": weight = " << c[k].weight << ", mean = " << c[k].mean
         << ", std = " << c[k].std << " (weight >= 0 and finite, std >= 0, mean finite)";
      throw std::invalid_argument(os.str());
    }
    total += c[k].weight;
  }
  if (!(total > 0.0)) throw std::invalid_argument("mixture weights sum to 0");
  return total;
}

double ComponentCdf(const MixtureComponent& c, double x) {
  if (c.std == 0.0) return x >= c.mean ? 1.0 : 0.0;
  return NormalCdf((x - c.mean) / c.std);
}

// Unnormalised CDF and density.
void CdfAndDensity(std::span<const MixtureComponent> c, double x, double* cdf, double* density) {
  double f = 0.0, d = 0.0;
  for (const MixtureComponent& k : c) {
    if (k.weight == 0.0) continue;
    f += k.weight * ComponentCdf(k, x);
    if (k.std > 0.0) {
      const double u = (x - k.mean) / k.std;
      d += k.weight * kInvSqrt2Pi * std::exp(-0.5 * u * u) / k.std;
    }
  }
  *cdf = f;
  *density = d;
}

}  // namespace

double MixtureCdf(std::span<const MixtureComponent> components, double x) {
  const double total = CheckedTotal(components);
  double f = 0.0, d = 0.0;
  CdfAndDensity(components, x, &f, &d);
  return f / total;
}

double MixtureMean(std::span<const MixtureComponent> components) {
  const double total = CheckedTotal(components);
  double m = 0.0;
  for (const MixtureComponent& k : components) m += k.weight * k.mean;
  return m / total;
}

double MixtureQuantile(std::span<const MixtureComponent> components, double p, double tolerance) {
  if (!(p > 0.0 && p < 1.0)) {
    std::ostringstream os;
    os << "MixtureQuantile: p = " << p << " must be in (0, 1)";
    throw std::invalid_argument(os.str());
  }
  if (!(tolerance > 0.0)) throw std::invalid_argument("MixtureQuantile: tolerance must be > 0");
  const double total = CheckedTotal(components);
  const double z = NormalQuantile(p);
  // Each component's own p-quantile: at the smallest every component's CDF is <= p, at the
  // largest >= p, so the mixture's quantile lies between them.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  int active = 0;
  const MixtureComponent* only = nullptr;
  for (const MixtureComponent& k : components) {
    if (k.weight == 0.0) continue;
    ++active;
    only = &k;
    const double q = k.mean + z * k.std;
    lo = std::min(lo, q);
    hi = std::max(hi, q);
  }
  if (active == 1) return only->mean + z * only->std;
  const double target = p * total;
  double f = 0.0, d = 0.0;
  CdfAndDensity(components, lo, &f, &d);
  if (f > target) {
    // Point masses at lo: the CDF jumps over p there; the largest x below the jump.
    return lo - tolerance;
  }
  if (hi - lo <= tolerance) return lo;
  double x = 0.5 * (lo + hi);
  for (int iteration = 0; iteration < 200 && hi - lo > tolerance; ++iteration) {
    CdfAndDensity(components, x, &f, &d);
    if (f <= target) {
      lo = x;
    } else {
      hi = x;
    }
    double next = d > 0.0 ? x - (f - target) / d : 0.5 * (lo + hi);
    // A Newton step that leaves the bracket, or one that lands on its end, is replaced by
    // bisection; a step within the tolerance of the root is pushed across it so that the
    // bracket closes from both sides.
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next - lo < 0.5 * tolerance) next = std::min(lo + 0.5 * tolerance, 0.5 * (lo + hi));
    if (hi - next < 0.5 * tolerance) next = std::max(hi - 0.5 * tolerance, 0.5 * (lo + hi));
    x = next;
  }
  return lo;
}

std::vector<double> ClassPosterior(std::span<const double> prior, std::span<const double> log_likelihood) {
  if (prior.size() != log_likelihood.size()) throw std::invalid_argument("ClassPosterior: sizes differ");
  double best = -std::numeric_limits<double>::infinity();
  double total_prior = 0.0;
  for (std::size_t k = 0; k < prior.size(); ++k) {
    if (!(prior[k] >= 0.0) || std::isnan(log_likelihood[k])) {
      std::ostringstream os;
      os << "ClassPosterior: class " << k << ": prior = " << prior[k]
         << ", log_likelihood = " << log_likelihood[k] << " (prior >= 0, log-likelihood not NaN)";
      throw std::invalid_argument(os.str());
    }
    total_prior += prior[k];
    if (prior[k] > 0.0) best = std::max(best, log_likelihood[k]);
  }
  if (!(total_prior > 0.0)) throw std::invalid_argument("ClassPosterior: priors sum to 0");
  std::vector<double> post(prior.size(), 0.0);
  if (!std::isfinite(best)) {
    // Every class of positive prior has likelihood 0 (or +inf): keep the prior.
    for (std::size_t k = 0; k < prior.size(); ++k) post[k] = prior[k] / total_prior;
    return post;
  }
  double total = 0.0;
  for (std::size_t k = 0; k < prior.size(); ++k) {
    if (prior[k] > 0.0) post[k] = prior[k] * std::exp(log_likelihood[k] - best);
    total += post[k];
  }
  for (double& v : post) v /= total;
  return post;
}

}  // namespace fasp::gp
