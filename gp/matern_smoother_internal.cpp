// Kalman filter / RTS smoother form of the Matérn-3/2 posterior (see the header).
#include "gp/matern_smoother_internal.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fasp::gp::internal {
namespace {

struct Mat2 {
  double a00, a01, a10, a11;
};

Vec2 Mul(const Mat2& m, const Vec2& v) {
  return {m.a00 * v.v0 + m.a01 * v.v1, m.a10 * v.v0 + m.a11 * v.v1};
}
// A(Δ) of the normalised Matérn-3/2 state.
Mat2 Transition(double lambda, double d) {
  const double e = std::exp(-lambda * d), u = lambda * d;
  return {e * (1.0 + u), e * d, -e * lambda * u, e * (1.0 - u)};
}

// Q(Δ) = P∞ − A P∞ Aᵀ without cancellation for small λΔ (series below 0.1).
Sym2 ProcessNoise(double lambda, double d) {
  const double u = lambda * d;
  if (u <= 0.0) return {};
  double q00, q11;
  if (u < 0.1) {
    // 1 − e^{−2u}(1 + 2u + 2u²) and 1 − e^{−2u}(1 − 2u + 2u²), Taylor to u^13.
    static constexpr double f[] = {4.0 / 3,    -2.0,         8.0 / 5,    -8.0 / 9,    8.0 / 21,     -2.0 / 15,
                                   16.0 / 405, -16.0 / 1575, 8.0 / 3465, -4.0 / 8505, 16.0 / 184275};
    static constexpr double g[] = {
        4.0,         -8.0,         28.0 / 3,     -22.0 / 3,      64.0 / 15,       -88.0 / 45,     232.0 / 315,
        -74.0 / 315, 184.0 / 2835, -32.0 / 2025, 536.0 / 155925, -316.0 / 467775, 736.0 / 6081075};
    double sf = 0.0, sg = 0.0;
    for (int k = 10; k >= 0; --k) sf = sf * u + f[k];
    for (int k = 12; k >= 0; --k) sg = sg * u + g[k];
    q00 = sf * u * u * u;
    q11 = sg * u;
  } else {
    const double e2 = std::exp(-2.0 * u);
    q00 = 1.0 - e2 * (1.0 + 2.0 * u + 2.0 * u * u);
    q11 = 1.0 - e2 * (1.0 - 2.0 * u + 2.0 * u * u);
  }
  return {q00, 2.0 * lambda * u * u * std::exp(-2.0 * u), lambda * lambda * q11};
}

// Weighted Gram–Schmidt: the LDLᵀ factor of Σ_k w_k c_k c_kᵀ (w_k >= 0), each entry a sum
// of non-negative terms: d0 = Σ w c0², l = Σ w c0 c1 / d0, d1 = Σ w (c1 − l c0)².
Ldl2 WeightedGram(const Vec2* c, const double* w, int count) {
  Ldl2 f;
  double cross = 0.0;
  for (int k = 0; k < count; ++k) {
    f.d0 += w[k] * c[k].v0 * c[k].v0;
    cross += w[k] * c[k].v0 * c[k].v1;
  }
  if (f.d0 > 0.0) f.l = cross / f.d0;
  for (int k = 0; k < count; ++k) {
    const double e = c[k].v1 - f.l * c[k].v0;
    f.d1 += w[k] * e * e;
  }
  return f;
}

// The columns of L (1, l) and (0, 1) mapped by M, with the weights d0, d1: M P Mᵀ = Σ w c cᵀ.
void Columns(const Mat2& m, const Ldl2& p, Vec2* c, double* w) {
  c[0] = {m.a00 + m.a01 * p.l, m.a10 + m.a11 * p.l};
  c[1] = {m.a01, m.a11};
  w[0] = p.d0;
  w[1] = p.d1;
}
constexpr Mat2 kIdentity{1.0, 0.0, 0.0, 1.0};

// A P Aᵀ + Q; P itself when nothing separates them (A = I, Q = 0).
Ldl2 Predict(const Ldl2& p, const Mat2& a, const Ldl2& q, double delta) {
  if (!(delta > 0.0)) return p;
  Vec2 c[4];
  double w[4];
  Columns(a, p, c, w);
  Columns(kIdentity, q, c + 2, w + 2);
  return WeightedGram(c, w, 4);
}

// The measurement of z with noise variance r: only d0 changes, to d0 r / (d0 + r).
Ldl2 Measure(const Ldl2& p, double r) {
  return {p.d0 / (1.0 + p.d0 / r), p.l, p.d1};
}

// G = P Aᵀ (P⁻)^{-1} with (P⁻)^{-1} = L^{-T} D^{-1} L^{-1}; a zero pivot (P⁻ singular: no
// process noise between the two positions) counts as 1/d = 0, a generalised inverse, which
// gives the conditional mean and covariance where P⁻ is singular.
Mat2 SmootherGain(const Sym2& p, const Mat2& a, const Ldl2& pred) {
  // B = P Aᵀ.
  const double b00 = p.a00 * a.a00 + p.a01 * a.a01, b01 = p.a00 * a.a10 + p.a01 * a.a11;
  const double b10 = p.a01 * a.a00 + p.a11 * a.a01, b11 = p.a01 * a.a10 + p.a11 * a.a11;
  const double i0 = pred.d0 > 0.0 ? 1.0 / pred.d0 : 0.0, i1 = pred.d1 > 0.0 ? 1.0 / pred.d1 : 0.0;
  // L^{-T} D^{-1} L^{-1} = [[i0 + l² i1, −l i1], [−l i1, i1]].
  const double l = pred.l;
  const double n00 = i0 + l * l * i1, n01 = -l * i1, n11 = i1;
  return {b00 * n00 + b01 * n01, b00 * n01 + b01 * n11, b10 * n00 + b11 * n01, b10 * n01 + b11 * n11};
}

// The RTS step from the left state P (at s) to the smoothed state Pˢ at s + Δ, with A = A(Δ),
// Q = Q(Δ) and P⁻ = A P Aᵀ + Q: (I − G A) P (I − G A)ᵀ + G Q Gᵀ + G Pˢ Gᵀ, the covariance of
// x(s) given x(s + Δ) plus the part of Pˢ carried back; a sum of squares for any G.
// The six weighted columns of that sum.
void SmoothStepColumns(const Ldl2& p, const Mat2& a, const Ldl2& q, const Ldl2& pred,
                       const Ldl2& smoothed_next, Vec2* c, double* w) {
  const Mat2 g = SmootherGain(ToSym(p), a, pred);
  const Mat2 ga{g.a00 * a.a00 + g.a01 * a.a10, g.a00 * a.a01 + g.a01 * a.a11, g.a10 * a.a00 + g.a11 * a.a10,
                g.a10 * a.a01 + g.a11 * a.a11};
  const Mat2 residual{1.0 - ga.a00, -ga.a01, -ga.a10, 1.0 - ga.a11};
  Columns(residual, p, c, w);
  Columns(g, q, c + 2, w + 2);
  Columns(g, smoothed_next, c + 4, w + 4);
}
Ldl2 SmoothStep(const Ldl2& p, const Mat2& a, const Ldl2& q, const Ldl2& pred, const Ldl2& smoothed_next) {
  Vec2 c[6];
  double w[6];
  SmoothStepColumns(p, a, q, pred, smoothed_next, c, w);
  return WeightedGram(c, w, 6);
}
// Its (0, 0) entry alone: Σ w c0².
double SmoothStepVariance(const Ldl2& p, const Mat2& a, const Ldl2& q, const Ldl2& pred,
                          const Ldl2& smoothed_next) {
  Vec2 c[6];
  double w[6];
  SmoothStepColumns(p, a, q, pred, smoothed_next, c, w);
  double v = 0.0;
  for (int k = 0; k < 6; ++k) v += w[k] * c[k].v0 * c[k].v0;
  return v;
}

Mat2 StoredTransition(const std::vector<double>& t, std::size_t i) {
  return {t[4 * i], t[4 * i + 1], t[4 * i + 2], t[4 * i + 3]};
}

}  // namespace

Sym2 ToSym(const Ldl2& f) {
  const double p01 = f.l * f.d0;
  return {f.d0, p01, f.l * p01 + f.d1};
}

Ldl2 FactorPsd(const Sym2& p) {
  Ldl2 f;
  f.d0 = std::max(0.0, p.a00);
  if (f.d0 > 0.0) {
    f.l = p.a01 / f.d0;
    f.d1 = std::max(0.0, p.a11 - f.l * p.a01);
  } else {
    f.d1 = std::max(0.0, p.a11);
  }
  return f;
}

double NormalisedNoiseVariance(double noise_std, double amplitude) {
  const double s = noise_std / amplitude;
  return std::max(s * s, kMinNoiseVariance);
}

Vec2 TransitionRow(double lambda, double delta) {
  const Mat2 a = Transition(lambda, delta);
  return {a.a00, a.a01};
}

Sym2 StationaryCovariance(double lambda) {
  return {1.0, 0.0, lambda * lambda};
}

MaternFilter::MaternFilter(double lambda) : lambda_(lambda) {}

void MaternFilter::Add(double x, double data, double noise_variance) {
  if (!(noise_variance > 0.0) || !std::isfinite(data))
    throw std::invalid_argument("MaternFilter: bad observation");
  Vec2 m{};
  Ldl2 p = FactorPsd(StationaryCovariance(lambda_));
  if (count_ > 0) {
    if (!(x >= x_)) throw std::invalid_argument("MaternFilter: positions must be non-decreasing");
    m = mean_;
    p = cov_;
    if (lambda_ != 0.0) {
      const double d = x - x_;
      const Mat2 a = Transition(lambda_, d);
      m = Mul(a, mean_);
      p = Predict(cov_, a, FactorPsd(ProcessNoise(lambda_, d)), d);
    }
  }
  // Gain P⁻hᵀ / s = (d0, l d0) / (d0 + r).
  const double k0 = p.d0 / (p.d0 + noise_variance);
  const double innovation = data - m.v0;
  if (std::isfinite(noise_variance)) {
    constexpr double kLog2Pi = 1.8378770664093453;
    const double s = p.d0 + noise_variance;
    log_likelihood_ -= 0.5 * (kLog2Pi + std::log(s) + innovation * innovation / s);
  }
  mean_ = {m.v0 + k0 * innovation, m.v1 + p.l * k0 * innovation};
  cov_ = Measure(p, noise_variance);
  if (lambda_ == 0.0) {
    mean_.v1 = 0.0;
    cov_.l = cov_.d1 = 0.0;
  }
  x_ = x;
  ++count_;
}

StatePrior MaternFilter::state() const {
  StatePrior p;
  if (count_ == 0) return p;
  p.active = true;
  p.at_m = x_;
  p.mean = mean_;
  p.cov = ToSym(cov_);
  return p;
}

void MaternSmoother::PriorAt(double x, Vec2* mean, Ldl2* cov) const {
  if (!prior_.active) {
    *mean = {};
    *cov = FactorPsd(StationaryCovariance(lambda_));
    return;
  }
  const double d = x - prior_.at_m;
  if (!(d >= 0.0)) throw std::domain_error("MaternSmoother: query before the state prior's position");
  const Mat2 a = Transition(lambda_, d);
  *mean = Mul(a, prior_.mean);
  *cov = Predict(FactorPsd(prior_.cov), a, FactorPsd(ProcessNoise(lambda_, d)), d);
}

MaternSmoother::MaternSmoother(double lambda, std::vector<double> positions,
                               std::vector<double> noise_variance, std::span<const double> data,
                               const StatePrior& prior)
    : lambda_(lambda), prior_(prior) {
  const std::size_t count = positions.size();
  if (noise_variance.size() != count || data.size() != count) {
    throw std::invalid_argument("MaternSmoother: sizes differ");
  }
  for (std::size_t i = 0; i < count; ++i) {
    if (!(noise_variance[i] > 0.0) || !std::isfinite(data[i])) {
      throw std::invalid_argument("MaternSmoother: noise variances must be > 0 and data finite");
    }
    if (i + 1 < count && !(positions[i] <= positions[i + 1])) {
      throw std::invalid_argument("MaternSmoother: positions must be ascending");
    }
  }
  if (prior_.active && lambda_ != 0.0 && count > 0 && !(positions[0] >= prior_.at_m)) {
    throw std::invalid_argument("MaternSmoother: an observation lies before the state prior's position");
  }
  // Merge the observations at one position (all of them when uniform): weights r_min / r_i
  // in (0, 1], so nothing overflows; a single observation is kept bit for bit.
  std::vector<double> z;
  for (std::size_t begin = 0; begin < count;) {
    std::size_t end = begin + 1;
    while (end < count && (lambda_ == 0.0 || positions[end] == positions[begin])) ++end;
    double r_min = noise_variance[begin];
    for (std::size_t i = begin; i < end; ++i) r_min = std::min(r_min, noise_variance[i]);
    double total = 0.0, sum = 0.0;
    for (std::size_t i = begin; i < end; ++i) {
      const double w = std::isinf(r_min) ? 1.0 : r_min / noise_variance[i];
      total += w;
      sum += w * data[i];
    }
    x_.push_back(positions[begin]);
    r_.push_back(r_min / total);
    z.push_back(sum / total);
    begin = end;
  }
  const std::size_t n = x_.size();
  if (lambda_ == 0.0) {
    if (prior_.active) {
      uniform_prior_variance_ = prior_.cov.a00;
      uniform_prior_mean_ = prior_.mean.v0;
    }
    if (n == 0) return;
    uniform_innovation_variance_ = uniform_prior_variance_ + r_[0];
    merged_data_ = z[0] - uniform_prior_mean_;
    weights_ = {merged_data_ / uniform_innovation_variance_};
    return;
  }
  if (n == 0) return;
  pred_cov_.resize(n);
  filt_cov_.resize(n);
  smooth_cov_.resize(n);
  noise_cov_.resize(n);
  innovation_variance_.resize(n);
  gain_.resize(n);
  transition_.assign(4 * n, 0.0);
  Vec2 first_mean;
  Ldl2 pred;
  PriorAt(x_[0], &first_mean, &pred);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) {
      const double d = x_[i] - x_[i - 1];
      pred = Predict(filt_cov_[i - 1], StoredTransition(transition_, i - 1), noise_cov_[i - 1], d);
    }
    pred_cov_[i] = pred;
    innovation_variance_[i] = pred.d0 + r_[i];
    const double k0 = pred.d0 / innovation_variance_[i];
    gain_[i] = {k0, pred.l * k0};
    filt_cov_[i] = Measure(pred, r_[i]);
    if (i + 1 < n) {
      const double d = x_[i + 1] - x_[i];
      const Mat2 a = Transition(lambda_, d);
      transition_[4 * i] = a.a00;
      transition_[4 * i + 1] = a.a01;
      transition_[4 * i + 2] = a.a10;
      transition_[4 * i + 3] = a.a11;
      noise_cov_[i] = FactorPsd(ProcessNoise(lambda_, d));
    }
  }
  smooth_cov_[n - 1] = filt_cov_[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) {
    smooth_cov_[i] = SmoothStep(filt_cov_[i], StoredTransition(transition_, i), noise_cov_[i],
                                pred_cov_[i + 1], smooth_cov_[i + 1]);
  }
  Sweep(z, first_mean, &weights_, &filt_mean_, &adjoint_);
}

void MaternSmoother::Sweep(std::span<const double> b, Vec2 first_mean, std::vector<double>* alpha,
                           std::vector<Vec2>* filtered, std::vector<Vec2>* adjoint) const {
  const std::size_t n = x_.size();
  alpha->resize(n);
  if (filtered) filtered->resize(n);
  if (adjoint) adjoint->resize(n);
  std::vector<double> innovation(n);
  Vec2 m = first_mean;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) m = Mul(StoredTransition(transition_, i - 1), m);
    innovation[i] = b[i] - m.v0;
    m = {m.v0 + gain_[i].v0 * innovation[i], m.v1 + gain_[i].v1 * innovation[i]};
    if (filtered) (*filtered)[i] = m;
  }
  // Backward: with μ = A_iᵀ λ_{i+1} (0 after the last), α_i = v_i / s_i − k_iᵀ μ and
  // λ_i = hᵀ α_i + μ, h = (1, 0).
  Vec2 lam{};
  for (std::size_t i = n; i-- > 0;) {
    Vec2 mu{};
    if (i + 1 < n) {
      const Mat2 a = StoredTransition(transition_, i);
      mu = {a.a00 * lam.v0 + a.a10 * lam.v1, a.a01 * lam.v0 + a.a11 * lam.v1};
    }
    const double w = innovation[i] / innovation_variance_[i] - (gain_[i].v0 * mu.v0 + gain_[i].v1 * mu.v1);
    (*alpha)[i] = w;
    lam = {w + mu.v0, mu.v1};
    if (adjoint) (*adjoint)[i] = lam;
  }
}

std::vector<double> MaternSmoother::Solve(std::span<const double> b) const {
  const std::size_t n = x_.size();
  if (b.size() != n) throw std::invalid_argument("MaternSmoother::Solve: size differs");
  std::vector<double> out(n);
  if (n == 0) return out;
  if (lambda_ == 0.0) {
    out[0] = b[0] / uniform_innovation_variance_;
    return out;
  }
  Sweep(b, Vec2{}, &out, nullptr, nullptr);
  return out;
}

void MaternSmoother::Query(double s, double* mean, double* variance) const {
  const std::size_t n = x_.size();
  if (lambda_ == 0.0) {
    if (n == 0) {
      *mean = uniform_prior_mean_;
      *variance = uniform_prior_variance_;
    } else {
      *mean = uniform_prior_mean_ + uniform_prior_variance_ / uniform_innovation_variance_ * merged_data_;
      *variance = uniform_prior_variance_ / (1.0 + uniform_prior_variance_ / r_[0]);
    }
    return;
  }
  if (prior_.active && !(s >= prior_.at_m)) {
    throw std::domain_error("MaternSmoother: query before the state prior's position");
  }
  if (n == 0) {
    Vec2 m;
    Ldl2 c;
    PriorAt(s, &m, &c);
    *mean = m.v0;
    *variance = c.d0;
    return;
  }
  // k = number of observations at or before s.
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(x_.begin(), x_.end(), s) - x_.begin());
  if (k == n) {
    // After the last observation: predict from its smoothed (= filtered) state.
    const double d = s - x_[n - 1];
    const Mat2 a = Transition(lambda_, d);
    *mean = Mul(a, filt_mean_[n - 1]).v0;
    *variance = Predict(filt_cov_[n - 1], a, FactorPsd(ProcessNoise(lambda_, d)), d).d0;
    return;
  }
  // Prediction at s from the left (filtered at k − 1, or the prior), smoothed with k.
  Vec2 pm{};
  Ldl2 pc;
  if (k == 0) PriorAt(s, &pm, &pc);
  if (k > 0) {
    const double d = s - x_[k - 1];
    const Mat2 a = Transition(lambda_, d);
    pm = Mul(a, filt_mean_[k - 1]);
    pc = Predict(filt_cov_[k - 1], a, FactorPsd(ProcessNoise(lambda_, d)), d);
  }
  const double d_next = x_[k] - s;
  const Mat2 a_next = Transition(lambda_, d_next);
  const Ldl2 q_next = FactorPsd(ProcessNoise(lambda_, d_next));
  // Mean: the prediction plus its covariance times the adjoint carried back from x_k.
  const Vec2 mu{a_next.a00 * adjoint_[k].v0 + a_next.a10 * adjoint_[k].v1,
                a_next.a01 * adjoint_[k].v0 + a_next.a11 * adjoint_[k].v1};
  *mean = pm.v0 + Mul2(ToSym(pc), mu).v0;
  // Variance: one RTS step to x_k's smoothed state (a sum of squares for any gain; the gain
  // uses the stored P⁻_k, which is A(x_k − s) pc A(x_k − s)ᵀ + Q(x_k − s) to rounding).
  *variance = SmoothStepVariance(pc, a_next, q_next, pred_cov_[k], smooth_cov_[k]);
}

}  // namespace fasp::gp::internal
