// Text forms of run records: runs.csv, the checkpoint line and the record line (see
// run_record.h).
#include "results/run_record.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "results/error.h"

namespace fasp::results {
namespace {

constexpr double kKphPerMps = 3.6;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Fmt(double v, const char* fmt = "%.6f") {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      f.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  f.push_back(cur);
  return f;
}

// Strict number parsing: "" is NaN (not applicable / failed), anything else must be a
// whole number text.
bool ParseDouble(const std::string& s, double* out) {
  if (s.empty()) {
    *out = kNaN;
    return true;
  }
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0';
}

bool ParseInt(const std::string& s, long long lo, long long hi, long long* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (*end != '\0' || errno != 0 || v < lo || v > hi) return false;
  *out = v;
  return true;
}

bool ParseU64(const std::string& s, std::uint64_t* out) {
  if (s.empty() || s[0] < '0' || s[0] > '9') return false;
  char* end = nullptr;
  errno = 0;
  *out = std::strtoull(s.c_str(), &end, 10);
  return *end == '\0' && errno == 0;
}

bool ParseFlag(const std::string& s, bool* out) {
  if (s != "0" && s != "1") return false;
  *out = s == "1";
  return true;
}

bool ParseCount(const std::string& s, int* out) {
  long long v = 0;
  if (!ParseInt(s, 0, std::numeric_limits<int>::max(), &v)) return false;
  *out = static_cast<int>(v);
  return true;
}

// Checkpoint extension: the fallback reasons ride as one trailing field "p/i/l/n/o".
std::string ReasonsField(const FallbackReasons& w) {
  return std::to_string(w.proven_infeasible) + "/" + std::to_string(w.solver_infeasible) + "/" +
         std::to_string(w.iteration_limit) + "/" + std::to_string(w.non_finite) + "/" +
         std::to_string(w.other);
}

std::optional<FallbackReasons> ParseReasonsField(const std::string& f) {
  FallbackReasons w;
  int* out[5] = {&w.proven_infeasible, &w.solver_infeasible, &w.iteration_limit, &w.non_finite, &w.other};
  std::size_t pos = 0;
  for (int k = 0; k < 5; ++k) {
    const std::size_t end = k < 4 ? f.find('/', pos) : f.size();
    if (end == std::string::npos || end == pos || end - pos > 9) return std::nullopt;
    int v = 0;
    for (std::size_t c = pos; c < end; ++c) {
      if (f[c] < '0' || f[c] > '9') return std::nullopt;
      v = 10 * v + (f[c] - '0');
    }
    *out[k] = v;
    pos = end + 1;
  }
  return w;
}

std::string PercentEncode(const std::string& s) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : s) {
    if (c == '%' || c == ',' || c < 0x20 || c == 0x7f) {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::optional<std::string> PercentDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out += s[i];
      continue;
    }
    if (i + 2 >= s.size()) return std::nullopt;
    auto nib = [](char c) -> int {
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'A' && c <= 'F') return c - 'A' + 10;
      return -1;
    };
    const int a = nib(s[i + 1]), b = nib(s[i + 2]);
    if (a < 0 || b < 0) return std::nullopt;
    out += static_cast<char>(a * 16 + b);
    i += 2;
  }
  return out;
}

bool SameDouble(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace

RunMetrics FailedRunMetrics() {
  RunMetrics m;
  m.pre_braking_speed_mps = m.impact_speed_mps = m.pre_braking_gap_m = m.friction_bound = kNaN;
  m.true_mu_min = m.true_mu_mean = m.rms_jerk_mps3 = m.p95_abs_jerk_mps3 = m.solve_time_s_total = kNaN;
  m.margin_J_per_kg = m.cruise_time_gap_s = kNaN;
  return m;
}

const char* ToString(RunStatus status) {
  return status == RunStatus::kOk ? "ok" : "failed";
}

std::optional<RunStatus> ParseRunStatus(std::string_view text) {
  if (text == "ok") return RunStatus::kOk;
  if (text == "failed") return RunStatus::kFailed;
  return std::nullopt;
}

bool SameRecord(const RunRecord& a, const RunRecord& b) {
  const RunMetrics& x = a.metrics;
  const RunMetrics& y = b.metrics;
  return a.run_index == b.run_index && a.seed == b.seed && a.status == b.status && a.error == b.error &&
         x.hit == y.hit && SameDouble(x.pre_braking_speed_mps, y.pre_braking_speed_mps) &&
         SameDouble(x.impact_speed_mps, y.impact_speed_mps) &&
         SameDouble(x.pre_braking_gap_m, y.pre_braking_gap_m) &&
         SameDouble(x.friction_bound, y.friction_bound) && SameDouble(x.true_mu_min, y.true_mu_min) &&
         SameDouble(x.true_mu_mean, y.true_mu_mean) && SameDouble(x.rms_jerk_mps3, y.rms_jerk_mps3) &&
         SameDouble(x.p95_abs_jerk_mps3, y.p95_abs_jerk_mps3) && x.solver_failures == y.solver_failures &&
         x.fallback_steps == y.fallback_steps && x.fallback_reasons == y.fallback_reasons &&
         SameDouble(x.solve_time_s_total, y.solve_time_s_total) &&
         SameDouble(x.braking_work_true_J_per_kg, y.braking_work_true_J_per_kg) &&
         SameDouble(x.braking_work_quantile_J_per_kg, y.braking_work_quantile_J_per_kg) &&
         x.friction_event == y.friction_event && SameDouble(x.margin_J_per_kg, y.margin_J_per_kg) &&
         SameDouble(x.cruise_time_gap_s, y.cruise_time_gap_s);
}

const char* ToString(ControlMode mode) {
  switch (mode) {
    case ControlMode::kTail:
      return "tail";
    case ControlMode::kInHorizonStop:
      return "in_horizon_stop";
    case ControlMode::kFullBraking:
      return "full_braking";
    case ControlMode::kRss:
      return "rss";
  }
  return "tail";
}

const char* ToString(SolverStatus status) {
  switch (status) {
    case SolverStatus::kNone:
      return "none";
    case SolverStatus::kSolved:
      return "solved";
    case SolverStatus::kInfeasible:
      return "infeasible";
    case SolverStatus::kIterationLimit:
      return "iteration_limit";
    case SolverStatus::kNonFinite:
      return "non_finite";
    case SolverStatus::kFailure:
      return "failure";
  }
  return "none";
}

const char* RunsCsvHeader() {
  return "run_index,seed,true_mu_min,true_mu_mean,hit,pre_braking_speed_kph,impact_speed_kph,"
         "pre_braking_gap_m,friction_bound,rms_jerk_mps3,p95_abs_jerk_mps3,solver_failures,fallback_steps"
         ",status,braking_work_true_J_per_kg,braking_work_quantile_J_per_kg,friction_event,hit_cause";
}

std::string RunsCsvLine(const RunRecord& r) {
  const RunMetrics& m = r.metrics;
  std::string o = std::to_string(r.run_index) + ',' + std::to_string(r.seed) + ',' + Fmt(m.true_mu_min) +
                  ',' + Fmt(m.true_mu_mean) + ',' + (m.hit ? "1" : "0") + ',' +
                  Fmt(m.pre_braking_speed_mps * kKphPerMps) + ',' + Fmt(m.impact_speed_mps * kKphPerMps) +
                  ',' + Fmt(m.pre_braking_gap_m) + ',' + Fmt(m.friction_bound) + ',' + Fmt(m.rms_jerk_mps3) +
                  ',' + Fmt(m.p95_abs_jerk_mps3) + ',' + std::to_string(m.solver_failures) + ',' +
                  std::to_string(m.fallback_steps);
  o += ',';
  o += ToString(r.status);
  o += ',' + Fmt(m.braking_work_true_J_per_kg, "%.4f") + ',' + Fmt(m.braking_work_quantile_J_per_kg, "%.4f") +
       ',' + (m.friction_event ? "1" : "0") + ',' + HitCause(m);
  return o;
}

std::string RunsCsv(const std::vector<RunRecord>& records) {
  std::string out = RunsCsvHeader();
  out += '\n';
  for (const RunRecord& r : records) {
    out += RunsCsvLine(r);
    out += '\n';
  }
  return out;
}

std::vector<RunRecord> ParseRunsCsv(const std::string& text, const std::filesystem::path& file) {
  std::vector<RunRecord> out;
  std::size_t pos = 0;
  int line_no = 0;
  auto fail = [&](const std::string& what) -> void {
    throw FileError(file.string() + ":" + std::to_string(line_no) + ": " + what);
  };
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line_no == 1) {
      if (line != RunsCsvHeader())
        fail("not the runs.csv header of this fasp version: '" + line.substr(0, 200) + "'");
      continue;
    }
    const std::vector<std::string> f = Split(line);
    if (f.size() != 18) fail(std::to_string(f.size()) + " fields, runs.csv has 18");
    RunRecord r;
    RunMetrics& m = r.metrics;
    long long index = 0;
    double pre_kph = 0, impact_kph = 0;
    auto status = ParseRunStatus(f[13]);
    if (!ParseInt(f[0], 0, std::numeric_limits<int>::max(), &index)) fail("run_index '" + f[0] + "'");
    if (!ParseU64(f[1], &r.seed)) fail("seed '" + f[1] + "'");
    if (!ParseDouble(f[2], &m.true_mu_min) || !ParseDouble(f[3], &m.true_mu_mean))
      fail("true_mu: not a number");
    if (!ParseFlag(f[4], &m.hit)) fail("hit '" + f[4] + "' is not 0 or 1");
    if (!ParseDouble(f[5], &pre_kph) || !ParseDouble(f[6], &impact_kph) ||
        !ParseDouble(f[7], &m.pre_braking_gap_m) || !ParseDouble(f[8], &m.friction_bound) ||
        !ParseDouble(f[9], &m.rms_jerk_mps3) || !ParseDouble(f[10], &m.p95_abs_jerk_mps3))
      fail("a metric (columns 6-11) is not a number");
    if (!ParseCount(f[11], &m.solver_failures) || !ParseCount(f[12], &m.fallback_steps))
      fail("solver_failures/fallback_steps: not a count");
    if (!status) fail("status '" + f[13] + "' is not ok or failed");
    if (!ParseDouble(f[14], &m.braking_work_true_J_per_kg) ||
        !ParseDouble(f[15], &m.braking_work_quantile_J_per_kg))
      fail("braking work: not a number");
    if (!ParseFlag(f[16], &m.friction_event)) fail("friction_event '" + f[16] + "' is not 0 or 1");
    r.run_index = static_cast<int>(index);
    r.status = *status;
    m.pre_braking_speed_mps = pre_kph / kKphPerMps;
    m.impact_speed_mps = impact_kph / kKphPerMps;
    if (r.status == RunStatus::kFailed) m.solve_time_s_total = kNaN;
    if (f[17] != HitCause(m)) fail("hit_cause '" + f[17] + "' does not match hit and friction_event");
    out.push_back(std::move(r));
  }
  if (line_no == 0) throw FileError(file.string() + ":1: empty file (no header)");
  return out;
}

std::vector<RunRecord> ReadRunsCsv(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw FileError(file.string() + ": " + (std::filesystem::exists(file) ? "cannot be read" : "missing"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return ParseRunsCsv(text, file);
}

std::string CheckpointLine(const RunRecord& r) {
  const RunMetrics& m = r.metrics;
  const char* f = "%.17g";
  return std::to_string(r.run_index) + ',' + std::to_string(r.seed) + ',' + (m.hit ? "1" : "0") + ',' +
         Fmt(m.pre_braking_speed_mps, f) + ',' + Fmt(m.impact_speed_mps, f) + ',' +
         Fmt(m.pre_braking_gap_m, f) + ',' + Fmt(m.friction_bound, f) + ',' + Fmt(m.true_mu_min, f) + ',' +
         Fmt(m.true_mu_mean, f) + ',' + Fmt(m.rms_jerk_mps3, f) + ',' + Fmt(m.p95_abs_jerk_mps3, f) + ',' +
         std::to_string(m.solver_failures) + ',' + std::to_string(m.fallback_steps) + ',' +
         Fmt(m.solve_time_s_total, f) + ',' + Fmt(m.braking_work_true_J_per_kg, f) + ',' +
         Fmt(m.braking_work_quantile_J_per_kg, f) + ',' + (m.friction_event ? "1" : "0") + ',' +
         ReasonsField(m.fallback_reasons) + ',' + Fmt(m.margin_J_per_kg, f) + ',' +
         Fmt(m.cruise_time_gap_s, f);
}

std::optional<RunRecord> ParseCheckpointLine(const std::string& line) {
  const std::vector<std::string> f = Split(line);
  if (f.size() != 20) return std::nullopt;
  RunRecord r;
  RunMetrics& m = r.metrics;
  long long index = 0;
  bool ok = ParseInt(f[0], 0, std::numeric_limits<int>::max(), &index) && ParseU64(f[1], &r.seed) &&
            ParseFlag(f[2], &m.hit) && ParseDouble(f[3], &m.pre_braking_speed_mps) &&
            ParseDouble(f[4], &m.impact_speed_mps) && ParseDouble(f[5], &m.pre_braking_gap_m) &&
            ParseDouble(f[6], &m.friction_bound) && ParseDouble(f[7], &m.true_mu_min) &&
            ParseDouble(f[8], &m.true_mu_mean) && ParseDouble(f[9], &m.rms_jerk_mps3) &&
            ParseDouble(f[10], &m.p95_abs_jerk_mps3) && ParseCount(f[11], &m.solver_failures) &&
            ParseCount(f[12], &m.fallback_steps) && ParseDouble(f[13], &m.solve_time_s_total) &&
            ParseDouble(f[14], &m.braking_work_true_J_per_kg) &&
            ParseDouble(f[15], &m.braking_work_quantile_J_per_kg) && ParseFlag(f[16], &m.friction_event) &&
            ParseDouble(f[18], &m.margin_J_per_kg) && ParseDouble(f[19], &m.cruise_time_gap_s);
  if (!ok) return std::nullopt;
  auto reasons = ParseReasonsField(f[17]);
  if (!reasons) return std::nullopt;
  m.fallback_reasons = *reasons;
  r.run_index = static_cast<int>(index);
  return r;
}

std::string RecordLine(const RunRecord& r) {
  return CheckpointLine(r) + ',' + ToString(r.status) + ',' + PercentEncode(r.error);
}

std::optional<RunRecord> ParseRecordLine(const std::string& line) {
  const std::size_t c2 = line.rfind(',');
  if (c2 == std::string::npos || c2 == 0) return std::nullopt;
  const std::size_t c1 = line.rfind(',', c2 - 1);
  if (c1 == std::string::npos) return std::nullopt;
  auto r = ParseCheckpointLine(line.substr(0, c1));
  auto status = ParseRunStatus(std::string_view(line).substr(c1 + 1, c2 - c1 - 1));
  auto error = PercentDecode(line.substr(c2 + 1));
  if (!r || !status || !error) return std::nullopt;
  r->status = *status;
  r->error = std::move(*error);
  return r;
}

std::string EncodeRecordMessage(long long solves, const std::vector<RunRecord>& records) {
  std::string out = "solves " + std::to_string(solves) + "\n";
  for (const RunRecord& r : records) {
    out += RecordLine(r);
    out += '\n';
  }
  return out;
}

bool DecodeRecordMessage(const std::string& text, long long* solves, std::vector<RunRecord>* records) {
  const std::size_t first = text.find('\n');
  if (first == std::string::npos || text.rfind("solves ", 0) != 0) return false;
  long long n = 0;
  if (!ParseInt(text.substr(7, first - 7), 0, std::numeric_limits<long long>::max(), &n)) return false;
  *solves = n;
  std::size_t pos = first + 1;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    auto r = ParseRecordLine(text.substr(pos, end - pos));
    if (!r) return false;
    records->push_back(std::move(*r));
    pos = end + 1;
  }
  return true;
}

}  // namespace fasp::results
