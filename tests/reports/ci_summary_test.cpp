// The verdicts in the forms CI systems read: summary.md read back as Markdown
// tables (every row, its numbers and verdict, text from files escaped so that it stays in its
// cell), and verdicts.xml validated against the JUnit schema GitLab and Jenkins read
// (tests/reports/junit.xsd, with xmllint from libxml2-utils) and checked case by case.
#include <cstdlib>
#include <map>
#include <regex>
#include <string>
#include <sys/wait.h>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "report_fixture.h"
#include "reports/report.h"

namespace fs = std::filesystem;
using fasp::reports::BuildReport;
using fasp::reports::ReportOptions;
using nlohmann::json;
using namespace fasp::reports::testing;

namespace {

/// The cells of a Markdown table line: split at '|' not preceded by a backslash, then every
/// backslash escape undone (as a GFM renderer shows the text).
std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool escaped = false;
  for (std::size_t i = 1; i < line.size(); ++i) {  // line[0] is the leading '|'
    const char c = line[i];
    if (escaped) {
      cur += c;
      escaped = false;
    } else if (c == '\\') {
      escaped = true;
    } else if (c == '|') {
      const auto a = cur.find_first_not_of(' '), b = cur.find_last_not_of(' ');
      cells.push_back(a == std::string::npos ? "" : cur.substr(a, b - a + 1));
      cur.clear();
    } else {
      cur += c;
    }
  }
  return cells;
}

/// The table under the heading `heading`: header cells, then rows (a GFM pipe table: header,
/// a delimiter line of dashes and colons, rows; every line the header's cell count).
struct MdTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

MdTable TableUnder(const std::string& md, const std::string& heading) {
  MdTable t;
  const auto at = md.find("\n" + heading + "\n");
  REQUIRE(at != std::string::npos);
  std::istringstream in(md.substr(at + heading.size() + 2));
  std::string line;
  while (std::getline(in, line) && line.rfind("|", 0) != 0) {
    REQUIRE(line.rfind("#", 0) != 0);  // no table before the next heading
  }
  t.header = Cells(line);
  REQUIRE(std::getline(in, line));
  const std::vector<std::string> delim = Cells(line);
  REQUIRE(delim.size() == t.header.size());
  for (const std::string& d : delim) CHECK(std::regex_match(d, std::regex(":?-{3,}:?")));
  while (std::getline(in, line) && line.rfind("|", 0) == 0) {
    t.rows.push_back(Cells(line));
    CHECK(t.rows.back().size() == t.header.size());
  }
  return t;
}

// A calibration suite of three roads at one risk: one above its tolerance.
void WriteCalibration(const fs::path& dir) {
  json rows = json::array();
  const struct {
    const char* road;
    int hits;
    bool holds;
  } roads[] = {{"aeb_01", 1, true}, {"aeb_02", 2, true}, {"acc_01", 9, false}};
  for (const auto& r : roads) {
    const bool acc = std::string(r.road).rfind("acc", 0) == 0;
    rows.push_back({{"road", r.road},
                    {"name", r.road},
                    {"label", "risk 10 %"},
                    {"mode", acc ? "acc" : "aeb"},
                    {"spatially_uniform", false},
                    {"braking_model", "abs_tight"},
                    {"risk", 0.1},
                    {"runs", 20},
                    {"hits", r.hits},
                    {"hit_rate", r.hits / 20.0},
                    {"hit_rate_ci95", {0.01, 0.6}},
                    {"upper_tolerance", 0.3012},
                    {"holds", r.holds},
                    {"too_conservative", false},
                    {"friction_events", r.hits},
                    {"hits_friction", r.hits},
                    {"hits_controller", 0},
                    {"pre_braking", 50.0},
                    {"solver_failures", 0},
                    {"fallback_steps", 0}});
  }
  WriteFile(dir / "calibration" / "calibration.json",
            json({{"rows", rows}, {"rows_total", 3}, {"rows_holding", 2}}).dump(2) + "\n");
}

// Gives a row of the fixture another label (in table.json and its summary).
void Relabel(const fs::path& dir, const std::string& table, const std::string& from, const std::string& to) {
  const fs::path tf = dir / table / "table.json";
  json t = json::parse(ReadFile(tf));
  for (auto& r : t["rows"]) {
    if (r["label"] == from) {
      r["label"] = to;
      r["summary"]["label"] = to;
    }
  }
  WriteFile(tf, t.dump(2) + "\n");
}

// Sets a row's hits (summary.json and table.json agree; the interval as the engine writes it).
void SetHits(const fs::path& dir, const std::string& table, const std::string& row_dir, int hits) {
  const fs::path sf = dir / table / row_dir / "summary.json";
  json s = json::parse(ReadFile(sf));
  const int n = s["runs"].get<int>();
  const double z = 1.959963984540054, p = static_cast<double>(hits) / n;
  const double c = (p + z * z / (2.0 * n)) / (1 + z * z / n);
  const double h = z / (1 + z * z / n) * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n));
  s["hits"] = hits;
  s["hit_rate"] = p;
  s["hit_rate_ci95"] = {c - h, c + h};
  WriteFile(sf, s.dump(2) + "\n");
  const fs::path tf = dir / table / "table.json";
  json t = json::parse(ReadFile(tf));
  for (auto& r : t["rows"]) {
    if (r["dir"] == row_dir) r["summary"] = s;
  }
  WriteFile(tf, t.dump(2) + "\n");
}

int Run(const std::string& command) {
  const int rc = std::system(command.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST_CASE(
    "summary.md reads back as Markdown tables with every verdict row, calibration pool and baseline change") {
  TempDir tmp("ci_md");
  const fs::path in = tmp.path() / "in", base = tmp.path() / "base";
  FixtureOptions fo;
  fo.runs = 100;
  WriteFixture(in, fo);
  WriteCalibration(in);
  // Text from a file that Markdown would read: a pipe, emphasis, a link, HTML.
  const std::string odd = "risk | 50 % *bold* [x](y) <b>";
  Relabel(in, "table1", "risk 50 %", odd);
  SetHits(in, "table1", "risk-10", 30);  // 30 of 100 at α = 10 %: exceeded
  WriteFixture(base, fo);
  Relabel(base, "table1", "risk 50 %", odd);

  ReportOptions ro;
  ro.baseline_dir = base;
  ro.markdown_file = tmp.path() / "summary.md";
  BuildReport(in, tmp.path() / "out", ro);
  const std::string md = ReadFile(tmp.path() / "summary.md");

  // Every row of every table, in order, with its own numbers.
  const MdTable v = TableUnder(md, "### Verdict: prescribed risk vs. hit rate");
  REQUIRE(v.header.size() == 10);
  CHECK(v.header[4] == "hits / runs");
  std::vector<std::string> labels;
  std::map<std::string, std::vector<std::string>> by_label;
  for (const auto& r : v.rows) {
    labels.push_back(r[1]);
    by_label[r[1]] = r;
  }
  std::size_t fixture_rows = 0;
  for (const char* t : {"table1", "table2", "table4"}) {
    const json table = json::parse(ReadFile(in / t / "table.json"));
    for (const auto& r : table["rows"]) {
      ++fixture_rows;
      const std::string label = r["label"];
      REQUIRE(by_label.count(label));
      const auto& row = by_label[label];
      CHECK(row[4] == std::to_string(r["summary"]["hits"].get<int>()) + " / " +
                          std::to_string(r["summary"]["runs"].get<int>()));
    }
  }
  CHECK(v.rows.size() == fixture_rows);
  // The odd label survives as one cell, as written.
  REQUIRE(by_label.count(odd));
  CHECK(by_label[odd][0] == "Table I");
  CHECK(by_label["risk 10 %"][7].find("exceeded") != std::string::npos);
  CHECK(by_label["risk 10 %"][5] == "30.0 %");
  CHECK(by_label["risk 1 %"][7].find("exceeded") == std::string::npos);
  // No raw HTML from a file reaches the Markdown.
  CHECK(md.find("<b>") == std::string::npos);

  // The calibration pool: aeb (2 roads, 3 of 40) and acc (1 road, 9 of 20).
  const MdTable pool = TableUnder(md, "### Calibration pool");
  REQUIRE(pool.rows.size() == 2);
  CHECK(pool.rows[0][0] == "acc");
  CHECK(pool.rows[0][2] == "1");
  CHECK(pool.rows[0][4] == "9");
  CHECK(pool.rows[1][0] == "aeb");
  CHECK(pool.rows[1][3] == "40");
  CHECK(pool.rows[1][4] == "3");
  CHECK(md.find("Calibration: 2 of 3 road rows hold.") != std::string::npos);

  // The baseline: only risk 10 % changed (10 → 30 hits of 100 beyond MC error).
  const MdTable changed = TableUnder(md, "### Changed against the baseline");
  REQUIRE(changed.rows.size() == 1);
  CHECK(changed.rows[0][1] == "risk 10 %");
  CHECK(changed.rows[0][3] == "30.0 %");
  CHECK(changed.rows[0][4] == "1.0 %");  // the fixture's 1 of 100
  CHECK(md.find("1 row changed beyond MC error") != std::string::npos);

  // Deterministic: the same inputs give the same bytes.
  BuildReport(in, tmp.path() / "out", ro);
  CHECK(ReadFile(tmp.path() / "summary.md") == md);
}

TEST_CASE("verdicts.xml is valid JUnit with one failed case per exceeded row, calibration row and pool") {
  TempDir tmp("ci_junit");
  const fs::path in = tmp.path() / "in";
  WriteFixture(in);
  WriteCalibration(in);
  Relabel(in, "table1", "risk 50 %", "risk <50> & \"more\"");
  ReportOptions ro;
  ro.junit_file = tmp.path() / "verdicts.xml";
  BuildReport(in, tmp.path() / "out", ro);
  const fs::path xml = tmp.path() / "verdicts.xml";
  const std::string text = ReadFile(xml);

  // The schema: xmllint (libxml2-utils, a test dependency in scripts/install-deps.sh).
  REQUIRE(Run("command -v xmllint >/dev/null") == 0);
  const std::string xsd = std::string(FASP_SOURCE_DIR) + "/tests/reports/junit.xsd";
  CHECK(Run("xmllint --noout --schema '" + xsd + "' '" + xml.string() + "' 2>/dev/null") == 0);
  // The schema does reject what is not JUnit (else the check above proves nothing).
  WriteFile(tmp.path() / "bad.xml",
            "<testsuites><testsuite name=\"x\"><testcase/></testsuite></testsuites>\n");
  CHECK(Run("xmllint --noout --schema '" + xsd + "' '" + (tmp.path() / "bad.xml").string() +
            "' 2>/dev/null") != 0);

  // Case by case: the fixture's rows (3 + 2 + 2 + ...), the three roads and two pools.
  std::size_t verdict_rows = 0, exceeded = 0;
  for (const char* t : {"table1", "table2", "table4"}) {
    const json table = json::parse(ReadFile(in / t / "table.json"));
    for (const auto& r : table["rows"]) {
      ++verdict_rows;
      const double lo_needed = r["summary"]["risk"].get<double>();
      const int hits = r["summary"]["hits"].get<int>(), n = r["summary"]["runs"].get<int>();
      // Wilson lower bound > α: exceeded (the report's rule), recomputed here.
      const double z = 1.959963984540054, p = static_cast<double>(hits) / n;
      const double lo =
          (p + z * z / (2.0 * n) - z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n))) / (1 + z * z / n);
      exceeded += lo > lo_needed;
    }
  }
  auto count = [&](const std::string& s) {
    std::size_t k = 0;
    for (auto at = text.find(s); at != std::string::npos; at = text.find(s, at + 1)) ++k;
    return k;
  };
  CHECK(count("<testcase ") == verdict_rows + 3 + 2);
  // acc_01 fails as a road; its pool (9 of 20 at 10 %) is above its tolerance too.
  CHECK(count("<failure ") == exceeded + 1 + 1);
  CHECK(count("type=\"exceeded\"") == exceeded + 2);
  CHECK(text.find("<testsuites name=") != std::string::npos);
  CHECK(text.find("tests=\"" + std::to_string(verdict_rows + 5) + "\"") != std::string::npos);
  CHECK(text.find("classname=\"fasp.calibration.acc_01\" name=\"risk 10 %\"") != std::string::npos);
  // Text from files is escaped, not markup: an XML reader gets the label back as written.
  CHECK(text.find("<50>") == std::string::npos);
  CHECK(Run("test \"$(xmllint --xpath 'string(//testcase[@classname=\"fasp.table1\"][3]/@name)' '" +
            xml.string() + "')\" = 'risk <50> & \"more\"'") == 0);
}
