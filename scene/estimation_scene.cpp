// The closed-loop estimation figure's scene (see builders.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "scene/builders.h"
#include "sim/studies/estimation_study.h"

namespace fasp::scene {

EstimationScene BuildEstimationScene(const sim::RunLog& log, const sim::Scenario& scenario, int count,
                                     double from_m, double to_m, std::string title) {
  if (log.samples.empty()) throw std::invalid_argument("BuildEstimationScene: the log has no plant samples");
  EstimationScene out;
  out.title = std::move(title);
  out.x = {from_m, to_m};
  double lo = 1e9, hi = -1e9;
  for (const sim::BandSnapshot& b : sim::PosteriorSnapshots(scenario, log, count, from_m, to_m)) {
    EstimationPanel p;
    p.time_s = b.time_s;
    p.ego_m = b.ego_m;
    p.observation_count = static_cast<int>(b.observations.size());
    p.prior = Band{BandKind::kPriorBounds, scenario.controller.risk, b.s_m, b.prior_lower, b.prior_upper};
    p.posterior = Band{BandKind::kPosteriorBounds, scenario.controller.risk, b.s_m, b.posterior_lower,
                       b.posterior_upper};
    p.posterior_mean = {b.s_m, b.posterior_mean};
    p.truth.x = b.s_m;
    for (double s : b.s_m) p.truth.y.push_back(log.true_friction.mu.empty() ? kNaN : log.true_friction.At(s));
    for (const sim::ObservationRecord& o : b.observations) {
      if (o.at_m < from_m || o.at_m > to_m) continue;
      Markers& m = o.source == "abs" ? p.abs : (o.source == "slip_slope" ? p.slip_slope : p.reports);
      m.x.push_back(o.at_m);
      m.y.push_back(o.mu);
      m.lower.push_back(o.mu - 2.0 * o.noise_std);
      m.upper.push_back(o.mu + 2.0 * o.noise_std);
    }
    for (const auto* v : {&b.prior_lower, &b.posterior_lower})
      for (double x : *v) lo = std::min(lo, x);
    for (const auto* v : {&b.prior_upper, &b.posterior_upper})
      for (double x : *v) hi = std::max(hi, x);
    for (double x : p.truth.y) {
      if (std::isfinite(x)) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
    out.panels.push_back(std::move(p));
  }
  out.y = {std::max(0.0, lo - 0.05), hi + 0.05};
  return out;
}

}  // namespace fasp::scene
