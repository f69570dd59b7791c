// Tests of the standard normal CDF / quantile (gp/normal.h) against tabulated values
// and of the portable normal generator (gp/normal_rng.h).
#include "gp/normal.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

#include "gp/normal_rng.h"

using fasp::gp::NormalCdf;
using fasp::gp::NormalQuantile;

namespace {

struct Pair {
  double x;
  double value;
};

// Φ(x) to 17 significant digits (standard normal tables; recomputed with 90-digit
// arithmetic from the Taylor series of the error function).
const Pair kCdfTable[] = {
    {-8.0, 6.22096057427178387e-16},
    {-5.0, 2.86651571879193912e-07},
    {-3.0, 1.34989803163009458e-03},
    {-1.5, 6.68072012688580713e-02},
    {-1.0, 1.58655253931457046e-01},
    {-0.5, 3.08537538725986882e-01},
    {0.0, 0.5},
    {0.3, 6.17911422188952675e-01},
    {1.0, 8.41344746068542926e-01},
    {2.0, 9.77249868051820791e-01},
    {3.0, 9.98650101968369897e-01},
    {5.0, 9.99999713348428076e-01},
};

// z_p = Φ^{-1}(p) to 17 significant digits.
const Pair kQuantileTable[] = {
    {1e-15, -7.94134532617099698e+00},
    {1e-10, -6.36134090240405659e+00},
    {1e-6, -4.75342430882289868e+00},
    {0.001, -3.09023230616781364e+00},
    {0.01, -2.32634787404084120e+00},
    {0.025, -1.95996398454005427e+00},
    {0.05, -1.64485362695147264e+00},
    {0.1, -1.28155156554460037e+00},
    {0.25, -6.74489750196081705e-01},
    {0.4, -2.53347103135799778e-01},
    {0.5, 0.0},
    {0.6, 2.53347103135799778e-01},
    {0.75, 6.74489750196081705e-01},
    {0.9, 1.28155156554460037e+00},
    {0.95, 1.64485362695147264e+00},
    {0.975, 1.95996398454005427e+00},
    {0.99, 2.32634787404084120e+00},
    {0.999, 3.09023230616781364e+00},
    {0.999999, 4.75342430882289868e+00},
};

}  // namespace

TEST_CASE("normal CDF matches tabulated values to 1e-12 relative") {
  for (const Pair& p : kCdfTable) {
    INFO("x = " << p.x);
    CHECK(std::fabs(NormalCdf(p.x) - p.value) <= 1e-12 * p.value);
  }
}

TEST_CASE("normal quantile (AS241) matches tabulated values to 1e-12") {
  for (const Pair& p : kQuantileTable) {
    INFO("p = " << p.x);
    // Near p = 1 the input itself carries a relative error of 1e-16/(1 − p).
    const double input_error = 1.2e-16 * p.x / std::min(p.x, 1.0 - p.x);
    CHECK(std::fabs(NormalQuantile(p.x) - p.value) <=
          1e-12 * std::max(1.0, std::fabs(p.value)) + input_error);
  }
}

TEST_CASE("normal quantile inverts the CDF across all three AS241 regions") {
  // Central region, intermediate tail (r <= 5) and far tail (r > 5, p < ~1.4e-11).
  for (double p : {1e-300, 1e-100, 1e-30, 1e-12, 3e-11, 1e-5, 0.02, 0.07, 0.3, 0.5, 0.55, 0.8, 0.92, 0.97}) {
    INFO("p = " << p);
    const double z = NormalQuantile(p);
    // A relative error δ in z moves Φ by about z²·δ relative in the tails.
    CHECK(std::fabs(NormalCdf(z) - p) <= 1e-14 * (1.0 + z * z) * p);
  }
  CHECK(NormalQuantile(0.3) == Approx(-NormalQuantile(0.7)).epsilon(1e-15));
}

TEST_CASE("normal quantile rejects probabilities outside (0, 1)") {
  for (double p : {0.0, 1.0, -0.1, 1.5, std::nan("")}) {
    CHECK_THROWS_AS(NormalQuantile(p), std::domain_error);
  }
  CHECK_THROWS_WITH(NormalQuantile(1.5), Catch::Contains("1.5"));
}

TEST_CASE("normal generator is deterministic, seed dependent and standard normal") {
  fasp::gp::NormalRng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a();
    CHECK(x == b());
    differs = differs || x != c();
  }
  CHECK(differs);

  // Moments over 200k draws: mean 0 ± 3·SE, variance 1 ± 3·SE, kurtosis 3.
  fasp::gp::NormalRng rng(7);
  const int n = 200000;
  double s1 = 0, s2 = 0, s4 = 0;
  int below = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng();
    s1 += x;
    s2 += x * x;
    s4 += x * x * x * x;
    below += x < -1.0;
  }
  const double mean = s1 / n, var = s2 / n - mean * mean;
  CHECK(std::fabs(mean) < 3.0 / std::sqrt(n));
  CHECK(std::fabs(var - 1.0) < 3.0 * std::sqrt(2.0 / n));
  CHECK(std::fabs(s4 / n - 3.0) < 3.0 * std::sqrt(96.0 / n));
  const double p = NormalCdf(-1.0);
  CHECK(std::fabs(static_cast<double>(below) / n - p) < 3.0 * std::sqrt(p * (1 - p) / n));
}
