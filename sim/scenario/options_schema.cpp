// Text forms of the field-list values (see options_schema.h).
#include "sim/scenario/options_schema.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace fasp::sim::schema {
namespace {

// "1e+06" -> "1e6", "2.5e-05" -> "2.5e-5".
std::string TidyExponent(std::string s) {
  const size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mant = s.substr(0, e), exp = s.substr(e + 1);
  std::string sign;
  if (!exp.empty() && (exp[0] == '+' || exp[0] == '-')) {
    if (exp[0] == '-') sign = "-";
    exp.erase(0, 1);
  }
  while (exp.size() > 1 && exp[0] == '0') exp.erase(0, 1);
  return mant + "e" + sign + exp;
}

// The fewest significant digits whose decimal text reads back as accepted by `ok`; written
// without an exponent unless that is more than two characters longer ("100", "60000", "1e6",
// "1e-12", "0.000246").
template <class Ok>
std::string Shortest(double v, Ok ok) {
  char buf[64], plain[400];
  int p = 1;
  for (; p < 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (ok(std::strtod(buf, nullptr))) break;
  }
  std::snprintf(buf, sizeof buf, "%.*g", p, v);
  std::string g = TidyExponent(buf);
  if (g.find('e') == std::string::npos) return g;
  // The same digits without an exponent: %.*f with as many decimals as the digits need.
  const int exp10 = static_cast<int>(std::floor(std::log10(std::fabs(v))));
  const int decimals = std::max(0, p - 1 - exp10);
  if (decimals > 300 || exp10 > 300) return g;
  std::snprintf(plain, sizeof plain, "%.*f", decimals, v);
  if (!ok(std::strtod(plain, nullptr))) return g;
  return std::strlen(plain) <= g.size() + 2 ? std::string(plain) : g;
}

}  // namespace

std::string FormatNumber(double v) {
  if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
  if (std::isnan(v)) return "nan";
  return Shortest(v, [v](double x) { return x == v; });
}

std::string FormatScaled(double stored, double scale) {
  if (scale == 1.0 || !std::isfinite(stored)) return FormatNumber(stored);
  const double file = stored / scale;
  std::string s = Shortest(file, [&](double x) { return x * scale == stored; });
  return std::strtod(s.c_str(), nullptr) * scale == stored ? s : FormatNumber(file);
}

std::string Range::Text() const {
  return std::string(lo_open ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) +
         (hi_open ? ")" : "]");
}

std::string IntegerRangeText(const Range& r) {
  return "[" + std::to_string(static_cast<long long>(r.lo)) + ", " +
         std::to_string(static_cast<long long>(r.hi)) + "]";
}

std::string ValueText(const Value& v) {
  if (const double* d = std::get_if<double>(&v)) return FormatNumber(*d);
  if (const long long* i = std::get_if<long long>(&v)) return std::to_string(*i);
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  return "\"" + std::get<std::string>(v) + "\"";
}

}  // namespace fasp::sim::schema
