// Nice ticks (see ticks.h).
#include "render/ticks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace fasp::render {

double NiceStep(double span, int target) {
  const double raw = span / static_cast<double>(std::max(1, target - 1));
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;  // in [1, 10)
  // The 1-2-5 value nearest to r in log scale (so the tick count stays near target).
  double nice = 1.0;
  for (double c : {2.0, 5.0, 10.0}) {
    if (std::fabs(std::log(c / r)) < std::fabs(std::log(nice / r))) nice = c;
  }
  return nice * mag;
}

std::string FormatTickValue(double v, int decimals) {
  decimals = std::clamp(decimals, 0, 15);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::fabs(v));
  std::string digits(buf);
  const bool zero = std::all_of(digits.begin(), digits.end(), [](char c) { return c == '0' || c == '.'; });
  if (v < 0.0 && !zero) return "\xE2\x88\x92" + digits;  // U+2212 minus sign
  return digits;
}

std::string MultiplierLabel(int exponent) {
  static const char* kSup[] = {"\xE2\x81\xB0", "\xC2\xB9",     "\xC2\xB2",     "\xC2\xB3",
                               "\xE2\x81\xB4", "\xE2\x81\xB5", "\xE2\x81\xB6", "\xE2\x81\xB7",
                               "\xE2\x81\xB8", "\xE2\x81\xB9"};
  std::string s =
      "\xC3\x97"
      "10";                               // ×10
  if (exponent < 0) s += "\xE2\x81\xBB";  // superscript minus
  const std::string digits = std::to_string(std::abs(exponent));
  for (char c : digits) s += kSup[c - '0'];
  return s;
}

TickSet NiceTicks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    throw std::invalid_argument("NiceTicks: range [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                "] must be finite");
  }
  if (target < 2) {
    throw std::invalid_argument("NiceTicks: target = " + std::to_string(target) + "; must be >= 2");
  }
  if (lo > hi) std::swap(lo, hi);
  if (hi - lo <= 1e-12 * std::max(std::fabs(lo), std::fabs(hi)) || hi == lo) {
    const double c = 0.5 * (lo + hi);
    const double half = c == 0.0 ? 1.0 : 0.1 * std::fabs(c);
    lo = c - half;
    hi = c + half;
  }
  TickSet t;
  t.step = NiceStep(hi - lo, target);
  auto fill = [&] {
    t.values.clear();
    const double eps = 1e-9 * t.step;
    const double first = std::ceil((lo - eps) / t.step);
    const double last = std::floor((hi + eps) / t.step);
    for (double k = first; k <= last; k += 1.0) {
      double v = k * t.step;
      if (std::fabs(v) < 0.5 * eps) v = 0.0;
      t.values.push_back(v);
    }
  };
  fill();
  // At least two ticks: step down the 1-2-5 ladder (5 → 2 → 1 → 0.5 …).
  while (t.values.size() < 2) {
    const double mag = std::pow(10.0, std::floor(std::log10(t.step) + 1e-9));
    const double r = t.step / mag;
    t.step = r > 4.0 ? 2.0 * mag : r > 1.5 ? mag : 0.5 * mag;
    fill();
  }
  // Common multiplier when labels would need many digits: tiny steps or huge values.
  const double max_abs = std::max(std::fabs(t.values.front()), std::fabs(t.values.back()));
  const int step_exp = static_cast<int>(std::floor(std::log10(t.step) + 1e-9));
  const int max_exp = max_abs > 0.0 ? static_cast<int>(std::floor(std::log10(max_abs) + 1e-9)) : step_exp;
  if (max_exp >= 5 || step_exp <= -4) {
    // Engineering notation (a multiple of 3) from the largest magnitude, so labels are
    // like 0.2, 0.4, … ×10⁻⁹ or 250, 500, … ×10³.
    t.exponent = static_cast<int>(std::floor(max_exp / 3.0)) * 3;
  }
  const double scale = std::pow(10.0, -t.exponent);
  const int decimals = std::max(0, -(step_exp - t.exponent));
  for (double v : t.values) t.labels.push_back(FormatTickValue(v * scale, decimals));
  return t;
}

}  // namespace fasp::render
