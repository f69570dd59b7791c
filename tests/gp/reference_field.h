// Independent reference for the gp tests: the prior (8)-(12), (14)-(15) written directly
// from the paper's formulas, dense GP regression (16) with an explicit matrix inverse,
// and brute-force midpoint double sums (with Richardson extrapolation) for the work
// integrals (22)-(23). Shares no code with gp/ beyond the option structs.
// Occlusion (§X-A) is the held prior of gp/friction_field.h written out: mean and
// amplitude evaluated at min(s, hold), the Matérn correlation at the true distance, and
// only observations at x_i <= hold.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "gp/friction_field.h"

namespace fasp::gp::reference {

inline double Sigmoid(double s, double at, double width) {
  if (width == 0.0) return s >= at ? 1.0 : 0.0;
  return 1.0 / (1.0 + std::exp(-(s - at) / width));
}

struct Field {
  FrictionModelOptions o;
  double z;  // z_{(1+c)/2}, passed in so the reference does not use gp::NormalQuantile
  double ego;
  double hold = std::numeric_limits<double>::infinity();

  std::vector<FrictionObservation> Seen() const {
    std::vector<FrictionObservation> seen;
    for (const auto& ob : o.observations)
      if (ob.at_m <= hold) seen.push_back(ob);
    return seen;
  }

  double Lower(double s) const {
    s = std::min(s, hold);
    double v = o.envelope.lower, prev = o.envelope.lower;
    for (const auto& st : o.envelope.steps) {
      v += (st.lower - prev) * Sigmoid(s, st.at_m, st.width_m);
      prev = st.lower;
    }
    return v;
  }
  double Upper(double s) const {
    s = std::min(s, hold);
    double v = o.envelope.upper, prev = o.envelope.upper;
    for (const auto& st : o.envelope.steps) {
      v += (st.upper - prev) * Sigmoid(s, st.at_m, st.width_m);
      prev = st.upper;
    }
    return v;
  }
  double Mean(double s) const { return 0.5 * (Lower(s) + Upper(s)); }
  double Camera(double s) const {
    s = std::min(s, hold);
    const double rho = s - ego;
    if (rho <= 0) return 1.0;
    if (rho >= o.camera.view_distance_m) return o.camera.confidence_at_view;
    return 1.0 - rho / o.camera.view_distance_m * (1.0 - o.camera.confidence_at_view);
  }
  double Amp(double s) const { return 0.5 * (Upper(s) - Lower(s)) / z / Camera(s); }
  double K0(double s, double t) const {
    if (o.spatially_uniform) return 1.0;
    const double r = std::sqrt(3.0) * std::fabs(s - t) / o.length_scale_m;
    return (1 + r) * std::exp(-r);
  }
  double K(double s, double t) const { return Amp(s) * Amp(t) * K0(s, t); }

  // Dense regression pieces.
  Eigen::MatrixXd ObsInverse() const {
    const auto obs = Seen();
    const int n = static_cast<int>(obs.size());
    Eigen::MatrixXd k(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        k(i, j) = K(obs[i].at_m, obs[j].at_m) + (i == j ? obs[i].noise_std * obs[i].noise_std : 0.0);
    return k.inverse();
  }
  Eigen::VectorXd Cross(double s) const {
    const auto obs = Seen();
    const int n = static_cast<int>(obs.size());
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = K(s, obs[i].at_m);
    return v;
  }
  Eigen::VectorXd Residual() const {
    const auto obs = Seen();
    const int n = static_cast<int>(obs.size());
    Eigen::VectorXd r(n);
    for (int i = 0; i < n; ++i) r[i] = obs[i].mu - Mean(obs[i].at_m);
    return r;
  }
  double PostMean(double s) const {
    if (Seen().empty()) return Mean(s);
    return Mean(s) + Cross(s).dot(ObsInverse() * Residual());
  }
  double PostCov(double s, double t) const {
    if (Seen().empty()) return K(s, t);
    return K(s, t) - Cross(s).dot(ObsInverse() * Cross(t));
  }
};

// Midpoint cells of size <= h/refine on [from, to], cut at `cuts` (cells never straddle
// a cut); refine = 2 halves every cell of refine = 1 exactly.
inline void Cells(double from, double to, std::vector<double> cuts, double h, int refine,
                  std::vector<double>& x, std::vector<double>& w) {
  cuts.push_back(from);
  cuts.push_back(to);
  std::sort(cuts.begin(), cuts.end());
  x.clear();
  w.clear();
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double a = std::max(from, cuts[k]), b = std::min(to, cuts[k + 1]);
    if (!(b > a)) continue;
    const int n = refine * std::max(1, static_cast<int>(std::ceil((b - a) / h)));
    const double d = (b - a) / n;
    for (int i = 0; i < n; ++i) {
      x.push_back(a + (i + 0.5) * d);
      w.push_back(d);
    }
  }
}

struct BruteWork {
  double mean = 0.0;  // ∫ m_post [m]
  double var = 0.0;   // ∫∫ k_post [m²]
};

// Work functional over [from, to] of the (held) field, one grid size.
inline BruteWork BruteForceOnce(const Field& f, double from, double to, const std::vector<double>& cuts,
                                double h, int refine) {
  std::vector<double> x, w;
  std::vector<double> all = cuts;
  if (f.hold > from && f.hold < to) all.push_back(f.hold);
  Cells(from, to, all, h, refine, x, w);
  const std::size_t n = x.size();
  std::vector<double> amp(n);
  for (std::size_t i = 0; i < n; ++i) amp[i] = f.Amp(x[i]);
  BruteWork out;
  double prior = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    out.mean += w[i] * f.Mean(x[i]);
    prior += w[i] * w[i] * amp[i] * amp[i];
    for (std::size_t j = 0; j < i; ++j) prior += 2.0 * w[i] * w[j] * amp[i] * amp[j] * f.K0(x[i], x[j]);
  }
  out.var = prior;
  const int m = static_cast<int>(f.Seen().size());
  if (m > 0) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(m);
    for (std::size_t i = 0; i < n; ++i) v += w[i] * f.Cross(x[i]);
    const Eigen::MatrixXd inv = f.ObsInverse();
    out.mean += v.dot(inv * f.Residual());
    out.var -= v.dot(inv * v);
  }
  return out;
}

// Richardson-extrapolated midpoint sums (h and h/2): error O(h⁴) on the cut pieces.
// `hold` (occlusion, §X-A) replaces f.hold when smaller.
inline BruteWork BruteForce(const Field& field, double from, double to, double hold, std::vector<double> cuts,
                            double h) {
  Field f = field;
  f.hold = std::min(f.hold, hold);
  for (const auto& ob : f.o.observations) cuts.push_back(ob.at_m);
  for (const auto& st : f.o.envelope.steps)
    if (st.width_m == 0.0) cuts.push_back(st.at_m);
  cuts.push_back(f.ego);
  cuts.push_back(f.ego + f.o.camera.view_distance_m);
  const BruteWork coarse = BruteForceOnce(f, from, to, cuts, h, 1);
  const BruteWork fine = BruteForceOnce(f, from, to, cuts, h, 2);
  return BruteWork{(4.0 * fine.mean - coarse.mean) / 3.0, (4.0 * fine.var - coarse.var) / 3.0};
}

}  // namespace fasp::gp::reference
