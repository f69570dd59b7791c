// Exact derivatives of the NLP form of (40) (mpc_nlp_internal) against central finite
// differences at random points: every Jacobian entry and every Hessian-of-the-Lagrangian
// entry (1e-6 relative), and that no nonzero lies outside the declared sparsity.
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "controller/mpc_nlp_internal.h"
#include "mpc_test_util.h"

namespace fc = fasp::controller;
namespace fi = fasp::controller::internal;

namespace {

// Relative comparison with a small absolute floor for entries that are ~0.
bool Close(double analytic, double fd, double rel = 1e-6) {
  return std::abs(analytic - fd) <= rel * std::max(std::abs(analytic), 1e-2);
}

fc::MpcProblem RandomProblem(std::mt19937_64& rng, fc::TerminalKind kind) {
  std::uniform_real_distribution<double> mu(0.15, 1.0), vref(10.0, 25.0);
  auto p = fc::testing::UniformProblem(0.6, 14.0, -1.5);
  p.Resize(8);
  p.drag_per_m = 1e-3;
  for (int i = 0; i <= p.intervals; ++i) {
    p.mu_lower[i] = mu(rng);
    p.ref_speed_mps[i] = vref(rng);
    p.max_speed_mps[i] = p.ref_speed_mps[i] + 3.0;
  }
  p.terminal = kind;
  p.terminal_speed_sq_bound = 150.0;
  p.stop_node = 5;
  p.stop_speed_mps = 1.4;
  return p;
}

std::vector<double> RandomPoint(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> v(6.0, 25.0), a(-5.0, 2.0), u(-6.0, 6.0), e(0.0, 1.0);
  std::vector<double> x(4 * n);
  for (int i = 0; i < n; ++i) {
    x[fi::MpcNlp::U(i)] = u(rng);
    x[fi::MpcNlp::E(i)] = e(rng);
    x[fi::MpcNlp::V(i + 1)] = v(rng);
    x[fi::MpcNlp::A(i + 1)] = a(rng);
  }
  return x;
}

}  // namespace

TEST_CASE("NLP Jacobian and Lagrangian Hessian match finite differences entry by entry") {
  std::mt19937_64 rng(20240611);
  for (auto kind :
       {fc::TerminalKind::kNone, fc::TerminalKind::kTailBound, fc::TerminalKind::kInHorizonStop}) {
    for (int trial = 0; trial < 4; ++trial) {
      const auto p = RandomProblem(rng, kind);
      fi::MpcNlp nlp;
      nlp.Setup(p);
      const int nv = nlp.num_variables(), m = nlp.num_constraints();
      std::vector<double> x = RandomPoint(rng, p.intervals);
      std::vector<double> lambda(m);
      std::uniform_real_distribution<double> lam(-2.0, 2.0);
      for (double& l : lambda) l = lam(rng);
      const double sigma = 0.7;

      // Dense analytic Jacobian from the sparse triplets.
      const int nj = nlp.jacobian_nonzeros();
      std::vector<int> jr(nj), jc(nj);
      std::vector<double> jv(nj);
      nlp.JacobianStructure(jr.data(), jc.data());
      nlp.Jacobian(x.data(), jv.data());
      std::vector<double> jac(static_cast<std::size_t>(m) * nv, 0.0);
      for (int k = 0; k < nj; ++k) jac[static_cast<std::size_t>(jr[k]) * nv + jc[k]] += jv[k];

      // Dense analytic Hessian (lower triangle mirrored).
      const int nh = nlp.hessian_nonzeros();
      std::vector<int> hr(nh), hc(nh);
      std::vector<double> hv(nh);
      nlp.HessianStructure(hr.data(), hc.data());
      nlp.Hessian(x.data(), sigma, lambda.data(), hv.data());
      std::vector<double> hess(static_cast<std::size_t>(nv) * nv, 0.0);
      for (int k = 0; k < nh; ++k) {
        REQUIRE(hr[k] >= hc[k]);
        hess[static_cast<std::size_t>(hr[k]) * nv + hc[k]] += hv[k];
        if (hr[k] != hc[k]) hess[static_cast<std::size_t>(hc[k]) * nv + hr[k]] += hv[k];
      }

      // Gradient of the Lagrangian σ f + λᵀ g, analytically, at a point.
      auto lagrangian_gradient = [&](const std::vector<double>& xx, std::vector<double>* out) {
        fi::MpcNlp local;
        local.Setup(p);
        std::vector<double> grad(nv), vals(nj);
        local.Gradient(xx.data(), grad.data());
        local.Jacobian(xx.data(), vals.data());
        out->assign(nv, 0.0);
        for (int j = 0; j < nv; ++j) (*out)[j] = sigma * grad[j];
        for (int k = 0; k < nj; ++k) (*out)[jc[k]] += lambda[jr[k]] * vals[k];
      };

      std::vector<double> gp(m), gm(m), lp, lm, gradf(nv);
      nlp.Gradient(x.data(), gradf.data());
      for (int j = 0; j < nv; ++j) {
        const double h = 1e-5 * (1.0 + std::abs(x[j]));
        std::vector<double> xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        nlp.Constraints(xp.data(), gp.data());
        nlp.Constraints(xm.data(), gm.data());
        for (int r = 0; r < m; ++r) {
          const double fd = (gp[r] - gm[r]) / (2.0 * h);
          INFO("terminal " << static_cast<int>(kind) << " jac(" << r << "," << j << ")");
          CHECK(Close(jac[static_cast<std::size_t>(r) * nv + j], fd));
        }
        const double fdf = (nlp.Objective(xp.data()) - nlp.Objective(xm.data())) / (2.0 * h);
        INFO("grad " << j);
        CHECK(Close(gradf[j], fdf));
        lagrangian_gradient(xp, &lp);
        lagrangian_gradient(xm, &lm);
        for (int r = 0; r < nv; ++r) {
          const double fd = (lp[r] - lm[r]) / (2.0 * h);
          INFO("terminal " << static_cast<int>(kind) << " hess(" << r << "," << j << ")");
          CHECK(Close(hess[static_cast<std::size_t>(r) * nv + j], fd));
        }
      }
    }
  }
}

TEST_CASE("Jet2 second derivatives of the RK4 step match finite differences") {
  const auto p = fc::testing::UniformProblem(0.6, 14.0);
  const double x0[3] = {11.0, -2.5, -4.0};
  fi::Jet2 jv, ja;
  fi::Rk4(p.drag_per_m, p.lag_s, p.step_m, fi::Jet2::Variable(x0[0], 0), fi::Jet2::Variable(x0[1], 1),
          fi::Jet2::Variable(x0[2], 2), &jv, &ja);
  auto value = [&](const double* y, int out) {
    double vn, an;
    fi::Rk4(p.drag_per_m, p.lag_s, p.step_m, y[0], y[1], y[2], &vn, &an);
    return out == 0 ? vn : an;
  };
  const double h = 1e-4;
  int k = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j <= i; ++j, ++k) {
      for (int out = 0; out < 2; ++out) {
        double y[4][3];
        for (auto& row : y)
          for (int c = 0; c < 3; ++c) row[c] = x0[c];
        y[0][i] += h;
        y[0][j] += h;
        y[1][i] += h;
        y[1][j] -= h;
        y[2][i] -= h;
        y[2][j] += h;
        y[3][i] -= h;
        y[3][j] -= h;
        const double fd =
            (value(y[0], out) - value(y[1], out) - value(y[2], out) + value(y[3], out)) / (4.0 * h * h);
        const double an = out == 0 ? jv.h[k] : ja.h[k];
        INFO("out " << out << " h(" << i << "," << j << ")");
        CHECK(an == Approx(fd).epsilon(1e-5).margin(1e-7));
      }
    }
  }
}
