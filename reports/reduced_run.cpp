// The reduced-run notice (see reduced_run_internal.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "reports/html_escape.h"
#include "reports/reduced_run_internal.h"
#include "reports/wilson.h"

namespace fasp::reports::internal {
namespace {

std::string FixedRaw(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

/// "[4.3, 21.4] %" for `rate` observed over n runs (hits = rate × n, rounded).
std::string IntervalText(double rate, std::int64_t n) {
  const auto hits = static_cast<std::int64_t>(std::llround(rate * static_cast<double>(n)));
  const Interval ci = WilsonInterval(std::clamp<std::int64_t>(hits, 0, n), n);
  return "[" + FixedRaw(100.0 * ci.lo, 1) + ", " + FixedRaw(100.0 * ci.hi, 1) + "] %";
}

std::string HalfWidthPp(double rate, std::int64_t n) {
  const auto hits = static_cast<std::int64_t>(std::llround(rate * static_cast<double>(n)));
  const Interval ci = WilsonInterval(std::clamp<std::int64_t>(hits, 0, n), n);
  return "±" + FixedRaw(50.0 * (ci.hi - ci.lo), 1) + " pp";
}

}  // namespace

std::int64_t ReportRunsPerRow(const ReportInputs& in) {
  if (in.provenance && in.provenance->runs_per_row > 0) return in.provenance->runs_per_row;
  std::int64_t n = 0;
  for (const auto& t : in.tables) {
    for (const auto& r : t.rows) n = n == 0 ? r.summary.runs : std::min(n, r.summary.runs);
  }
  return n;
}

std::int64_t PaperRunsPerRow(const PaperTables& paper) {
  std::int64_t n = 0;
  for (const auto& [name, t] : paper.tables) n = std::max(n, t.runs);
  return n;
}

void RenderReducedRunNotice(std::ostringstream& o, const ReportInputs& in, const PaperTables& paper) {
  const std::int64_t n = ReportRunsPerRow(in), np = PaperRunsPerRow(paper);
  if (n < 1 || np < 1 || n >= np) return;
  const double widen = std::sqrt(static_cast<double>(np) / static_cast<double>(n));
  o << "<div class=\"reduced-run\" id=\"reduced-run\"><strong>Reduced run: " << n
    << " runs per row, the paper uses " << np << ".</strong> Monte Carlo error shrinks as 1/√n, so every "
    << "interval here is about √(" << np << "/" << n << ") ≈ " << FixedRaw(widen, 1)
    << "× wider than at the paper's run count: a 10 % hit rate has the Wilson 95 % interval "
    << HtmlEscape(IntervalText(0.10, n)) << " (" << HtmlEscape(HalfWidthPp(0.10, n)) << ") at " << n
    << " runs against " << HtmlEscape(IntervalText(0.10, np)) << " (" << HtmlEscape(HalfWidthPp(0.10, np))
    << ") at " << np << "; no hit at all is " << HtmlEscape(IntervalText(0.0, n)) << " at " << n
    << " runs. So a verdict of "
    << "<em>met</em> is weak evidence, a small risk (1 %) can hardly be told from 0, and differences from "
       "the "
    << "paper's columns inside these intervals are noise. This run checks that the pipeline works end to "
       "end; "
    << "the reproduction is <code>fasp paper</code> at " << np
    << " runs per row (<code>make run</code>).</div>\n";
}

}  // namespace fasp::reports::internal
