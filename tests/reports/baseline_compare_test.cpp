// A report that compares and the reduced-run notice: the z statistics
// against hand-computed values, an unchanged run shows no change at all, a shifted hit
// rate or mean beyond MC error is flagged (and one within it is not), rows on one side
// only are listed, and the first screen of a reduced run says so with its intervals.
#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "report_fixture.h"
#include "reports/baseline_compare_internal.h"
#include "reports/report.h"

namespace fs = std::filesystem;
using namespace fasp::reports;
using namespace fasp::reports::internal;
using namespace fasp::reports::testing;
using nlohmann::json;

namespace {

constexpr const char* kHeader =
    "run_index,seed,true_mu_min,true_mu_mean,hit,pre_braking_speed_kph,impact_speed_kph,pre_braking_gap_m,"
    "friction_bound,rms_jerk_mps3,p95_abs_jerk_mps3,solver_failures,fallback_steps\n";

/// Rewrites a row of the fixture with `runs` runs, `hits` hits and per-run pre-braking
/// speeds `speed(k)` (and impact speeds 10 + k % 5 for hits), keeping summary.json and
/// table.json consistent (hits, rate, means).
void SetRow(const fs::path& dir, const std::string& table, const std::string& row_dir, int runs, int hits,
            double (*speed)(int)) {
  std::string csv = kHeader;
  double sum_speed = 0.0, sum_impact = 0.0;
  for (int k = 0; k < runs; ++k) {
    const bool hit = k < hits;
    const double v = speed(k), imp = 10.0 + k % 5;
    sum_speed += v;
    if (hit) sum_impact += imp;
    char line[256];
    std::snprintf(line, sizeof line, "%d,%d,0.6,0.62,%d,%.6f,%s,,0.67,0.95,2.7,0,0\n", k, 1000 + k,
                  hit ? 1 : 0, v, hit ? std::to_string(imp).c_str() : "");
    csv += line;
  }
  WriteFile(dir / table / row_dir / "runs.csv", csv);
  const fs::path sf = dir / table / row_dir / "summary.json";
  json s = json::parse(ReadFile(sf));
  s["runs"] = runs;
  s["hits"] = hits;
  s["hit_rate"] = static_cast<double>(hits) / runs;
  // Wilson interval, as the engine writes it (consistency is checked by the report).
  const double z = 1.959963984540054, p = static_cast<double>(hits) / runs;
  const double c = (p + z * z / (2.0 * runs)) / (1 + z * z / runs);
  const double h = z / (1 + z * z / runs) * std::sqrt(p * (1 - p) / runs + z * z / (4.0 * runs * runs));
  s["hit_rate_ci95"] = {c - h, c + h};
  s["pre_braking_speed_kph_mean"] = sum_speed / runs;
  s["impact_speed_kph_mean"] = hits > 0 ? json(sum_impact / hits) : json(nullptr);
  s["rms_jerk_mps3_mean"] = 0.95;
  WriteFile(sf, s.dump(2) + "\n");
  const fs::path tf = dir / table / "table.json";
  json t = json::parse(ReadFile(tf));
  for (auto& r : t["rows"]) {
    if (r["dir"] == row_dir) r["summary"] = s;
  }
  WriteFile(tf, t.dump(2) + "\n");
}

double Speed60(int k) {
  return 60.0 + 0.5 * ((k * 7) % 11 - 5);
}  // mean 60, sd ≈ 1.6
double Speed60b(int k) {
  return 60.0 + 0.5 * ((k * 3) % 11 - 5);
}  // same values, other order
double Speed62(int k) {
  return 62.0 + 0.5 * ((k * 7) % 11 - 5);
}

/// Fixture with 100 runs per row and full runs.csv files for table1.
void WriteFullFixture(const fs::path& dir) {
  FixtureOptions fo;
  fo.runs = 100;
  WriteFixture(dir, fo);
  SetRow(dir, "table1", "risk-1", 100, 1, Speed60);
  SetRow(dir, "table1", "risk-10", 100, 10, Speed60);
  SetRow(dir, "table1", "risk-50", 100, 50, Speed60);
}

std::string BuildAndRead(const fs::path& in, const fs::path& baseline, const fs::path& out) {
  ReportOptions ro;
  ro.baseline_dir = baseline;
  BuildReport(in, out, ro);
  return ReadFile(out / "index.html");
}

const CellCompare& Cell(const Comparison& c, const std::string& label, const std::string& field) {
  for (const auto& r : c.rows) {
    if (r.label != label) continue;
    for (const auto& cell : r.cells) {
      if (cell.field == field) return cell;
    }
  }
  throw std::runtime_error("no cell " + label + " / " + field);
}

}  // namespace

TEST_CASE("two-proportion z and difference-of-means z equal hand-computed values") {
  // p1 = 0.3, p2 = 0.5, pooled 0.4: se = sqrt(0.4·0.6·(1/100 + 1/100)) = 0.0692820.
  CHECK(TwoProportionZ(30, 100, 50, 100) == Approx(-0.2 / std::sqrt(0.24 * 0.02)).epsilon(1e-12));
  CHECK(TwoProportionZ(50, 100, 30, 100) == Approx(2.886751345948129).epsilon(1e-12));
  CHECK(TwoProportionZ(0, 50, 0, 1000) == 0.0);  // equal rates: no change
  CHECK(TwoProportionZ(7, 70, 10, 100) == 0.0);  // equal rates at other n
  CHECK_THROWS_AS(TwoProportionZ(5, 4, 0, 1), std::invalid_argument);
  // Means: (10 − 9)/sqrt(4/100 + 9/400) = 1/0.25 = 4.
  const SampleStats a{100, 10.0, 2.0}, b{400, 9.0, 3.0};
  CHECK(*MeanDifferenceZ(a, b) == Approx(4.0).epsilon(1e-12));
  CHECK(*MeanDifferenceZ(b, a) == Approx(-4.0).epsilon(1e-12));
  CHECK(*MeanDifferenceZ(a, a) == 0.0);
  CHECK(std::isinf(*MeanDifferenceZ(SampleStats{20, 1.0, 0.0}, SampleStats{20, 2.0, 0.0})));
  CHECK_FALSE(MeanDifferenceZ(SampleStats{0, 0.0, 0.0}, a).has_value());
  CHECK_FALSE(MeanDifferenceZ(SampleStats{1, 3.0, 0.0}, a).has_value());
  // Too few samples for the normal approximation: not tested, unless the means are equal.
  CHECK_FALSE(MeanDifferenceZ(SampleStats{9, 12.0, 2.0}, a).has_value());
  CHECK(*MeanDifferenceZ(SampleStats{3, 10.0, 2.0}, a) == 0.0);
  CHECK(MeanDifferenceZ(SampleStats{10, 12.0, 2.0}, a).has_value());
}

TEST_CASE("runs.csv samples: mean and sample standard deviation per metric, impacts over hits only") {
  TempDir tmp("samples");
  WriteFile(tmp.path() / "runs.csv", std::string(kHeader) +
                                         "0,1,0.6,0.6,1,50,10,,0.6,1,2,0,0\n"
                                         "1,2,0.6,0.6,0,52,,,0.6,2,2,0,0\n"
                                         "2,3,0.6,0.6,1,54,14,,0.6,3,2,0,0\n");
  const auto s = ReadRowSamples(tmp.path() / "runs.csv", "aeb");
  CHECK(s.at("pre_braking_speed_kph_mean").n == 3);
  CHECK(s.at("pre_braking_speed_kph_mean").mean == Approx(52.0));
  CHECK(s.at("pre_braking_speed_kph_mean").std == Approx(2.0));  // sqrt((4 + 0 + 4)/2)
  CHECK(s.at("impact_speed_kph_mean").n == 2);
  CHECK(s.at("impact_speed_kph_mean").mean == Approx(12.0));
  CHECK(s.at("rms_jerk_mps3_mean").std == Approx(1.0));
  const auto acc = ReadRowSamples(tmp.path() / "runs.csv", "acc");
  CHECK(acc.at("pre_braking_gap_m_mean").n == 0);  // empty cells: not applicable
  CHECK(acc.at("relative_impact_speed_kph_mean").mean == Approx(12.0));
  WriteFile(tmp.path() / "bad.csv", std::string(kHeader) + "0,1,0.6,0.6,1,fast,10,,0.6,1,2,0,0\n");
  CHECK_THROWS_WITH(ReadRowSamples(tmp.path() / "bad.csv", "aeb"),
                    Catch::Contains("bad.csv:2") && Catch::Contains("'fast' is not a number"));
  WriteFile(tmp.path() / "short.csv", std::string(kHeader) + "0,1,0.6\n");
  CHECK_THROWS_WITH(ReadRowSamples(tmp.path() / "short.csv", "aeb"), Catch::Contains("short.csv:2"));
}

TEST_CASE("an unchanged run compared with itself shows no change at all") {
  TempDir tmp("baseline_same");
  WriteFullFixture(tmp.path() / "new");
  WriteFullFixture(tmp.path() / "old");
  const Comparison c =
      CompareWithBaseline(ReadReportInputs(tmp.path() / "new"), ReadReportInputs(tmp.path() / "old"));
  CHECK(c.compared_rows == 7);
  CHECK(c.changed_rows == 0);
  CHECK(c.changed_cells == 0);
  CHECK(c.ours_only == 0);
  CHECK(c.baseline_only == 0);
  for (const auto& r : c.rows) {
    for (const auto& cell : r.cells) {
      INFO(r.label << " / " << cell.field);
      CHECK(cell.identical);
      CHECK_FALSE(cell.changed);
      if (cell.z) CHECK(*cell.z == 0.0);
    }
  }
  const std::string html = BuildAndRead(tmp.path() / "new", tmp.path() / "old", tmp.path() / "report");
  CHECK(html.find(
            "0 rows changed beyond MC error (|z| &gt; 3.0 in 0 cells) of 7 compared with the baseline.") !=
        std::string::npos);
  CHECK(html.find("baseline-summary same") != std::string::npos);
  CHECK(html.find("<section id=\"baseline\">") != std::string::npos);
  CHECK(html.find("<span class=\"badge exceeded\">changed</span></td>") == std::string::npos);
}

TEST_CASE("a hit rate or a mean moved beyond MC error is flagged, a move within it is not") {
  TempDir tmp("baseline_changed");
  WriteFullFixture(tmp.path() / "new");
  WriteFullFixture(tmp.path() / "old");
  // risk 10 %: 10 → 30 hits of 100: z = −0.2/sqrt(0.2·0.8·0.02) ≈ −3.54 → changed.
  SetRow(tmp.path() / "old", "table1", "risk-10", 100, 30, Speed60);
  // risk 50 %: 50 → 45 hits (z ≈ 0.71, within MC error) and pre-braking speed 60 → 62 km/h
  // with sd ≈ 1.6 over 100 runs (z ≈ −8.9) → changed by its mean.
  SetRow(tmp.path() / "old", "table1", "risk-50", 100, 45, Speed62);
  // risk 1 %: the same speeds in another order: same mean and sd, z = 0 (not identical bytes).
  SetRow(tmp.path() / "old", "table1", "risk-1", 100, 1, Speed60b);
  const Comparison c =
      CompareWithBaseline(ReadReportInputs(tmp.path() / "new"), ReadReportInputs(tmp.path() / "old"));
  CHECK(c.changed_rows == 2);
  const CellCompare& h10 = Cell(c, "risk 10 %", "hit_rate");
  CHECK(h10.changed);
  CHECK(*h10.z == Approx(-0.2 / std::sqrt(0.2 * 0.8 * 0.02)).epsilon(1e-9));
  const CellCompare& h50 = Cell(c, "risk 50 %", "hit_rate");
  CHECK_FALSE(h50.changed);
  CHECK(std::fabs(*h50.z) < 1.0);
  const CellCompare& v50 = Cell(c, "risk 50 %", "pre_braking_speed_kph_mean");
  CHECK(v50.changed);
  CHECK(*v50.z < -5.0);
  CHECK(v50.test == "difference of means");
  const CellCompare& v1 = Cell(c, "risk 1 %", "pre_braking_speed_kph_mean");
  CHECK_FALSE(v1.changed);
  CHECK(std::fabs(*v1.z) < 1e-6);
  const std::string html = BuildAndRead(tmp.path() / "new", tmp.path() / "old", tmp.path() / "report");
  CHECK(html.find("2 rows changed beyond MC error") != std::string::npos);
  CHECK(html.find("baseline-summary changed") != std::string::npos);
  // The banner comes before the first section (first screen).
  CHECK(html.find("id=\"baseline-summary\"") < html.find("<section id=\"run\">"));
}

TEST_CASE("rows present on one side only are listed and counted, and a stricter z flags more") {
  TempDir tmp("baseline_rows");
  WriteFullFixture(tmp.path() / "new");
  WriteFullFixture(tmp.path() / "old");
  fs::remove_all(tmp.path() / "old" / "table4");  // the baseline had no Table IV
  json prov = json::parse(ReadFile(tmp.path() / "old" / "provenance.json"));
  json stages = json::array();
  for (const auto& st : prov["stages"]) {
    if (st["name"] != "table4") stages.push_back(st);
  }
  prov["stages"] = stages;
  WriteFile(tmp.path() / "old" / "provenance.json", prov.dump(2) + "\n");
  SetRow(tmp.path() / "old", "table1", "risk-10", 100, 17, Speed60);  // z ≈ −1.45
  ReportInputs ours = ReadReportInputs(tmp.path() / "new");
  ReportInputs base = ReadReportInputs(tmp.path() / "old");
  const Comparison c = CompareWithBaseline(ours, base);
  CHECK(c.ours_only == 2);
  CHECK(c.changed_rows == 0);
  CHECK(ComparisonSummaryLine(c).find("2 only in this run") != std::string::npos);
  const Comparison strict = CompareWithBaseline(ours, base, 1.0);
  CHECK(strict.changed_rows == 1);
  const Comparison reversed = CompareWithBaseline(base, ours);
  CHECK(reversed.baseline_only == 2);
  CHECK_THROWS_AS(CompareWithBaseline(ours, base, 0.0), std::invalid_argument);
  ReportOptions ro;
  ro.baseline_dir = tmp.path() / "missing";
  CHECK_THROWS_WITH(BuildReport(tmp.path() / "new", tmp.path() / "r", ro), Catch::Contains("missing"));
}

TEST_CASE("a reduced run says so on its first screen, with its intervals beside the paper's") {
  TempDir tmp("reduced");
  FixtureOptions fo;
  fo.runs = 50;
  WriteFixture(tmp.path() / "in", fo);
  BuildReport(tmp.path() / "in", tmp.path() / "in", ReportOptions{});
  const std::string html = ReadFile(tmp.path() / "in" / "index.html");
  const auto at = html.find("id=\"reduced-run\"");
  REQUIRE(at != std::string::npos);
  CHECK(at < html.find("<section id=\"run\">"));
  CHECK(html.find("Reduced run: 50 runs per row, the paper uses 1000.") != std::string::npos);
  CHECK(html.find("≈ 4.5× wider") != std::string::npos);  // sqrt(1000/50) = 4.47
  // Wilson 95 % for 5/50 and 100/1000, and 0/50 (computed independently in the fixture's
  // header comment formula: closed-form roots).
  CHECK(html.find("[4.3, 21.4] %") != std::string::npos);
  CHECK(html.find("[8.3, 12.0] %") != std::string::npos);
  CHECK(html.find("[0.0, 7.1] %") != std::string::npos);

  // A full run has no notice.
  TempDir full("full");
  fo.runs = 1000;
  fo.frames = false;
  fo.figures = false;
  WriteFixture(full.path(), fo);
  BuildReport(full.path(), full.path(), ReportOptions{});
  CHECK(ReadFile(full.path() / "index.html").find("id=\"reduced-run\"") == std::string::npos);
}
