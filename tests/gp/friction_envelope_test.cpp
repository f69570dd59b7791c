// Tests of the perception envelopes with sigmoid steps (gp/friction_envelope.h, §V-A,
// (8)-(9)) and their validation.
#include "gp/friction_envelope.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <catch2/catch.hpp>

namespace gp = fasp::gp;

namespace {

gp::FrictionEnvelope SnowToIce() {
  gp::FrictionEnvelope env;
  env.lower = 0.3;
  env.upper = 0.5;
  env.steps.push_back({200.0, 5.0, 0.1, 0.3});
  env.steps.push_back({300.0, 0.0, 0.5, 0.9});
  return env;
}

}  // namespace

TEST_CASE("default envelope is valid") {
  CHECK_NOTHROW(gp::FrictionEnvelope{}.Validate());
}

TEST_CASE("envelopes follow the sigmoid formula and hard steps take the new value at at_m") {
  const gp::FrictionEnvelope env = SnowToIce();
  CHECK(env.Lower(0.0) == Approx(0.3).epsilon(1e-15));
  CHECK(env.Lower(200.0) == Approx(0.2).epsilon(1e-15));  // half-way up the sigmoid
  const double sig = 1.0 / (1.0 + std::exp(-(210.0 - 200.0) / 5.0));
  CHECK(env.Lower(210.0) == Approx(0.3 + (0.1 - 0.3) * sig).epsilon(1e-15));
  CHECK(env.Upper(210.0) == Approx(0.5 + (0.3 - 0.5) * sig).epsilon(1e-15));
  // 100 m past the sigmoid centre (20 widths) it is within e^{-20} of its end value.
  CHECK(env.Lower(299.999) == Approx(0.1).epsilon(1e-8));
  CHECK(env.Lower(300.0) == Approx(0.5).epsilon(1e-8));
  CHECK(env.Upper(300.0) == Approx(0.9).epsilon(1e-8));
  CHECK(env.Mid(100.0) == Approx(0.4));
  CHECK(env.HalfWidth(100.0) == Approx(0.1));
  CHECK(env.HalfWidth(400.0) == Approx(0.2));
}

TEST_CASE("closed-form integral of the mean matches fine quadrature") {
  const gp::FrictionEnvelope env = SnowToIce();
  for (auto [a, b] :
       {std::pair{0.0, 100.0}, {150.0, 260.0}, {190.0, 330.0}, {305.0, 310.0}, {-50.0, 600.0}}) {
    // Midpoint rule on each side of the hard step at 300 m (smooth there, O(h²)).
    auto midpoint = [&](double lo, double hi) {
      if (!(hi > lo)) return 0.0;
      const int n = 100000;
      const double h = (hi - lo) / n;
      double sum = 0.0;
      for (int i = 0; i < n; ++i) sum += env.Mid(lo + (i + 0.5) * h);
      return sum * h;
    };
    const double reference = midpoint(a, std::min(b, 300.0)) + midpoint(std::max(a, 300.0), b);
    INFO("[" << a << ", " << b << "]");
    CHECK(env.MidIntegral(a, b) == Approx(reference).epsilon(1e-9));
  }
  CHECK(env.MidIntegral(5.0, 5.0) == 0.0);
  CHECK(env.MidIntegral(6.0, 5.0) == 0.0);
  CHECK(gp::SigmoidStepIntegral(1000.0, 1010.0, 0.0, 2.0) == Approx(10.0).epsilon(1e-15));
}

TEST_CASE("envelope validation names the field, its value and the range") {
  gp::FrictionEnvelope env = SnowToIce();
  env.steps[1].at_m = 150.0;
  CHECK_THROWS_WITH(env.Validate(), "steps[1].at_m must be greater than steps[0].at_m (150 <= 200)");
  env = SnowToIce();
  env.lower = 0.0;
  CHECK_THROWS_WITH(env.Validate(), Catch::Contains("lower = 0") && Catch::Contains("> 0"));
  env = SnowToIce();
  env.lower = 0.6;
  CHECK_THROWS_WITH(env.Validate(), Catch::Contains("lower must be <= upper (0.6 > 0.5)"));
  env = SnowToIce();
  env.steps[0].width_m = -1.0;
  CHECK_THROWS_WITH(env.Validate(), Catch::Contains("steps[0].width_m = -1"));
  env = SnowToIce();
  env.steps[1].upper = 0.4;
  CHECK_THROWS_WITH(env.Validate(), Catch::Contains("steps[1].lower must be <= steps[1].upper (0.5 > 0.4)"));
  env = SnowToIce();
  env.upper = std::nan("");
  CHECK_THROWS_AS(env.Validate(), std::invalid_argument);
}

TEST_CASE("sigmoid step equals 1/(1 + exp(-(s - at)/w)) bit for bit, tails included") {
  // SigmoidStep answers its far tails without the exp; the values must be the formula's.
  const double at = 150.0;
  for (double w : {0.5, 2.0, 5.0, 37.0}) {
    for (double x = -800.0; x <= 800.0; x += 0.37) {
      const double s = at - x * w;  // so that −(s − at)/w is x up to rounding
      const double formula = 1.0 / (1.0 + std::exp(-(s - at) / w));
      CHECK(gp::SigmoidStep(s, at, w) == formula);
    }
    // Around the shortcut thresholds, in steps of a few ulp of the argument.
    for (double x0 : {-40.0, 710.0}) {
      for (int k = -50; k <= 50; ++k) {
        const double s = at - (x0 + k * 1e-9) * w;
        CHECK(gp::SigmoidStep(s, at, w) == 1.0 / (1.0 + std::exp(-(s - at) / w)));
      }
    }
  }
  // Repeated and alternating arguments (the function keeps its last argument per thread).
  for (double s : {140.0, 140.0, 151.0, 140.0, 151.0, 151.0, 149.5, 149.5}) {
    for (double w : {2.0, 3.0, 2.0}) {
      CHECK(gp::SigmoidStep(s, at, w) == 1.0 / (1.0 + std::exp(-(s - at) / w)));
      CHECK(gp::SigmoidStep(s, at + 1.0, w) == 1.0 / (1.0 + std::exp(-(s - (at + 1.0)) / w)));
    }
  }
  CHECK(std::isnan(gp::SigmoidStep(std::nan(""), at, 2.0)));
  CHECK(std::isnan(gp::SigmoidStep(std::nan(""), at, 2.0)));
  CHECK(gp::SigmoidStep(1e300, at, 2.0) == 1.0);
  CHECK(gp::SigmoidStep(-1e300, at, 2.0) == 0.0);
}
