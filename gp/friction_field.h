// The GP friction field (paper §V, §VI): prior (8)-(12), Matérn-3/2 kernel (14)-(15),
// posterior from point observations (16), bounds (37)-(38), friction-work statistics
// over an interval (22)-(23) / (33)-(34), with the stationary closed form (47) used
// where it applies.
//
// Two amplitudes exist (§V-A): the *physical* amplitude a0(s) = h(s)/z_{(1+c)/2} (10)
// describes the variability of true friction (used for sampling truth), and the
// *planning* amplitude a(s) = a0(s)/c_cam(s − ego_m) (12) inflates it with distance
// ahead of the ego, which is why every planning query takes the ego position.
// Camera distance ρ = s − ego_m is clamped to [0, ∞): behind the ego c_cam = 1.
//
// Occlusion (§X-A, hold_beyond_m = h, the lead's position): "friction information is
// available only up to the position of the lead vehicle; consequently, the most recently
// observed friction value is assumed to remain valid for the road segment ahead". What is
// held is the information, not one random draw: beyond h the prior mean and the planning
// amplitude are the last seen ones, m(h) and a(h) (camera counted from the ego), while the
// Matérn correlation k0(|s − s'|) of (14) is kept, so the road beyond the lead is as
// variable as any other stretch:
//   m_h(s) = m(min(s, h)),  a_h(s) = a(min(s, h)),  k_h(s, s') = a_h(s) a_h(s') k0(|s − s'|),
// and only observations at x_i <= h condition it (nothing is seen beyond the lead). For
// s, s' > h the prior variance is a(h)² and the tail work (33)-(34) beyond h has the
// Matérn (47) value with amplitude a(h). (Not one fully correlated held value μ(h),
// k_post(min(s,h), min(s',h)): over a long hold that makes σ_W well above the Matérn value
// and occlusion far more conservative than the paper's Table II, and the paper names no use
// for it.) +∞ means no occlusion.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "gp/friction_envelope.h"
#include "gp/matern_smoother_internal.h"
#include "gp/work_integrals_internal.h"

namespace fasp::gp {

inline constexpr double kGravity_mps2 = 9.81;  // g (Table V). Assumption: standard value.
inline constexpr double kNoHold = std::numeric_limits<double>::infinity();

struct CameraConfidence {
  /// S_view (eq. 11) [m]. > 0.
  double view_distance_m = 100.0;
  /// c_view in (0, 1]; 1 = no degradation; held at c_view beyond S_view.
  double confidence_at_view = 1.0;
  /// c_cam(ρ) (eq. 11) for a distance ρ ahead of the ego (ρ < 0 → 1).
  double At(double distance_ahead_m) const;
};

struct FrictionObservation {
  double at_m = 0.0;
  double mu = 0.0;
  /// Standard deviation of the measurement noise [-]. > 0.
  double noise_std = 0.02;
};

struct FrictionModelOptions {
  FrictionEnvelope envelope;
  /// Two-sided probability the envelope covers; a0 = h / z_{(1+c)/2} (eq. 10). In (0, 1).
  double confidence_level = 0.95;
  /// Matérn-3/2 length scale ℓ (§V-B, §V-c) [m]. > 0.
  double length_scale_m = 15.0;
  /// true: k0 ≡ 1, friction is one random value for the whole road (§IX).
  bool spatially_uniform = false;
  CameraConfidence camera;
  std::vector<FrictionObservation> observations;
  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// Gaussian friction work W_f over an interval (21) [J/kg].
struct WorkStats {
  double mean_J_per_kg = 0.0;
  double std_J_per_kg = 0.0;
};

class FrictionField;

/// The planning posterior (16) with the camera counted from one ego position and one
/// occlusion hold (file comment), conditioned once at construction on the observations by
/// the Kalman/RTS form of Matérn-3/2 (gp/matern_smoother_internal.h): O(n log n) to build
/// (no work at all without observations), O(log n) per Mean/Std/Lower/Upper, O(n) per
/// Covariance and per Work (plus the quadrature). Build one per control update and query it
/// for every node, the tail and the lead; FrictionField's per-call functions reuse the last
/// one built on the calling thread for the same (ego, hold) — any ego when c_view = 1, where
/// the posterior does not depend on the ego. Immutable, so it may be used from several
/// threads; it refers to its FrictionField, which must outlive it.
class PlanningPosterior {
 public:
  PlanningPosterior(const FrictionField& field, double ego_m, double hold_beyond_m = kNoHold);

  double ego_m() const { return ego_m_; }
  double hold_beyond_m() const { return hold_m_; }
  const FrictionField& field() const { return *field_; }
  /// Prior mean m_h(s) = m(min(s, h)) and planning amplitude a_h(s) of the held prior.
  double PriorMean(double s_m) const;
  double Amplitude(double s_m) const { return amplitude_.At(s_m); }
  double Mean(double s_m) const;
  double Covariance(double s_m, double t_m) const;
  double Std(double s_m) const;
  /// (37) and (38); risk in (0, 1).
  double Lower(double s_m, double risk) const;
  double Upper(double s_m, double risk) const;
  /// Friction work over [from_m, to_m] (22)-(23); see FrictionField::Work.
  WorkStats Work(double from_m, double to_m) const;
  /// Number of observations that condition this posterior (those at x_i <= hold).
  int observation_count() const { return static_cast<int>(positions_.size()); }
  /// Whether observations or a filtered state condition it. When not, it is the held prior:
  /// Mean, Std, Lower and Upper at any s >= hold_beyond_m() equal their values at the hold
  /// (mean and amplitude are both evaluated at min(s, hold)), bit for bit.
  bool conditioned() const { return conditioned_; }

 private:
  // k_h(s, x_j) / a_h(x_j) = a_h(s) k̃0(s, x_j) at the merged observation positions x_j of
  // the smoother (observations at one position are one; all of them when uniform).
  std::vector<double> NormalisedCross(double s_m) const;
  // k0(|s − t|), less the filtered state's rank-2 correction φ(s)ᵀ D φ(t) when there is one.
  double PriorCorrelation(double s_m, double t_m) const;
  // Throws for a query before the filtered state (Matérn case).
  void CheckQuery(double s_m) const;

  const FrictionField* field_;
  double ego_m_;
  double hold_m_;
  internal::AmplitudeModel amplitude_;  // a_h(s)
  std::vector<double> positions_;       // x_i <= hold with a(x_i) > 0, ascending (ties kept)
  internal::MaternSmoother smoother_;   // the normalised posterior (O(n), see its header)
  bool conditioned_ = false;            // observations or a filtered state
  internal::Sym2 prior_deficit_;        // D = P∞ − P0 of the filtered state
};

class FrictionField {
 public:
  explicit FrictionField(FrictionModelOptions options);
  FrictionField(const FrictionField& other);
  FrictionField& operator=(const FrictionField& other);

  const FrictionModelOptions& options() const { return options_; }
  /// Replaces the observations (closed-loop estimation): validated like the
  /// constructor's, O(n); the field gets a new identity, so posteriors cached for the old
  /// observations are not reused.
  ///
  /// `filtered` (optional): the observations behind it summarised by ObservationFilter (the
  /// Kalman-filtered state of the normalised field at its last position x0, O(1) per
  /// observation). Posteriors then answer only queries at s >= x0 (and need x0 at or behind
  /// the ego and the hold; the explicit observations at >= x0); spatially uniform: anywhere.
  /// Equal to conditioning on all of them at once (tests/gp: 1e-9 of the dense posterior).
  void ReplaceObservations(std::vector<FrictionObservation> observations,
                           const internal::StatePrior& filtered = {});
  const internal::StatePrior& state_prior() const { return state_prior_; }
  /// Whether anything conditions the prior: explicit observations or a filtered state
  /// (ReplaceObservations). Without either the posterior is the (held) prior.
  bool conditioned() const { return !options_.observations.empty() || state_prior_.active; }

  /// Prior mean m(s) (8).
  double PriorMean(double s_m) const;
  /// Physical amplitude a0(s) (10).
  double PhysicalAmplitude(double s_m) const;
  /// Planning amplitude a(s) (12) with the camera counted from ego_m.
  double PlanningAmplitude(double s_m, double ego_m) const;
  /// Planning prior covariance k(s, s') (15); k0 ≡ 1 when spatially uniform.
  double PriorCovariance(double s_m, double t_m, double ego_m) const;

  /// Posterior mean m_post(s) (16) (planning kernel, camera from ego_m).
  double PosteriorMean(double s_m, double ego_m, double hold_beyond_m = kNoHold) const;
  /// Posterior covariance k_post(s, s').
  double PosteriorCovariance(double s_m, double t_m, double ego_m, double hold_beyond_m = kNoHold) const;
  /// sqrt(k_post(s, s)).
  double PosteriorStd(double s_m, double ego_m, double hold_beyond_m = kNoHold) const;

  /// m_lower (37) = m_post − z_{1−risk} · std.
  double Lower(double s_m, double ego_m, double risk, double hold_beyond_m = kNoHold) const;
  /// m_upper (38) = m_post + z_{1−risk} · std.
  double Upper(double s_m, double ego_m, double risk, double hold_beyond_m = kNoHold) const;

  /// W_f over [from_m, to_m] (22)-(23), (33)-(34): mean g∫m_post, std from g²∫∫k_post.
  /// Accurate to 1e-6 relative. to_m <= from_m gives zeros.
  ///
  /// Method: the work is a linear functional of the field, so with the observation
  /// vector X the posterior moments follow from prior integrals only:
  /// m_W/g = ∫m + v·α, σ_W²/g² = ∫∫k − vᵀ(K + Σ)^{-1}v, v_i = ∫k(s, x_i) ds. ∫m is
  /// closed form (sigmoid antiderivatives); ∫∫k is (47) when the amplitude is constant
  /// on the interval, otherwise the semi-separable sweep of work_integrals_internal.h
  /// (exact carry of the Matérn-3/2 state across panels, Gauss–Legendre inside);
  /// spatially uniform: (∫a)². With an occlusion hold h the same holds for the held
  /// prior (file comment): a_h is constant beyond h, so the sweep gets a cut at h.
  WorkStats Work(double from_m, double to_m, double ego_m, double hold_beyond_m = kNoHold) const;

  /// The posterior for many queries at one ego position (see PlanningPosterior).
  PlanningPosterior Posterior(double ego_m, double hold_beyond_m = kNoHold) const {
    return PlanningPosterior(*this, ego_m, hold_beyond_m);
  }
  /// The posterior for (ego_m, hold), reused from the calling thread's last call for the
  /// same field and key (ego ignored when c_view = 1). Valid until the next call on this
  /// thread; what the per-call functions above use.
  const PlanningPosterior& CachedPosterior(double ego_m, double hold_beyond_m = kNoHold) const;

  /// √3/ℓ (eq. 45), 0 when spatially uniform.
  double lambda_per_m() const { return lambda_per_m_; }
  /// 1 / z_{(1+c)/2}, the factor from half-width to amplitude (10).
  double inverse_z() const { return inverse_z_; }
  /// Physical amplitude model a0(s) (no camera).
  internal::AmplitudeModel PhysicalAmplitudeModel() const;
  /// Planning amplitude model a(s) with the camera counted from ego_m, held beyond
  /// hold_beyond_m (a_h of the file comment).
  internal::AmplitudeModel PlanningAmplitudeModel(double ego_m, double hold_beyond_m = kNoHold) const;
  /// Observation positions (the cut points of the work quadrature).
  const std::vector<double>& observation_positions_m() const { return observation_m_; }

 private:
  FrictionModelOptions options_;
  double inverse_z_ = 0.0;
  double lambda_per_m_ = 0.0;
  double mean0_ = 0.0;
  std::vector<internal::AmplitudeStep> mean_steps_;       // m(s) = mean0 + Σ ...
  std::vector<internal::AmplitudeStep> amplitude_steps_;  // a0(s) = base + Σ ... (Δh ≠ 0)
  double amplitude0_ = 0.0;
  std::vector<double> observation_m_;
  internal::StatePrior state_prior_;
  std::uint64_t id_ = 0;  // identity for the per-thread posterior cache (new for every copy)
};

/// The posterior for queries at one (ego, hold): built on the spot when nothing conditions
/// the prior (it is then only the held amplitude model), else the calling thread's cached
/// one (FrictionField::CachedPosterior). FrictionField's per-call functions use it, and so
/// do callers that ask many points at once; the values are the same either way.
class PosteriorRef {
 public:
  PosteriorRef(const FrictionField& field, double ego_m, double hold_beyond_m);
  PosteriorRef(const PosteriorRef&) = delete;  // p_ may point into own_
  PosteriorRef& operator=(const PosteriorRef&) = delete;
  const PlanningPosterior& operator*() const { return *p_; }
  const PlanningPosterior* operator->() const { return p_; }

 private:
  std::optional<PlanningPosterior> own_;
  const PlanningPosterior* p_ = nullptr;
};

/// Sequential conditioning along the road (closed-loop estimation): observations
/// added in non-decreasing position are folded into the Kalman-filtered state of the
/// normalised Matérn-3/2 field z = (μ − m)/a0 (physical amplitude: the planning amplitude
/// at and behind the ego), O(1) each; FrictionField::ReplaceObservations(explicit, state())
/// conditions a planning field on them for queries at or ahead of the last one.
class ObservationFilter {
 public:
  explicit ObservationFilter(const FrictionField& prior);
  /// Throws std::invalid_argument for a non-finite value, noise_std <= 0 or an at_m before
  /// the last one.
  void Add(const FrictionObservation& observation);
  int count() const { return count_; }
  double last_m() const { return last_m_; }
  internal::StatePrior state() const { return filter_.state(); }
  /// log p(μ_1, …, μ_n) of the observations so far under the prior (the marginal likelihood
  /// of the physical prior's GP with the observation noise): the filter's innovation form
  /// in the normalised field, less Σ log a0(x_i) for the change of variables μ = m + a0 z.
  /// Observations where a0 = 0 carry no information and count 0. The class probabilities of
  /// a mixture prior are updated with it (gp/friction_mixture.h).
  double log_likelihood() const { return filter_.log_likelihood() - log_amplitude_sum_; }

 private:
  const FrictionField* prior_;
  internal::MaternFilter filter_;
  double log_amplitude_sum_ = 0.0;
  int count_ = 0;
  double last_m_ = 0.0;
};

}  // namespace fasp::gp
