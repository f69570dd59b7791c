// Tests of the stopping risk and safe speed (19)-(26) (gp/stopping_risk.h).
#include "gp/stopping_risk.h"

#include <cmath>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "gp/normal.h"

namespace gp = fasp::gp;

namespace {
constexpr double kKph = 1.0 / 3.6;
}

TEST_CASE("risk at the safe speed returns the risk level (round trip) for several ε") {
  gp::FrictionModelOptions o;  // §IX damp asphalt: 0.6 .. 1.0, spatially uniform
  o.spatially_uniform = true;
  const gp::WorkStats w = gp::FrictionField(o).Work(50.0, 80.0, 50.0);  // S* = 30 m
  const double vf = 5.0 * kKph;
  for (double eps : {0.01, 0.05, 0.1, 0.5, 0.9, 0.99}) {
    INFO("eps = " << eps);
    const auto v = gp::MaxSafeSpeed(w, vf, eps);
    REQUIRE(v.has_value());
    CHECK(gp::StoppingRisk(w, *v, vf) == Approx(eps).epsilon(1e-12));
    // (26) holds with equality.
    CHECK(*v * *v == Approx(vf * vf + 2 * (w.mean_J_per_kg - gp::NormalQuantile(1 - eps) * w.std_J_per_kg))
                         .epsilon(1e-14));
    // Faster is riskier, slower is safer.
    CHECK(gp::StoppingRisk(w, *v + 0.1, vf) > eps);
    CHECK(gp::StoppingRisk(w, *v - 0.1, vf) < eps);
  }
  // ε = 50 %: the mean friction decides, V0² = Vf² + 2 g μ̄ L.
  CHECK(*gp::MaxSafeSpeed(w, vf, 0.5) == Approx(std::sqrt(vf * vf + 2 * 9.81 * 0.8 * 30.0)).epsilon(1e-14));
}

TEST_CASE("infeasible when the quantile work is not positive") {
  const gp::WorkStats w{10.0, 20.0};
  CHECK_FALSE(gp::MaxSafeSpeed(w, 1.0, 0.1).has_value());  // 10 − 1.28·20 < 0
  CHECK(gp::MaxSafeSpeed(w, 1.0, 0.9).has_value());
}

TEST_CASE("degenerate cases: no uncertainty, no braking needed") {
  const gp::WorkStats exact{100.0, 0.0};
  CHECK(gp::StoppingRisk(exact, std::sqrt(2 * 99.0), 0.0) == 0.0);
  CHECK(gp::StoppingRisk(exact, std::sqrt(2 * 101.0), 0.0) == 1.0);
  CHECK(gp::StoppingRisk(gp::WorkStats{100.0, 5.0}, 3.0, 3.0) == 0.0);
  CHECK(gp::StoppingRisk(gp::WorkStats{100.0, 5.0}, 2.0, 3.0) == 0.0);
  CHECK(*gp::MaxSafeSpeed(exact, 0.0, 0.01) == Approx(std::sqrt(200.0)));
}

TEST_CASE("bad arguments throw naming the argument") {
  const gp::WorkStats w{100.0, 5.0};
  CHECK_THROWS_WITH(gp::MaxSafeSpeed(w, 1.0, 1.5), Catch::Contains("risk = 1.5"));
  CHECK_THROWS_AS(gp::MaxSafeSpeed(w, 1.0, 0.0), std::invalid_argument);
  CHECK_THROWS_WITH(gp::StoppingRisk(w, -1.0, 0.0), Catch::Contains("speed_mps = -1"));
  CHECK_THROWS_AS(gp::StoppingRisk(gp::WorkStats{1.0, -1.0}, 1.0, 0.0), std::invalid_argument);
}

TEST_CASE("the paper's 3 % example: 70 km/h over 30 m on damp asphalt is ~3 % with the Matérn kernel") {
  // §IX: "70 km/h corresponds to an approximate 3% stopping risk over 30 m for the
  // considered uncertainty profile" (0.6 .. 1.0, V_f = 5 km/h). The Matérn-3/2 reading
  // (ℓ = 15 m, §V-c) reproduces it; the spatially uniform one (k0 ≡ 1) gives ~5.7 %.
  const double vf = 5.0 * kKph, v0 = 70.0 * kKph, g = 9.81;
  gp::FrictionModelOptions o;  // 0.6 .. 1.0, ℓ = 15 m
  o.spatially_uniform = false;
  const gp::WorkStats w = gp::FrictionField(o).Work(50.0, 80.0, 50.0);
  // Independent: σ_W² = g² a0² · 2∫_0^L (L − r)(1 + λr)e^{−λr} dr, Simpson's rule.
  const double a0 = 0.2 / 1.959963984540054, lambda = std::sqrt(3.0) / 15.0, length = 30.0;
  const int cells = 6000;
  double sum = 0.0;
  for (int k = 0; k <= cells; ++k) {
    const double r = length * k / cells;
    sum += (k == 0 || k == cells ? 1.0 : (k % 2 ? 4.0 : 2.0)) * (length - r) * (1.0 + lambda * r) *
           std::exp(-lambda * r);
  }
  const double sigma = g * a0 * std::sqrt(2.0 * sum * (length / cells) / 3.0);
  CHECK(w.std_J_per_kg == Approx(sigma).epsilon(1e-9));
  CHECK(w.std_J_per_kg == Approx(24.9).margin(0.05));
  const double risk = gp::StoppingRisk(w, v0, vf);
  const double by_hand =
      0.5 * std::erfc(-((0.5 * (v0 * v0 - vf * vf) - g * 0.8 * length) / sigma) / std::sqrt(2.0));
  CHECK(risk == Approx(by_hand).epsilon(1e-9));
  CHECK(risk == Approx(0.029).margin(0.001));
  // The uniform reading does not reproduce the paper's number.
  o.spatially_uniform = true;
  const double uniform = gp::StoppingRisk(gp::FrictionField(o).Work(50.0, 80.0, 50.0), v0, vf);
  CHECK(uniform == Approx(0.057).margin(0.001));
}
