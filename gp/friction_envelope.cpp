// Perception-derived friction envelopes with sigmoid steps (paper §V-A), their prior
// mean midpoint (8), half-width (9), the closed-form integral of the mean used by the
// friction-work mean (22), and validation of the envelope fields.
#include "gp/friction_envelope.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fasp::gp {

double SigmoidStep(double s_m, double at_m, double width_m) {
  if (width_m == 0.0) return s_m >= at_m ? 1.0 : 0.0;
  // 1 / (1 + exp(x)), x = −(s − at)/w. Far before the centre exp overflows to inf and the
  // quotient is 0, which is the limit. The two tails are answered without the exp (most of
  // this function's cost; it runs per node and per grid point of every control update),
  // with the formula's own bits: for x < −40, exp(x) < 4.3e-18 < 2^-53, so 1 + exp(x)
  // rounds to 1 and the quotient is 1.0; for x > 710 (> ln DBL_MAX) exp(x) is inf and the
  // quotient 0.0. NaN falls through to the formula.
  const double x = -(s_m - at_m) / width_m;
  if (x < -40.0) return 1.0;
  if (x > 710.0) return 0.0;
  // The value is a function of x alone (±0 give the same), and the planner asks for the
  // same x twice in a row: the prior mean m(s) and the amplitude a(s) of a bound (37)/(38)
  // both step at an envelope step. The calling thread's last argument and value are kept
  // (as NormalQuantile does), so the second asks no exp.
  thread_local double last_x = std::numeric_limits<double>::quiet_NaN();
  thread_local double last_value = 0.0;
  if (x == last_x) return last_value;
  last_value = 1.0 / (1.0 + std::exp(x));
  last_x = x;
  return last_value;
}

double SigmoidStepIntegral(double from_m, double to_m, double at_m, double width_m) {
  if (!(to_m > from_m)) return 0.0;
  // Linear part max(x, 0) integrates exactly to the length beyond the centre.
  const double linear = std::max(to_m - at_m, 0.0) - std::max(from_m - at_m, 0.0);
  if (width_m == 0.0) return linear;
  // softplus(x) = max(x, 0) + log1p(exp(−|x|)); the log1p parts are bounded by ln 2.
  const double xa = (from_m - at_m) / width_m;
  const double xb = (to_m - at_m) / width_m;
  return linear + width_m * (std::log1p(std::exp(-std::fabs(xb))) - std::log1p(std::exp(-std::fabs(xa))));
}

double FrictionEnvelope::Lower(double s_m) const {
  double value = lower;
  double previous = lower;
  for (const EnvelopeStep& step : steps) {
    value += (step.lower - previous) * SigmoidStep(s_m, step.at_m, step.width_m);
    previous = step.lower;
  }
  return value;
}

double FrictionEnvelope::Upper(double s_m) const {
  double value = upper;
  double previous = upper;
  for (const EnvelopeStep& step : steps) {
    value += (step.upper - previous) * SigmoidStep(s_m, step.at_m, step.width_m);
    previous = step.upper;
  }
  return value;
}

double FrictionEnvelope::MidIntegral(double from_m, double to_m) const {
  if (!(to_m > from_m)) return 0.0;
  double previous = 0.5 * (lower + upper);
  double value = previous * (to_m - from_m);
  for (const EnvelopeStep& step : steps) {
    const double mid = 0.5 * (step.lower + step.upper);
    if (mid != previous) {
      value += (mid - previous) * SigmoidStepIntegral(from_m, to_m, step.at_m, step.width_m);
    }
    previous = mid;
  }
  return value;
}

namespace {

[[noreturn]] void Fail(const std::string& message) {
  throw std::invalid_argument(message);
}

void CheckBounds(const std::string& prefix, double lo, double hi) {
  if (!std::isfinite(lo) || !(lo > 0.0)) {
    std::ostringstream m;
    m << prefix << "lower = " << lo << " must be finite and > 0";
    Fail(m.str());
  }
  if (!std::isfinite(hi)) {
    std::ostringstream m;
    m << prefix << "upper = " << hi << " must be finite";
    Fail(m.str());
  }
  if (!(lo <= hi)) {
    std::ostringstream m;
    m << prefix << "lower must be <= " << prefix << "upper (" << lo << " > " << hi << ")";
    Fail(m.str());
  }
}

}  // namespace

void FrictionEnvelope::Validate() const {
  CheckBounds("", lower, upper);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const EnvelopeStep& step = steps[k];
    const std::string name = "steps[" + std::to_string(k) + "].";
    if (!std::isfinite(step.at_m)) {
      std::ostringstream m;
      m << name << "at_m = " << step.at_m << " must be finite";
      Fail(m.str());
    }
    if (!std::isfinite(step.width_m) || !(step.width_m >= 0.0)) {
      std::ostringstream m;
      m << name << "width_m = " << step.width_m << " must be finite and >= 0";
      Fail(m.str());
    }
    CheckBounds(name, step.lower, step.upper);
    if (k > 0 && !(step.at_m > steps[k - 1].at_m)) {
      std::ostringstream m;
      m << name << "at_m must be greater than steps[" << k - 1 << "].at_m (" << step.at_m
        << " <= " << steps[k - 1].at_m << ")";
      Fail(m.str());
    }
  }
}

}  // namespace fasp::gp
