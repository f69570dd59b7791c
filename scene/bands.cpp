// Bands and curves on a grid (see bands.h).
#include "scene/bands.h"

#include <stdexcept>
#include <string>

#include "gp/normal.h"

namespace fasp::scene {

std::vector<double> Linspace(double a, double b, int n) {
  if (n < 2) throw std::invalid_argument("Linspace: n = " + std::to_string(n) + "; need >= 2");
  std::vector<double> v(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = a + (b - a) * i / (n - 1);
  return v;
}

Band EnvelopeBand(const gp::FrictionEnvelope& envelope, const std::vector<double>& s, BandKind kind) {
  Band b;
  b.kind = kind;
  b.x = s;
  b.lower.reserve(s.size());
  b.upper.reserve(s.size());
  for (double x : s) {
    b.lower.push_back(envelope.Lower(x));
    b.upper.push_back(envelope.Upper(x));
  }
  return b;
}

Band PosteriorBand(const gp::PlanningPosterior& posterior, const std::vector<double>& s, double level,
                   Polyline* mean) {
  if (!(level > 0.0 && level < 1.0)) {
    throw std::invalid_argument("PosteriorBand: level = " + std::to_string(level) + "; allowed (0, 1)");
  }
  const double z = gp::NormalQuantile(0.5 * (1.0 + level));
  Band b;
  b.kind = BandKind::kPosterior;
  b.level = level;
  b.x = s;
  if (mean) *mean = Polyline{s, {}};
  for (double x : s) {
    const double m = posterior.Mean(x), sd = posterior.Std(x);
    b.lower.push_back(m - z * sd);
    b.upper.push_back(m + z * sd);
    if (mean) mean->y.push_back(m);
  }
  return b;
}

Band PosteriorBoundsBand(const gp::PlanningPosterior& posterior, const std::vector<double>& s, double risk) {
  Band b;
  b.kind = BandKind::kPosteriorBounds;
  b.level = risk;
  b.x = s;
  for (double x : s) {
    b.lower.push_back(posterior.Lower(x, risk));
    b.upper.push_back(posterior.Upper(x, risk));
  }
  return b;
}

Polyline TrueFriction(const gp::FrictionProfile& truth, const std::vector<double>& s) {
  Polyline p{s, {}};
  p.y.reserve(s.size());
  for (double x : s) p.y.push_back(truth.mu.empty() ? kNaN : truth.At(x));
  return p;
}

}  // namespace fasp::scene
