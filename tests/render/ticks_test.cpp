// Nice ticks (render/ticks.h): 1-2-5 steps, ranges tiny, huge, negative and degenerate.
#include "render/ticks.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include <catch2/catch.hpp>

using fasp::render::FormatTickValue;
using fasp::render::MultiplierLabel;
using fasp::render::NiceStep;
using fasp::render::NiceTicks;
using fasp::render::TickSet;

namespace {

// Step is 1, 2 or 5 × 10^k.
bool IsOneTwoFive(double step) {
  const double mag = std::pow(10.0, std::floor(std::log10(step) + 1e-12));
  const double r = step / mag;
  return std::fabs(r - 1.0) < 1e-9 || std::fabs(r - 2.0) < 1e-9 || std::fabs(r - 5.0) < 1e-9 ||
         std::fabs(r - 10.0) < 1e-9;
}

// The properties every tick set must have for the range [lo, hi] (lo < hi).
void CheckSensible(const TickSet& t, double lo, double hi, int target) {
  INFO("range [" << lo << ", " << hi << "], step " << t.step);
  REQUIRE(t.values.size() == t.labels.size());
  CHECK(t.values.size() >= 2);
  CHECK(t.values.size() <= static_cast<std::size_t>(2 * target + 1));
  CHECK(IsOneTwoFive(t.step));
  const double eps = 1e-9 * (hi - lo);
  for (std::size_t i = 0; i < t.values.size(); ++i) {
    CHECK(t.values[i] >= lo - eps);
    CHECK(t.values[i] <= hi + eps);
    // On the step grid.
    const double k = t.values[i] / t.step;
    CHECK(std::fabs(k - std::round(k)) < 1e-6);
    if (i > 0) CHECK(t.values[i] - t.values[i - 1] == Approx(t.step).epsilon(1e-9));
  }
  // Labels are distinct (enough decimals) and short.
  std::set<std::string> unique(t.labels.begin(), t.labels.end());
  CHECK(unique.size() == t.labels.size());
  for (const auto& l : t.labels) CHECK(l.size() <= 10);
}

}  // namespace

TEST_CASE("nice ticks on the unit range are 0, 0.2, ..., 1") {
  const TickSet t = NiceTicks(0.0, 1.0, 6);
  CHECK(t.step == Approx(0.2));
  REQUIRE(t.values.size() == 6);
  CHECK(t.values.front() == 0.0);
  CHECK(t.values.back() == Approx(1.0));
  CHECK(t.labels.front() == "0.0");
  CHECK(t.labels.back() == "1.0");
  CHECK(t.exponent == 0);
}

TEST_CASE("nice ticks are sensible for ordinary, tiny, huge and negative ranges") {
  const double ranges[][2] = {{0.0, 1.0},      {0.0, 100.0}, {-3.0, 7.0},  {0.13, 0.97},  {0.0, 1e-9},
                              {-5e-10, 5e-10}, {0.0, 1e9},   {-2e5, 7e5},  {-7.3, -2.1},  {-50.0, -10.0},
                              {12.0, 12.5},    {0.0, 3.0e9}, {1e-3, 2e-3}, {-1e6, -9.9e5}};
  for (const auto& r : ranges) {
    for (int target : {3, 6, 10}) {
      CheckSensible(NiceTicks(r[0], r[1], target), r[0], r[1], target);
    }
  }
}

TEST_CASE("tiny and huge ranges use a common power-of-ten multiplier") {
  const TickSet tiny = NiceTicks(0.0, 1e-9, 6);
  CHECK(tiny.exponent == -9);
  CHECK(tiny.labels.back() == "1.0");
  const TickSet huge = NiceTicks(0.0, 1e9, 6);
  CHECK(huge.exponent == 9);
  CHECK(huge.labels.back() == "1.0");
  const TickSet mid = NiceTicks(0.0, 700.0, 6);
  CHECK(mid.exponent == 0);
  CHECK(MultiplierLabel(-9) ==
        "\xC3\x97"
        "10\xE2\x81\xBB\xE2\x81\xB9");  // ×10⁻⁹
  CHECK(MultiplierLabel(3) ==
        "\xC3\x97"
        "10\xC2\xB3");  // ×10³
}

TEST_CASE("negative tick labels use a minus sign and zero is never negative") {
  const TickSet t = NiceTicks(-1.0, 1.0, 5);
  bool saw_zero = false;
  for (std::size_t i = 0; i < t.values.size(); ++i) {
    if (t.values[i] < 0) CHECK(t.labels[i].rfind("\xE2\x88\x92", 0) == 0);  // U+2212
    if (t.values[i] == 0.0) {
      saw_zero = true;
      CHECK(t.labels[i] == "0.0");
    }
  }
  CHECK(saw_zero);
  CHECK(FormatTickValue(-1e-17, 2) == "0.00");
  CHECK(FormatTickValue(-2.5, 1) ==
        "\xE2\x88\x92"
        "2.5");
}

TEST_CASE("a zero-width range is widened around its value") {
  const TickSet at_zero = NiceTicks(0.0, 0.0, 6);
  CHECK(at_zero.values.front() >= -1.0);
  CHECK(at_zero.values.back() <= 1.0);
  CHECK(at_zero.values.size() >= 3);
  const TickSet at_five = NiceTicks(5.0, 5.0, 6);
  CHECK(at_five.values.front() < 5.0);
  CHECK(at_five.values.back() > 5.0);
  CheckSensible(at_five, 4.5, 5.5, 6);
}

TEST_CASE("reversed ranges give the same ticks") {
  const TickSet a = NiceTicks(10.0, -3.0, 6);
  const TickSet b = NiceTicks(-3.0, 10.0, 6);
  CHECK(a.values == b.values);
  CHECK(a.labels == b.labels);
}

TEST_CASE("nice ticks reject non-finite ranges and tiny targets") {
  CHECK_THROWS_AS(NiceTicks(0.0, INFINITY, 6), std::invalid_argument);
  CHECK_THROWS_AS(NiceTicks(NAN, 1.0, 6), std::invalid_argument);
  CHECK_THROWS_AS(NiceTicks(0.0, 1.0, 1), std::invalid_argument);
}

TEST_CASE("nice step is the 1-2-5 value nearest in log scale") {
  CHECK(NiceStep(10.0, 6) == Approx(2.0));   // raw 2
  CHECK(NiceStep(27.0, 6) == Approx(5.0));   // raw 5.4
  CHECK(NiceStep(0.7, 8) == Approx(0.1));    // raw 0.1
  CHECK(NiceStep(40.0, 6) == Approx(10.0));  // raw 8
}
