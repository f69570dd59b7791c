// Tests of the posterior (16) on legal but ill-conditioned data: observations with almost no
// noise (noise_std = 1e-12), several at one position, with conflicting values (one far above
// the envelope). K + Σ is then nearly singular (condition ~1e22), yet the posterior is well
// defined. Reference: the dense posterior in binary128 arithmetic (113-bit significand, ~1e-34),
// written here from (14)-(16) and the closed-form kernel integrals, sharing no code with gp/:
// with |Σ| >= 1e-24 and a rounding of ~1e-36 in the factorisation it is exact to ~1e-12
// relative, far below the tolerances. Checked: mean, std and covariance of the explicit
// posterior and of the Kalman-filtered one (ObservationFilter + ReplaceObservations), and the
// friction work of the tail; a noise so small that its square underflows.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"

namespace gp = fasp::gp;

namespace {

__extension__ typedef __float128 Quad;

constexpr double kZ975 = 1.959963984540054;
constexpr double kG = 9.81;
constexpr double kLower = 0.6, kUpper = 1.0, kLength_m = 15.0;

Quad Sqrt(Quad v) {
  Quad y = std::sqrt(static_cast<double>(v));
  for (int k = 0; k < 4; ++k) y = (y + v / y) / 2;
  return y;
}

// e^{−x}, x >= 0: halve to x <= 2^-10, Taylor series, square back.
Quad ExpNeg(Quad x) {
  int halvings = 0;
  while (x > Quad(1) / 1024) {
    x /= 2;
    ++halvings;
  }
  Quad term = 1, sum = 1;
  for (int k = 1; k <= 20; ++k) {
    term *= -x / k;
    sum += term;
  }
  while (halvings-- > 0) sum *= sum;
  return sum;
}

// Dense posterior of the constant-envelope prior (no camera, no occlusion): m = mid,
// a = half-width / z, k0 Matérn-3/2 (or 1 when uniform).
struct DenseQuad {
  bool uniform = false;
  Quad mean = 0, amp = 0, lambda = 0;
  std::vector<Quad> x, y;
  std::vector<Quad> chol;  // LDLᵀ of K + Σ, row-major: unit L below, D on the diagonal
  std::vector<Quad> alpha;
  int n = 0;

  DenseQuad(const std::vector<gp::FrictionObservation>& obs, bool uniform_road) : uniform(uniform_road) {
    mean = (Quad(kLower) + Quad(kUpper)) / 2;
    amp = (Quad(kUpper) - Quad(kLower)) / 2 / Quad(kZ975);
    lambda = Sqrt(Quad(3)) / Quad(kLength_m);
    n = static_cast<int>(obs.size());
    for (const auto& o : obs) {
      x.push_back(o.at_m);
      y.push_back(Quad(o.mu) - mean);
    }
    chol.assign(static_cast<std::size_t>(n * n), 0);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) chol[Idx(i, j)] = K(x[i], x[j]);
      chol[Idx(i, i)] += Quad(obs[i].noise_std) * Quad(obs[i].noise_std);
    }
    for (int j = 0; j < n; ++j) {  // LDLᵀ (K + Σ is symmetric positive definite)
      for (int k = 0; k < j; ++k) chol[Idx(j, j)] -= chol[Idx(j, k)] * chol[Idx(j, k)] * chol[Idx(k, k)];
      for (int i = j + 1; i < n; ++i) {
        Quad v = chol[Idx(i, j)];
        for (int k = 0; k < j; ++k) v -= chol[Idx(i, k)] * chol[Idx(j, k)] * chol[Idx(k, k)];
        chol[Idx(i, j)] = v / chol[Idx(j, j)];
      }
    }
    alpha = Solve(y);
  }
  std::size_t Idx(int i, int j) const { return static_cast<std::size_t>(i * n + j); }
  Quad K0(Quad s, Quad t) const {
    if (uniform) return 1;
    const Quad r = lambda * (s > t ? s - t : t - s);
    return (1 + r) * ExpNeg(r);
  }
  Quad K(Quad s, Quad t) const { return amp * amp * K0(s, t); }
  std::vector<Quad> Solve(std::vector<Quad> b) const {
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < i; ++k)
        b[static_cast<std::size_t>(i)] -= chol[Idx(i, k)] * b[static_cast<std::size_t>(k)];
    for (int i = 0; i < n; ++i) b[static_cast<std::size_t>(i)] /= chol[Idx(i, i)];
    for (int i = n; i-- > 0;)
      for (int k = i + 1; k < n; ++k)
        b[static_cast<std::size_t>(i)] -= chol[Idx(k, i)] * b[static_cast<std::size_t>(k)];
    return b;
  }
  std::vector<Quad> Cross(Quad s) const {
    std::vector<Quad> c;
    for (Quad xi : x) c.push_back(K(s, xi));
    return c;
  }
  static Quad Dot(const std::vector<Quad>& a, const std::vector<Quad>& b) {
    Quad d = 0;
    for (std::size_t i = 0; i < a.size(); ++i) d += a[i] * b[i];
    return d;
  }
  double Mean(double s) const { return static_cast<double>(mean + Dot(Cross(s), alpha)); }
  double Cov(double s, double t) const {
    return static_cast<double>(K(s, t) - Dot(Cross(s), Solve(Cross(t))));
  }
  double Std(double s) const { return std::sqrt(std::max(0.0, Cov(s, s))); }

  // ∫_0^D k0(t) dt = (2 − (2 + λD) e^{−λD}) / λ (D >= 0).
  Quad F(Quad d) const { return (2 - (2 + lambda * d) * ExpNeg(lambda * d)) / lambda; }
  // Work (22)-(23) over [from, to]: v_i = a² ∫ k0(s, x_i) ds, ∫∫ k0 = 2 (2L/λ − (3 − (3 + λL) e^{−λL})/λ²).
  gp::WorkStats Work(double from_m, double to_m) const {
    const Quad from = from_m, to = to_m, length = to - from;
    std::vector<Quad> v;
    for (Quad xi : x) {
      Quad integral;
      if (uniform) {
        integral = length;
      } else if (xi <= from) {
        integral = F(to - xi) - F(from - xi);
      } else if (xi >= to) {
        integral = F(xi - from) - F(xi - to);
      } else {
        integral = F(xi - from) + F(to - xi);
      }
      v.push_back(amp * amp * integral);
    }
    const Quad ll = lambda * length;
    const Quad prior = uniform ? length * length
                               : 2 * (2 * length / lambda - (3 - (3 + ll) * ExpNeg(ll)) / (lambda * lambda));
    const Quad m = mean * length + Dot(v, alpha);
    const Quad var = amp * amp * prior - Dot(v, Solve(v));
    return {kG * static_cast<double>(m), kG * std::sqrt(std::max(0.0, static_cast<double>(var)))};
  }
};

// Absolute tolerance only (Approx's default relative one, ~1e-5, would hide differences).
Approx Near(double v, double margin) {
  return Approx(v).epsilon(0.0).margin(margin);
}

gp::FrictionModelOptions Prior(bool uniform) {
  gp::FrictionModelOptions o;
  o.envelope.lower = kLower;
  o.envelope.upper = kUpper;
  o.length_scale_m = kLength_m;
  o.spatially_uniform = uniform;
  return o;
}

// Ordinary observations on a 0.5 m grid (so some share a position) plus near-exact ones:
// conflicting pairs at −15 m and 48.5 m (μ = 1.96, far above the envelope, against 0.70, and
// an ordinary 0.80), an agreeing pair at 20 m, a pair of unequal tiny noises at 75 m, single
// ones at 100 m and 130 m. Sorted by position (stable: ties keep this order).
std::vector<gp::FrictionObservation> IllConditioned(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> cell(-40, 300);
  std::uniform_real_distribution<double> mu(0.5, 1.0), noise(0.01, 0.08);
  std::vector<gp::FrictionObservation> obs = {{-15.0, 0.75, 1e-12}, {-15.0, 0.85, 1e-12}, {48.5, 1.96, 1e-12},
                                              {48.5, 0.70, 1e-12},  {48.5, 0.80, 0.03},   {20.0, 0.90, 1e-12},
                                              {20.0, 0.90, 1e-12},  {75.0, 0.70, 1e-12},  {75.0, 0.90, 3e-12},
                                              {100.0, 0.65, 1e-12}, {130.0, 0.95, 1e-12}};
  for (int i = 0; i < 40; ++i) obs.push_back({0.5 * cell(rng), mu(rng), noise(rng)});
  std::stable_sort(obs.begin(), obs.end(), [](const auto& a, const auto& b) { return a.at_m < b.at_m; });
  return obs;
}

std::vector<double> Queries(double from_m, std::uint64_t seed) {
  std::vector<double> s = {-15.0, 20.0, 48.5, 75.0, 100.0, 130.0, 48.4, 48.6, 49.0, 75.25, 160.0, 260.0};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> q(from_m, 200.0);
  for (int k = 0; k < 30; ++k) s.push_back(q(rng));
  s.erase(std::remove_if(s.begin(), s.end(), [&](double v) { return v < from_m; }), s.end());
  return s;
}

// Every query of `post` at s >= from against the dense posterior: mean to 1e-10 (μ is of
// order 1; the conflicting near-exact pairs make it steep around them), std to 1e-13 and
// covariance to 1e-14 absolute, and at the near-exact observations the std to 1e-9 relative
// (it is ~1e-12 there, so an absolute margin would say nothing).
void CheckAgainstDense(const gp::PlanningPosterior& post, const DenseQuad& dense, double from_m) {
  const std::vector<double> s = Queries(from_m, 7);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double t = s[(k * 7 + 3) % s.size()];
    INFO("s = " << s[k] << ", t = " << t);
    CHECK(std::isfinite(post.Mean(s[k])));
    CHECK(post.Mean(s[k]) == Near(dense.Mean(s[k]), 1e-10));
    CHECK(post.Std(s[k]) == Near(dense.Std(s[k]), 1e-13));
    CHECK(post.Covariance(s[k], t) == Near(dense.Cov(s[k], t), 1e-14));
  }
  for (double x : {-15.0, 20.0, 48.5, 75.0, 100.0, 130.0}) {
    if (x < from_m) continue;
    INFO("at the near-exact observation " << x);
    REQUIRE(dense.Std(x) < 1e-11);
    CHECK(post.Std(x) == Approx(dense.Std(x)).epsilon(1e-9));
  }
}

// The friction work (22)-(23) over tails and stretches across the near-exact observations:
// mean to 1e-10 and std to 1e-9 relative (the std is ~1e-10 J/kg where z is pinned).
void CheckWork(const gp::PlanningPosterior& post, const DenseQuad& dense, double from_m) {
  for (auto [a, b] : {std::pair{from_m, from_m + 10.0}, std::pair{40.0, 100.0}, std::pair{47.0, 49.0},
                      std::pair{48.5, 80.0}, std::pair{120.0, 200.0}}) {
    if (a < from_m) continue;
    INFO("work on [" << a << ", " << b << "]");
    const gp::WorkStats w = post.Work(a, b), d = dense.Work(a, b);
    CHECK(w.mean_J_per_kg == Approx(d.mean_J_per_kg).epsilon(1e-10));
    CHECK(w.std_J_per_kg == Approx(d.std_J_per_kg).epsilon(1e-9));
  }
}

}  // namespace

TEST_CASE("near-exact observations at repeated positions with conflicting values give the dense posterior") {
  for (bool uniform : {false, true}) {
    INFO("uniform " << uniform);
    const std::vector<gp::FrictionObservation> obs = IllConditioned(29);
    gp::FrictionModelOptions o = Prior(uniform);
    o.observations = obs;
    const gp::FrictionField field(o);
    const DenseQuad dense(obs, uniform);
    const gp::PlanningPosterior post = field.Posterior(0.0);
    CheckAgainstDense(post, dense, -40.0);
    CheckWork(post, dense, -40.0);
    if (!uniform) {
      // At 48.5 m two observations of equal tiny noise, 1.96 and 0.70, dominate: the
      // posterior is their mean, pinned to ~1e-12 (the 0.03 one and the neighbours weigh
      // ~1e-21 against them); at 75 m the weights are 1 : 1/9.
      CHECK(post.Mean(48.5) == Near(1.33, 1e-9));
      CHECK(post.Mean(75.0) == Near((0.70 + 0.90 / 9.0) / (1.0 + 1.0 / 9.0), 1e-9));
      CHECK(post.Std(48.5) == Approx(1e-12 / std::sqrt(2.0)).epsilon(1e-6));
    }
  }
}

TEST_CASE("the Kalman-filtered state of near-exact conflicting observations stays positive and exact") {
  for (bool uniform : {false, true}) {
    for (double cut : {-15.0, 20.0, 48.5, 75.0, 130.0}) {
      INFO("uniform " << uniform << ", filtered up to " << cut);
      const std::vector<gp::FrictionObservation> obs = IllConditioned(31);
      gp::FrictionField field(Prior(uniform));
      gp::ObservationFilter filter(field);
      std::vector<gp::FrictionObservation> rest;
      for (const auto& ob : obs) {
        if (ob.at_m <= cut && rest.empty()) {
          filter.Add(ob);
        } else {
          rest.push_back(ob);
        }
      }
      const gp::internal::StatePrior state = filter.state();
      REQUIRE(state.active);
      CHECK(state.cov.a00 > 0.0);
      CHECK(state.cov.a00 < 1e-20);  // the last filtered position carries a near-exact observation
      CHECK(state.cov.a00 * state.cov.a11 - state.cov.a01 * state.cov.a01 >= 0.0);
      REQUIRE_NOTHROW(field.ReplaceObservations(rest, state));
      const double x0 = filter.last_m();
      const gp::PlanningPosterior post = field.Posterior(x0 + 5.0);
      const DenseQuad dense(obs, uniform);
      CheckAgainstDense(post, dense, x0);
      CheckWork(post, dense, x0);
    }
  }
}

TEST_CASE("a noise whose square underflows is an exact observation, not a failure") {
  // (1e-200 / a)² is 0 in double; the normalised noise variance is taken as 1e-200
  // (kMinNoiseVariance), which is exact for every purpose: the posterior equals that of a
  // noise of 1e-100 (normalised variance ~1e-198, above the floor) to rounding, here with
  // two such observations at one place in conflict.
  for (bool uniform : {false, true}) {
    INFO("uniform " << uniform);
    std::vector<gp::FrictionObservation> tiny = {
        {10.0, 0.7, 0.02}, {30.0, 0.9, 1e-200}, {30.0, 0.6, 1e-200}, {45.0, 0.8, 0.05}};
    std::vector<gp::FrictionObservation> small = tiny;
    for (auto& o : small) o.noise_std = o.noise_std < 1e-100 ? 1e-100 : o.noise_std;
    gp::FrictionModelOptions a = Prior(uniform), b = Prior(uniform);
    a.observations = tiny;
    b.observations = small;
    const gp::FrictionField fa(a), fb(b);
    const gp::PlanningPosterior pa = fa.Posterior(0.0), pb = fb.Posterior(0.0);
    for (double s : {0.0, 10.0, 29.0, 30.0, 31.0, 60.0}) {
      INFO("s = " << s);
      CHECK(std::isfinite(pa.Mean(s)));
      CHECK(pa.Mean(s) == Near(pb.Mean(s), 1e-12));
      CHECK(pa.Std(s) == Near(pb.Std(s), 1e-12));
    }
    CHECK(pa.Mean(30.0) == Near(0.75, 1e-12));
    CHECK(pa.Work(20.0, 60.0).std_J_per_kg == Near(pb.Work(20.0, 60.0).std_J_per_kg, 1e-12));
    // The same through the Kalman filter.
    gp::FrictionField f(Prior(uniform));
    gp::ObservationFilter filter(f);
    for (const auto& o : tiny) REQUIRE_NOTHROW(filter.Add(o));
    REQUIRE_NOTHROW(f.ReplaceObservations({}, filter.state()));
    CHECK(f.Posterior(50.0).Mean(50.0) == Near(pa.Mean(50.0), 1e-12));
  }
}

TEST_CASE("random near-exact, repeated and almost repeated observations always give a finite posterior") {
  // Positions 1e-9 m apart are as legal as equal ones but condition the posterior far worse
  // than any tolerance could follow; what must hold is finiteness, a non-negative variance
  // and a filtered state that ReplaceObservations accepts.
  std::mt19937_64 rng(2024);
  std::uniform_int_distribution<int> site(0, 6), kind(0, 3), jitter(0, 2);
  std::uniform_real_distribution<double> mu(0.1, 2.0);
  const double sites[] = {-12.0, 0.0, 0.5, 20.0, 48.5, 49.0, 90.0};
  const double noises[] = {1e-200, 1e-12, 1e-6, 0.02};
  const double jitters[] = {0.0, 1e-9, 1e-6};
  for (int round = 0; round < 60; ++round) {
    const bool uniform = round % 4 == 3;
    std::vector<gp::FrictionObservation> obs;
    for (int i = 0; i < 12; ++i)
      obs.push_back({sites[site(rng)] + jitters[jitter(rng)], mu(rng), noises[kind(rng)]});
    std::stable_sort(obs.begin(), obs.end(), [](const auto& a, const auto& b) { return a.at_m < b.at_m; });
    INFO("round " << round << ", uniform " << uniform);
    gp::FrictionModelOptions o = Prior(uniform);
    o.observations = obs;
    const gp::FrictionField explicit_field(o);
    gp::FrictionField filtered(Prior(uniform));
    gp::ObservationFilter filter(filtered);
    std::vector<gp::FrictionObservation> rest;
    for (const auto& ob : obs) {
      if (ob.at_m <= 20.0 && rest.empty()) {
        filter.Add(ob);
      } else {
        rest.push_back(ob);
      }
    }
    REQUIRE_NOTHROW(filtered.ReplaceObservations(rest, filter.state()));
    const double x0 = filter.count() > 0 ? filter.last_m() : -20.0;
    for (const gp::PlanningPosterior& post : {explicit_field.Posterior(x0), filtered.Posterior(x0)}) {
      for (double s : {x0, 20.0, 48.5, 48.5 + 1e-9, 49.0, 60.0, 150.0}) {
        if (s < x0) continue;
        INFO("s = " << s);
        const double m = post.Mean(s), sd = post.Std(s), c = post.Covariance(s, s);
        CHECK(std::isfinite(m));
        CHECK(std::isfinite(sd));
        CHECK(sd >= 0.0);
        CHECK(std::isfinite(c));
      }
      const gp::WorkStats w = post.Work(x0, 100.0);
      CHECK(std::isfinite(w.mean_J_per_kg));
      CHECK(std::isfinite(w.std_J_per_kg));
    }
  }
}
