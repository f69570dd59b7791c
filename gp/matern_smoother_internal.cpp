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

Vec2 Mul(const Mat2& m, const Vec2& v) { return {m.a00 * v.v0 + m.a01 * v.v1, m.a10 * v.v0 + m.a11 * v.v1}; }
Vec2 Add(const Vec2& a, const Vec2& b) { return {a.v0 + b.v0, a.v1 + b.v1}; }
Vec2 Sub(const Vec2& a, const Vec2& b) { return {a.v0 - b.v0, a.v1 - b.v1}; }

// M S Mᵀ for symmetric S.
Sym2 Congruence(const Mat2& m, const Sym2& s) {
  const double t00 = m.a00 * s.a00 + m.a01 * s.a01, t01 = m.a00 * s.a01 + m.a01 * s.a11;
  const double t10 = m.a10 * s.a00 + m.a11 * s.a01, t11 = m.a10 * s.a01 + m.a11 * s.a11;
  return {t00 * m.a00 + t01 * m.a01, t00 * m.a10 + t01 * m.a11, t10 * m.a10 + t11 * m.a11};
}
Sym2 Add(const Sym2& a, const Sym2& b) { return {a.a00 + b.a00, a.a01 + b.a01, a.a11 + b.a11}; }
Sym2 Sub(const Sym2& a, const Sym2& b) { return {a.a00 - b.a00, a.a01 - b.a01, a.a11 - b.a11}; }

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
    static constexpr double f[] = {4.0 / 3, -2.0, 8.0 / 5, -8.0 / 9, 8.0 / 21, -2.0 / 15, 16.0 / 405,
                                   -16.0 / 1575, 8.0 / 3465, -4.0 / 8505, 16.0 / 184275};
    static constexpr double g[] = {4.0, -8.0, 28.0 / 3, -22.0 / 3, 64.0 / 15, -88.0 / 45, 232.0 / 315,
                                   -74.0 / 315, 184.0 / 2835, -32.0 / 2025, 536.0 / 155925,
                                   -316.0 / 467775, 736.0 / 6081075};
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

// G = P Aᵀ (P⁻)^{-1}.
Mat2 SmootherGain(const Sym2& p, const Mat2& a, const Sym2& pred) {
  const double pa00 = p.a00 * a.a00 + p.a01 * a.a01, pa01 = p.a00 * a.a10 + p.a01 * a.a11;
  const double pa10 = p.a01 * a.a00 + p.a11 * a.a01, pa11 = p.a01 * a.a10 + p.a11 * a.a11;
  const double det = pred.a00 * pred.a11 - pred.a01 * pred.a01;
  if (!(det > 0.0)) throw std::runtime_error("MaternSmoother: singular predicted covariance");
  const double i00 = pred.a11 / det, i01 = -pred.a01 / det, i11 = pred.a00 / det;
  return {pa00 * i00 + pa01 * i01, pa00 * i01 + pa01 * i11, pa10 * i00 + pa11 * i01, pa10 * i01 + pa11 * i11};
}

}  // namespace

Vec2 TransitionRow(double lambda, double delta) {
  const Mat2 a = Transition(lambda, delta);
  return {a.a00, a.a01};
}

Sym2 StationaryCovariance(double lambda) { return {1.0, 0.0, lambda * lambda}; }

MaternFilter::MaternFilter(double lambda) : lambda_(lambda) {}

void MaternFilter::Add(double x, double data, double noise_variance) {
  if (!(noise_variance > 0.0) || !std::isfinite(data)) throw std::invalid_argument("MaternFilter: bad observation");
  Vec2 m{};
  Sym2 p = StationaryCovariance(lambda_);
  if (count_ > 0) {
    if (!(x >= x_)) throw std::invalid_argument("MaternFilter: positions must be non-decreasing");
    if (lambda_ == 0.0) {
      m = mean_;
      p = cov_;
    } else {
      const Mat2 a = Transition(lambda_, x - x_);
      m = Mul(a, mean_);
      p = internal::Add(Congruence(a, cov_), ProcessNoise(lambda_, x - x_));
    }
  }
  const double s = p.a00 + noise_variance;
  const double innovation = data - m.v0;
  mean_ = {m.v0 + p.a00 / s * innovation, m.v1 + p.a01 / s * innovation};
  cov_ = {p.a00 - p.a00 * p.a00 / s, p.a01 - p.a00 * p.a01 / s, p.a11 - p.a01 * p.a01 / s};
  if (lambda_ == 0.0) mean_.v1 = cov_.a01 = cov_.a11 = 0.0;
  x_ = x;
  ++count_;
}

StatePrior MaternFilter::state() const {
  StatePrior p;
  if (count_ == 0) return p;
  p.active = true;
  p.at_m = x_;
  p.mean = mean_;
  p.cov = cov_;
  return p;
}

void MaternSmoother::PriorAt(double x, Vec2* mean, Sym2* cov) const {
  if (!prior_.active) {
    *mean = {};
    *cov = StationaryCovariance(lambda_);
    return;
  }
  const double d = x - prior_.at_m;
  if (!(d >= 0.0)) throw std::domain_error("MaternSmoother: query before the state prior's position");
  const Mat2 a = Transition(lambda_, d);
  *mean = Mul(a, prior_.mean);
  *cov = Add(Congruence(a, prior_.cov), ProcessNoise(lambda_, d));
}

MaternSmoother::MaternSmoother(double lambda, std::vector<double> positions, std::vector<double> noise_variance,
                               std::span<const double> data, const StatePrior& prior)
    : lambda_(lambda), prior_(prior), x_(std::move(positions)), r_(std::move(noise_variance)) {
  const std::size_t n = x_.size();
  if (r_.size() != n || data.size() != n) throw std::invalid_argument("MaternSmoother: sizes differ");
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (!(x_[i] <= x_[i + 1])) throw std::invalid_argument("MaternSmoother: positions must be ascending");
  }
  if (prior_.active && lambda_ != 0.0 && n > 0 && !(x_[0] >= prior_.at_m)) {
    throw std::invalid_argument("MaternSmoother: an observation lies before the state prior's position");
  }
  if (lambda_ == 0.0 && prior_.active) {
    uniform_prior_variance_ = prior_.cov.a00;
    uniform_prior_mean_ = prior_.mean.v0;
    uniform_precision_ = 1.0 / uniform_prior_variance_;
    uniform_mean_ = uniform_prior_mean_;
  }
  if (n == 0) return;
  if (lambda_ == 0.0) {
    double precision = 1.0 / uniform_prior_variance_, sum = uniform_prior_mean_ / uniform_prior_variance_;
    for (std::size_t i = 0; i < n; ++i) {
      precision += 1.0 / r_[i];
      sum += data[i] / r_[i];
    }
    uniform_precision_ = precision;
    uniform_mean_ = sum / precision;
    std::vector<double> centred(data.begin(), data.end());
    for (double& c : centred) c -= uniform_prior_mean_;
    weights_ = Solve(centred);
    return;
  }
  pred_cov_.resize(n);
  filt_cov_.resize(n);
  smooth_cov_.resize(n);
  gain_.resize(n);
  smoother_gain_.assign(4 * n, 0.0);
  Vec2 first_mean;
  Sym2 first_cov;
  PriorAt(x_[0], &first_mean, &first_cov);
  for (std::size_t i = 0; i < n; ++i) {
    Sym2 pred = first_cov;
    if (i > 0) {
      const double d = x_[i] - x_[i - 1];
      pred = Add(Congruence(Transition(lambda_, d), filt_cov_[i - 1]), ProcessNoise(lambda_, d));
    }
    pred_cov_[i] = pred;
    const double s = pred.a00 + r_[i];
    gain_[i] = {pred.a00 / s, pred.a01 / s};
    filt_cov_[i] = {pred.a00 - pred.a00 * pred.a00 / s, pred.a01 - pred.a00 * pred.a01 / s,
                    pred.a11 - pred.a01 * pred.a01 / s};
  }
  smooth_cov_[n - 1] = filt_cov_[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) {
    const Mat2 a = Transition(lambda_, x_[i + 1] - x_[i]);
    const Mat2 g = SmootherGain(filt_cov_[i], a, pred_cov_[i + 1]);
    smoother_gain_[4 * i + 0] = g.a00;
    smoother_gain_[4 * i + 1] = g.a01;
    smoother_gain_[4 * i + 2] = g.a10;
    smoother_gain_[4 * i + 3] = g.a11;
    smooth_cov_[i] = Add(filt_cov_[i], Congruence(g, Sub(smooth_cov_[i + 1], pred_cov_[i + 1])));
  }
  SmoothedMeans(data, &filt_mean_, &smooth_mean_, first_mean);
  weights_.resize(n);
  for (std::size_t i = 0; i < n; ++i) weights_[i] = (data[i] - smooth_mean_[i].v0) / r_[i];
}

void MaternSmoother::SmoothedMeans(std::span<const double> b, std::vector<Vec2>* filtered,
                                   std::vector<Vec2>* smoothed, Vec2 first_mean) const {
  const std::size_t n = x_.size();
  filtered->resize(n);
  smoothed->resize(n);
  Vec2 m = first_mean;
  std::vector<Vec2> pred(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) m = Mul(Transition(lambda_, x_[i] - x_[i - 1]), m);
    pred[i] = m;
    const double innovation = b[i] - m.v0;
    m = {m.v0 + gain_[i].v0 * innovation, m.v1 + gain_[i].v1 * innovation};
    (*filtered)[i] = m;
  }
  (*smoothed)[n - 1] = m;
  for (std::size_t i = n - 1; i-- > 0;) {
    const Mat2 g{smoother_gain_[4 * i], smoother_gain_[4 * i + 1], smoother_gain_[4 * i + 2],
                 smoother_gain_[4 * i + 3]};
    (*smoothed)[i] = Add((*filtered)[i], Mul(g, Sub((*smoothed)[i + 1], pred[i + 1])));
  }
}

std::vector<double> MaternSmoother::Solve(std::span<const double> b) const {
  const std::size_t n = x_.size();
  if (b.size() != n) throw std::invalid_argument("MaternSmoother::Solve: size differs");
  std::vector<double> out(n);
  if (n == 0) return out;
  if (lambda_ == 0.0) {
    // Sherman–Morrison with K0 = v0 1 1ᵀ (v0 = 1, or the state prior's variance).
    double wb = 0.0, w1 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      wb += b[i] / r_[i];
      w1 += 1.0 / r_[i];
    }
    const double c = wb / (1.0 / uniform_prior_variance_ + w1);
    for (std::size_t i = 0; i < n; ++i) out[i] = (b[i] - c) / r_[i];
    return out;
  }
  std::vector<Vec2> filtered, smoothed;
  SmoothedMeans(b, &filtered, &smoothed);
  for (std::size_t i = 0; i < n; ++i) out[i] = (b[i] - smoothed[i].v0) / r_[i];
  return out;
}

void MaternSmoother::Query(double s, double* mean, double* variance) const {
  const std::size_t n = x_.size();
  if (lambda_ == 0.0) {
    *mean = uniform_mean_;
    *variance = 1.0 / uniform_precision_;
    return;
  }
  if (prior_.active && !(s >= prior_.at_m)) {
    throw std::domain_error("MaternSmoother: query before the state prior's position");
  }
  if (n == 0) {
    Vec2 m;
    Sym2 c;
    PriorAt(s, &m, &c);
    *mean = m.v0;
    *variance = std::max(0.0, c.a00);
    return;
  }
  // k = number of observations at or before s.
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(x_.begin(), x_.end(), s) - x_.begin());
  if (k == n) {
    // After the last observation: predict from its smoothed (= filtered) state.
    const double d = s - x_[n - 1];
    const Mat2 a = Transition(lambda_, d);
    *mean = Mul(a, smooth_mean_[n - 1]).v0;
    *variance = Add(Congruence(a, smooth_cov_[n - 1]), ProcessNoise(lambda_, d)).a00;
    return;
  }
  // Prediction at s from the left (filtered at k − 1, or the prior), smoothed with k.
  Vec2 pm{};
  Sym2 pc;
  if (k == 0) PriorAt(s, &pm, &pc);
  if (k > 0) {
    const double d = s - x_[k - 1];
    const Mat2 a = Transition(lambda_, d);
    pm = Mul(a, filt_mean_[k - 1]);
    pc = Add(Congruence(a, filt_cov_[k - 1]), ProcessNoise(lambda_, d));
  }
  const Mat2 a_next = Transition(lambda_, x_[k] - s);
  const Mat2 g = SmootherGain(pc, a_next, pred_cov_[k]);
  // Predicted mean at x_k from the left: A(x_k − s) pm (= A(x_k − x_{k−1}) m_{k−1}).
  const Vec2 pred_k = Mul(a_next, pm);
  const Vec2 m = Add(pm, Mul(g, Sub(smooth_mean_[k], pred_k)));
  const Sym2 c = Add(pc, Congruence(g, Sub(smooth_cov_[k], pred_cov_[k])));
  *mean = m.v0;
  *variance = std::max(0.0, c.a00);
}

}  // namespace fasp::gp::internal
