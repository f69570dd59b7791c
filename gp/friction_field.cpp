// The GP friction field (paper §V, §VI): prior mean (8), half-width (9), amplitude (10),
// camera confidence (11)-(12), Matérn-3/2 kernel (14)-(15) (k0 ≡ 1 when spatially
// uniform, §IX), posterior (16) by GP regression on noisy point observations, bounds
// (37)-(38), friction-work mean (22) and variance (23) / (33)-(34), with the closed form
// (47) where the amplitude is constant, and the occlusion hold of §X-A (held mean and
// amplitude, Matérn correlation kept). See friction_field.h for the method.
#include "gp/friction_field.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "gp/matern_kernel.h"
#include "gp/normal.h"

namespace fasp::gp {
namespace {

constexpr double kSqrt3 = 1.7320508075688772935;

[[noreturn]] void Fail(const std::string& message) {
  throw std::invalid_argument(message);
}

std::string Str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

double CheckedRisk(double risk) {
  if (!(risk > 0.0 && risk < 1.0)) {
    Fail("risk = " + Str(risk) + " must lie in the open interval (0, 1)");
  }
  return risk;
}

}  // namespace

double CameraConfidence::At(double distance_ahead_m) const {
  if (!(distance_ahead_m > 0.0)) return 1.0;
  if (distance_ahead_m >= view_distance_m) return confidence_at_view;
  return 1.0 - distance_ahead_m / view_distance_m * (1.0 - confidence_at_view);
}

void FrictionModelOptions::Validate() const {
  try {
    envelope.Validate();
  } catch (const std::invalid_argument& e) {
    Fail(std::string("envelope.") + e.what());
  }
  if (!(confidence_level > 0.0 && confidence_level < 1.0)) {
    Fail("confidence_level = " + Str(confidence_level) + " must lie in the open interval (0, 1)");
  }
  if (!std::isfinite(length_scale_m) || !(length_scale_m > 0.0)) {
    Fail("length_scale_m = " + Str(length_scale_m) + " must be finite and > 0");
  }
  if (!std::isfinite(camera.view_distance_m) || !(camera.view_distance_m > 0.0)) {
    Fail("camera.view_distance_m = " + Str(camera.view_distance_m) + " must be finite and > 0");
  }
  if (!(camera.confidence_at_view > 0.0 && camera.confidence_at_view <= 1.0)) {
    Fail("camera.confidence_at_view = " + Str(camera.confidence_at_view) + " must lie in (0, 1]");
  }
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const FrictionObservation& o = observations[i];
    const std::string name = "observations[" + std::to_string(i) + "].";
    if (!std::isfinite(o.at_m)) Fail(name + "at_m = " + Str(o.at_m) + " must be finite");
    if (!std::isfinite(o.mu)) Fail(name + "mu = " + Str(o.mu) + " must be finite");
    if (!std::isfinite(o.noise_std) || !(o.noise_std > 0.0)) {
      Fail(name + "noise_std = " + Str(o.noise_std) + " must be finite and > 0");
    }
  }
}

namespace {
std::uint64_t NextFieldId() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}
}  // namespace

FrictionField::FrictionField(const FrictionField& other)
    : options_(other.options_),
      inverse_z_(other.inverse_z_),
      lambda_per_m_(other.lambda_per_m_),
      mean0_(other.mean0_),
      mean_steps_(other.mean_steps_),
      amplitude_steps_(other.amplitude_steps_),
      amplitude0_(other.amplitude0_),
      observation_m_(other.observation_m_),
      state_prior_(other.state_prior_),
      id_(NextFieldId()) {}

FrictionField& FrictionField::operator=(const FrictionField& other) {
  if (this != &other) {
    FrictionField copy(other);
    options_ = std::move(copy.options_);
    inverse_z_ = copy.inverse_z_;
    lambda_per_m_ = copy.lambda_per_m_;
    mean0_ = copy.mean0_;
    mean_steps_ = std::move(copy.mean_steps_);
    amplitude_steps_ = std::move(copy.amplitude_steps_);
    amplitude0_ = copy.amplitude0_;
    observation_m_ = std::move(copy.observation_m_);
    state_prior_ = copy.state_prior_;
    id_ = NextFieldId();
  }
  return *this;
}

const PlanningPosterior& FrictionField::CachedPosterior(double ego_m, double hold_beyond_m) const {
  // One entry per thread: the supervisor asks for the same (ego, hold) N + 1 times for
  // m_lower, a few hundred times for the lead's stop (28) and once for the tail (33)-(34).
  struct Entry {
    std::uint64_t field_id = 0;
    double ego_m = 0.0, hold_m = 0.0;
    std::unique_ptr<PlanningPosterior> posterior;
  };
  thread_local Entry entry;
  const bool ego_free = options_.camera.confidence_at_view >= 1.0;
  if (entry.posterior && entry.field_id == id_ && entry.hold_m == hold_beyond_m &&
      (ego_free || entry.ego_m == ego_m)) {
    return *entry.posterior;
  }
  entry.posterior = std::make_unique<PlanningPosterior>(*this, ego_m, hold_beyond_m);
  entry.field_id = id_;
  entry.ego_m = ego_m;
  entry.hold_m = hold_beyond_m;
  return *entry.posterior;
}

FrictionField::FrictionField(FrictionModelOptions options)
    : options_(std::move(options)), id_(NextFieldId()) {
  options_.Validate();
  // (10), generalised from z_{0.975} to the two-sided level c: z_{(1+c)/2}.
  inverse_z_ = 1.0 / NormalQuantile(0.5 * (1.0 + options_.confidence_level));
  lambda_per_m_ = options_.spatially_uniform ? 0.0 : kSqrt3 / options_.length_scale_m;
  const FrictionEnvelope& env = options_.envelope;
  mean0_ = 0.5 * (env.lower + env.upper);
  amplitude0_ = 0.5 * (env.upper - env.lower) * inverse_z_;
  double previous_mean = mean0_, previous_half = 0.5 * (env.upper - env.lower);
  for (const EnvelopeStep& step : env.steps) {
    const double mean = 0.5 * (step.lower + step.upper);
    const double half = 0.5 * (step.upper - step.lower);
    if (mean != previous_mean) {
      mean_steps_.push_back({step.at_m, step.width_m, mean - previous_mean});
    }
    if (half != previous_half) {
      amplitude_steps_.push_back({step.at_m, step.width_m, (half - previous_half) * inverse_z_});
    }
    previous_mean = mean;
    previous_half = half;
  }
  for (const FrictionObservation& o : options_.observations) observation_m_.push_back(o.at_m);
}

void FrictionField::ReplaceObservations(std::vector<FrictionObservation> observations,
                                        const internal::StatePrior& filtered) {
  FrictionModelOptions check;
  check.envelope = options_.envelope;
  check.observations = std::move(observations);
  for (std::size_t i = 0; i < check.observations.size(); ++i) {
    const FrictionObservation& o = check.observations[i];
    if (!std::isfinite(o.at_m) || !std::isfinite(o.mu) || !std::isfinite(o.noise_std) ||
        !(o.noise_std > 0.0)) {
      Fail("observations[" + std::to_string(i) + "]: at_m = " + Str(o.at_m) + ", mu = " + Str(o.mu) +
           ", noise_std = " + Str(o.noise_std) + " must be finite with noise_std > 0");
    }
  }
  if (filtered.active) {
    // Positive semidefinite up to the rounding of its LDLᵀ composition (a variance of 0 is an
    // exact observation).
    const internal::Sym2& c = filtered.cov;
    if (!std::isfinite(filtered.at_m) || !std::isfinite(filtered.mean.v0) ||
        !std::isfinite(filtered.mean.v1) || !std::isfinite(c.a00) || !std::isfinite(c.a01) ||
        !std::isfinite(c.a11) || !(c.a00 >= 0.0) || !(c.a11 >= 0.0) ||
        !(c.a00 * c.a11 - c.a01 * c.a01 >= -1e-12 * (c.a00 * c.a11))) {
      Fail("ReplaceObservations: the filtered state must be finite with a positive semidefinite covariance");
    }
  }
  options_.observations = std::move(check.observations);
  observation_m_.clear();
  for (const FrictionObservation& o : options_.observations) observation_m_.push_back(o.at_m);
  state_prior_ = filtered;
  id_ = NextFieldId();
}

// ---------------------------------------------------------------------------
// ObservationFilter

ObservationFilter::ObservationFilter(const FrictionField& prior)
    : prior_(&prior), filter_(prior.options().spatially_uniform ? 0.0 : prior.lambda_per_m()) {}

void ObservationFilter::Add(const FrictionObservation& o) {
  if (!std::isfinite(o.at_m) || !std::isfinite(o.mu) || !(o.noise_std > 0.0) || !std::isfinite(o.noise_std)) {
    Fail("ObservationFilter::Add: at_m = " + Str(o.at_m) + ", mu = " + Str(o.mu) +
         ", noise_std = " + Str(o.noise_std) + " must be finite with noise_std > 0");
  }
  if (count_ > 0 && !(o.at_m >= last_m_)) {
    Fail("ObservationFilter::Add: at_m = " + Str(o.at_m) + " is before the last one, " + Str(last_m_));
  }
  ++count_;
  last_m_ = o.at_m;
  const double a = prior_->PhysicalAmplitude(o.at_m);
  if (!(a > 0.0)) return;  // no covariance with anything (as in PlanningPosterior)
  log_amplitude_sum_ += std::log(a);
  filter_.Add(o.at_m, (o.mu - prior_->PriorMean(o.at_m)) / a,
              internal::NormalisedNoiseVariance(o.noise_std, a));
}

internal::AmplitudeModel FrictionField::PhysicalAmplitudeModel() const {
  internal::AmplitudeModel model;
  model.base = amplitude0_;
  model.steps = amplitude_steps_;
  return model;
}

internal::AmplitudeModel FrictionField::PlanningAmplitudeModel(double ego_m, double hold_beyond_m) const {
  internal::AmplitudeModel model = PhysicalAmplitudeModel();
  const CameraConfidence& cam = options_.camera;
  if (cam.confidence_at_view < 1.0) {
    model.camera = true;
    model.ego_m = ego_m;
    model.view_m = cam.view_distance_m;
    model.slope_per_m = (1.0 - cam.confidence_at_view) / cam.view_distance_m;
    model.at_view = cam.confidence_at_view;
  }
  model.hold_m = hold_beyond_m;
  return model;
}

double FrictionField::PriorMean(double s_m) const {
  double m = mean0_;
  for (const internal::AmplitudeStep& step : mean_steps_) {
    m += step.delta * SigmoidStep(s_m, step.at_m, step.width_m);
  }
  return m;
}

double FrictionField::PhysicalAmplitude(double s_m) const {
  return PhysicalAmplitudeModel().At(s_m);
}

double FrictionField::PlanningAmplitude(double s_m, double ego_m) const {
  return PlanningAmplitudeModel(ego_m).At(s_m);
}

double FrictionField::PriorCovariance(double s_m, double t_m, double ego_m) const {
  const internal::AmplitudeModel a = PlanningAmplitudeModel(ego_m);
  const double r = lambda_per_m_ * std::fabs(s_m - t_m);
  return a.At(s_m) * a.At(t_m) * (1.0 + r) * std::exp(-r);
}

PosteriorRef::PosteriorRef(const FrictionField& f, double ego_m, double hold_m) {
  if (!f.conditioned()) {
    own_.emplace(f, ego_m, hold_m);
    p_ = &*own_;
  } else {
    p_ = &f.CachedPosterior(ego_m, hold_m);
  }
}

double FrictionField::PosteriorMean(double s_m, double ego_m, double hold_beyond_m) const {
  if (!conditioned()) return PriorMean(std::min(s_m, hold_beyond_m));
  return PosteriorRef(*this, ego_m, hold_beyond_m)->Mean(s_m);
}

double FrictionField::PosteriorCovariance(double s_m, double t_m, double ego_m, double hold_beyond_m) const {
  return PosteriorRef(*this, ego_m, hold_beyond_m)->Covariance(s_m, t_m);
}

double FrictionField::PosteriorStd(double s_m, double ego_m, double hold_beyond_m) const {
  return PosteriorRef(*this, ego_m, hold_beyond_m)->Std(s_m);
}

double FrictionField::Lower(double s_m, double ego_m, double risk, double hold_beyond_m) const {
  return PosteriorRef(*this, ego_m, hold_beyond_m)->Lower(s_m, risk);
}

double FrictionField::Upper(double s_m, double ego_m, double risk, double hold_beyond_m) const {
  return PosteriorRef(*this, ego_m, hold_beyond_m)->Upper(s_m, risk);
}

WorkStats FrictionField::Work(double from_m, double to_m, double ego_m, double hold_beyond_m) const {
  return PosteriorRef(*this, ego_m, hold_beyond_m)->Work(from_m, to_m);
}

// ---------------------------------------------------------------------------------------
// PlanningPosterior

PlanningPosterior::PlanningPosterior(const FrictionField& field, double ego_m, double hold_beyond_m)
    : field_(&field),
      ego_m_(ego_m),
      hold_m_(hold_beyond_m),
      amplitude_(field.PlanningAmplitudeModel(ego_m, hold_beyond_m)) {
  if (std::isnan(hold_beyond_m)) Fail("PlanningPosterior: hold_beyond_m must not be NaN");
  const internal::StatePrior& prior = field.state_prior();
  const bool uniform = field.lambda_per_m() == 0.0;
  if (prior.active && !uniform) {
    // The filtered state was normalised with the physical amplitude a0, which is the
    // planning amplitude a_h only at and behind the ego (c_cam = 1) and before the hold.
    if (!(prior.at_m <= ego_m) || !(prior.at_m <= hold_beyond_m)) {
      Fail("PlanningPosterior: the filtered state at " + Str(prior.at_m) + " must be at or behind the ego " +
           Str(ego_m) + " and the hold " + Str(hold_beyond_m));
    }
  }
  conditioned_ = prior.active;
  const auto& obs = field.options().observations;
  // Occlusion: nothing is observed beyond the hold. An observation where the amplitude is
  // 0 (a zero-width envelope) has no covariance with anything, so it changes nothing.
  std::vector<int> used;
  for (int i = 0; i < static_cast<int>(obs.size()); ++i) {
    if (obs[i].at_m <= hold_beyond_m && amplitude_.At(obs[i].at_m) > 0.0) used.push_back(i);
  }
  std::stable_sort(used.begin(), used.end(), [&](int a, int b) { return obs[a].at_m < obs[b].at_m; });
  const int n = static_cast<int>(used.size());
  if (prior.active && !uniform && n > 0 && !(obs[used[0]].at_m >= prior.at_m)) {
    Fail("PlanningPosterior: observation at " + Str(obs[used[0]].at_m) +
         " lies before the filtered state at " + Str(prior.at_m));
  }
  if (prior.active) {
    prior_deficit_ = internal::Sub2(internal::StationaryCovariance(field.lambda_per_m()), prior.cov);
    if (uniform) prior_deficit_.a01 = prior_deficit_.a11 = 0.0;
  }
  if (n == 0) {
    if (prior.active) smoother_ = internal::MaternSmoother(field.lambda_per_m(), {}, {}, {}, prior);
    return;
  }
  conditioned_ = true;
  positions_.resize(used.size());
  std::vector<double> noise(used.size()), data(used.size());
  for (int i = 0; i < n; ++i) {
    const FrictionObservation& o = obs[used[i]];
    const double a = amplitude_.At(o.at_m);
    positions_[i] = o.at_m;
    noise[i] = internal::NormalisedNoiseVariance(o.noise_std, a);
    data[i] = (o.mu - field.PriorMean(o.at_m)) / a;
  }
  smoother_ = internal::MaternSmoother(field.lambda_per_m(), positions_, std::move(noise), data, prior);
}

double PlanningPosterior::PriorMean(double s_m) const {
  return field_->PriorMean(std::min(s_m, hold_m_));
}

double PlanningPosterior::PriorCorrelation(double s_m, double t_m) const {
  const double lambda = field_->lambda_per_m();
  const double r = lambda * std::fabs(s_m - t_m);
  double k = (1.0 + r) * std::exp(-r);
  const internal::StatePrior& prior = smoother_.prior();
  if (prior.active) {
    const double x0 = prior.at_m;
    const internal::Vec2 ps = internal::TransitionRow(lambda, lambda == 0.0 ? 0.0 : s_m - x0);
    const internal::Vec2 pt = internal::TransitionRow(lambda, lambda == 0.0 ? 0.0 : t_m - x0);
    k -= internal::Quadratic(prior_deficit_, ps, pt);
  }
  return k;
}

void PlanningPosterior::CheckQuery(double s_m) const {
  const internal::StatePrior& prior = smoother_.prior();
  if (prior.active && field_->lambda_per_m() != 0.0 && !(s_m >= prior.at_m)) {
    Fail("PlanningPosterior: query at " + Str(s_m) + " before the filtered state at " + Str(prior.at_m) +
         " (its observations are summarised there)");
  }
}

std::vector<double> PlanningPosterior::NormalisedCross(double s_m) const {
  const double a = amplitude_.At(s_m);
  const std::vector<double>& x = smoother_.positions();
  std::vector<double> out(x.size());
  for (std::size_t j = 0; j < x.size(); ++j) out[j] = a * PriorCorrelation(s_m, x[j]);
  return out;
}

double PlanningPosterior::Mean(double s_m) const {
  double m = PriorMean(s_m);
  if (conditioned_) {
    CheckQuery(s_m);
    double z = 0.0, var = 0.0;
    smoother_.Query(s_m, &z, &var);
    m += amplitude_.At(s_m) * z;
  }
  return m;
}

double PlanningPosterior::Covariance(double s_m, double t_m) const {
  CheckQuery(s_m);
  CheckQuery(t_m);
  if (field_->lambda_per_m() == 0.0) {
    // Spatially uniform: μ(s) = m_h(s) + a_h(s) z with one value z, so k_post(s, t) =
    // a_h(s) a_h(t) Var[z | data] (the smoother's, without the cancellation of k − k K⁻¹ k).
    double z = 0.0, var = 0.0;
    smoother_.Query(s_m, &z, &var);
    return amplitude_.At(s_m) * amplitude_.At(t_m) * var;
  }
  double k = amplitude_.At(s_m) * amplitude_.At(t_m) * PriorCorrelation(s_m, t_m);
  if (!positions_.empty()) {
    // k(s, X)(K + Σ)^{-1} k(X, t) = a(s)a(t) k̃0(s, X)(K̃0 + R)^{-1} k̃0(X, t): one O(n) solve
    // over the merged observations.
    const std::vector<double> ks = NormalisedCross(s_m), kt = NormalisedCross(t_m);
    const std::vector<double> w = smoother_.Solve(kt);
    double reduction = 0.0;
    for (std::size_t j = 0; j < ks.size(); ++j) reduction += ks[j] * w[j];
    k -= reduction;
  }
  return k;
}

double PlanningPosterior::Std(double s_m) const {
  if (!conditioned_) return std::fabs(amplitude_.At(s_m));
  CheckQuery(s_m);
  double z = 0.0, var = 0.0;
  smoother_.Query(s_m, &z, &var);
  return std::fabs(amplitude_.At(s_m)) * std::sqrt(std::max(0.0, var));
}

double PlanningPosterior::Lower(double s_m, double risk) const {
  const double z = NormalQuantile(1.0 - CheckedRisk(risk));
  return Mean(s_m) - z * Std(s_m);
}

double PlanningPosterior::Upper(double s_m, double risk) const {
  const double z = NormalQuantile(1.0 - CheckedRisk(risk));
  return Mean(s_m) + z * Std(s_m);
}

WorkStats PlanningPosterior::Work(double from_m, double to_m) const {
  if (std::isnan(from_m) || std::isnan(to_m) || std::isinf(from_m) || std::isinf(to_m)) {
    Fail("Work: from_m = " + Str(from_m) + ", to_m = " + Str(to_m) + " must be finite");
  }
  if (!(to_m > from_m)) return WorkStats{};
  CheckQuery(from_m);
  const double lambda = field_->lambda_per_m();
  const bool uniform = field_->options().spatially_uniform;
  // With a filtered state at x0 <= from (file comment of matern_smoother_internal.h):
  // w = ∫ a(s) φ(s) ds, φ(s) = e^{−λΔ}(1 + λΔ, Δ), Δ = s − x0; from the moments P, Q of a
  // relative to `from` (d = from − x0): w0 = e^{−λd}((1 + λd) P + λ Q), w1 = e^{−λd}(Q + d P).
  const internal::StatePrior& prior = smoother_.prior();
  internal::Vec2 w_prior{};
  auto prior_moments = [&](double p, double q) {
    const double d = std::max(0.0, from_m - prior.at_m);
    const double e = std::exp(-lambda * d);
    w_prior = {e * ((1.0 + lambda * d) * p + lambda * q), e * (q + d * p)};
  };
  // Mean of the held prior: ∫ m over [from, c] in closed form (m = m0 + Σ Δm σ(s)),
  // plus m(h) over the part beyond the hold h.
  const double c = std::clamp(hold_m_, from_m, to_m);
  double mean = field_->options().envelope.MidIntegral(from_m, c) +
                (to_m - c) * field_->PriorMean(std::min(hold_m_, to_m));
  // Per merged observation j (smoother_.positions()): v_j = Cov(work functional, μ(x_j)) /
  // (g a_h(x_j)), the normalised cross-covariance the smoother solves with.
  const std::vector<double>& positions = smoother_.positions();
  const int n = positions_.empty() ? 0 : static_cast<int>(positions.size());
  std::vector<double> v(static_cast<std::size_t>(n));

  double variance = 0.0;
  if (uniform) {
    // μ(s) = m_h(s) + a_h(s) z with one value z: W/g = ∫ m_h + (∫ a_h) z, so the moments are
    // those of z given everything (the smoother's), scaled; no cancellation between the prior
    // and the reduction even when z is pinned by near-exact observations.
    const double total = internal::AmplitudeIntegral(amplitude_, from_m, to_m, positions_);
    double z = 0.0, var = 1.0;
    if (conditioned_) smoother_.Query(from_m, &z, &var);
    mean += total * z;
    return WorkStats{kGravity_mps2 * mean, kGravity_mps2 * std::fabs(total) * std::sqrt(std::max(0.0, var))};
  }
  if (amplitude_.ConstantOn(from_m, to_m)) {
    // Constant amplitude on [from, to] (also beyond the hold): (47) and closed-form
    // cross-covariance integrals.
    const double a = amplitude_.At(to_m);
    const double length = to_m - from_m;
    const double x = lambda * length;
    variance = a * a * length * length * internal::MaternPsi(x);
    const double p1 = length * internal::MaternPhi1(x);
    const double q1 = length * length * internal::MaternPhi2(x);
    if (prior.active) prior_moments(a * p1, a * q1);
    if (n > 0) {
      for (int i = 0; i < n; ++i) {
        const double xi = positions[i];
        double integral;  // ∫_from^to k0(|s − x_i|) ds
        if (xi >= to_m || xi <= from_m) {
          const double d = xi >= to_m ? xi - to_m : from_m - xi;
          integral = std::exp(-lambda * d) * ((1.0 + lambda * d) * p1 + lambda * q1);
        } else {
          integral = (xi - from_m) * internal::MaternChi(lambda * (xi - from_m)) +
                     (to_m - xi) * internal::MaternChi(lambda * (to_m - xi));
        }
        v[i] = a * integral;
      }
    }
  } else {
    // Observations strictly inside (from, to) are cut points whose moments are recorded.
    std::vector<double> inner;
    std::vector<int> inner_index(static_cast<std::size_t>(n), -1);
    for (int i = 0; i < n; ++i) {
      const double eps = 1e-9 * std::max(1.0, std::fabs(positions[i]));
      if (positions[i] > from_m + eps && positions[i] < to_m - eps) {
        inner_index[static_cast<std::size_t>(i)] = static_cast<int>(inner.size());
        inner.push_back(positions[i]);
      }
    }
    std::vector<internal::Moments> forward(inner.size()), backward(inner.size());
    const internal::MaternSweepResult fwd =
        internal::MaternSweep(amplitude_, from_m, to_m, lambda, +1, positions, inner, forward.data());
    variance = fwd.double_integral;
    if (n > 0 || prior.active) {
      bool need_backward = prior.active;
      for (double xi : positions) need_backward = need_backward || xi < to_m;
      internal::MaternSweepResult bwd;
      if (need_backward) {
        bwd = internal::MaternSweep(amplitude_, from_m, to_m, lambda, -1, positions, inner, backward.data());
      }
      if (prior.active) prior_moments(bwd.end.p, bwd.end.q);
      for (int i = 0; i < n; ++i) {
        const double xi = positions[i];
        const int j = inner_index[static_cast<std::size_t>(i)];
        double integral;  // ∫_from^to a(s) k0(|s − x_i|) ds
        if (j >= 0) {
          const internal::Moments& f = forward[static_cast<std::size_t>(j)];
          const internal::Moments& b = backward[static_cast<std::size_t>(j)];
          integral = f.p + lambda * f.q + b.p + lambda * b.q;
        } else if (xi >= to_m - 1e-9 * std::max(1.0, std::fabs(xi))) {
          const double d = std::max(0.0, xi - to_m);
          integral = std::exp(-lambda * d) * ((1.0 + lambda * d) * fwd.end.p + lambda * fwd.end.q);
        } else {
          const double d = std::max(0.0, from_m - xi);
          integral = std::exp(-lambda * d) * ((1.0 + lambda * d) * bwd.end.p + lambda * bwd.end.q);
        }
        v[i] = integral;
      }
    }
  }
  if (prior.active) {
    const internal::Vec2 dw = internal::Mul2(prior_deficit_, w_prior);
    mean += w_prior.v0 * prior.mean.v0 + w_prior.v1 * prior.mean.v1;
    variance -= w_prior.v0 * dw.v0 + w_prior.v1 * dw.v1;
    for (int i = 0; i < n; ++i) {
      const internal::Vec2 phi = internal::TransitionRow(lambda, positions[i] - prior.at_m);
      v[i] -= phi.v0 * dw.v0 + phi.v1 * dw.v1;
    }
  }
  if (n > 0) {
    const std::vector<double>& alpha = smoother_.weights();
    const std::vector<double> w = smoother_.Solve(v);
    for (int i = 0; i < n; ++i) {
      mean += v[static_cast<std::size_t>(i)] * alpha[static_cast<std::size_t>(i)];
      variance -= v[static_cast<std::size_t>(i)] * w[static_cast<std::size_t>(i)];
    }
  }
  return WorkStats{kGravity_mps2 * mean, kGravity_mps2 * std::sqrt(std::max(0.0, variance))};
}

}  // namespace fasp::gp
