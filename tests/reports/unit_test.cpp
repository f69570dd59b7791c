// Unit tests of the report's building blocks: HTML escaping and URL encoding, the Wilson
// interval (checked against its defining quadratic and a brute-force search) and the
// verdict rule, and the paper-table file with its row-matching rule.
#include <cmath>

#include <catch2/catch.hpp>

#include "reports/html_escape.h"
#include "reports/paper_tables_internal.h"
#include "reports/wilson.h"

using namespace fasp::reports;
using nlohmann::json;

TEST_CASE("HtmlEscape replaces the five special characters and nothing else") {
  CHECK(HtmlEscape("a<b>&\"c'd") == "a&lt;b&gt;&amp;&quot;c&#39;d");
  CHECK(HtmlEscape("plain – ü §IX 10 %") == "plain – ü §IX 10 %");
  CHECK(HtmlEscape("&amp;") == "&amp;amp;");  // escaping is not idempotent: apply once
  CHECK(HtmlEscape("") == "");
}

TEST_CASE("UrlPath percent-encodes everything but unreserved characters and '/'") {
  CHECK(UrlPath("table1/risk-10/runs.csv") == "table1/risk-10/runs.csv");
  CHECK(UrlPath("a b/#?%\"<") == "a%20b/%23%3F%25%22%3C");
  CHECK(UrlPath("é") == "%C3%A9");
}

TEST_CASE("Wilson interval endpoints solve (p̂ − p)² = z² p(1 − p)/n") {
  for (const auto& [hits, runs] : std::vector<std::pair<int, int>>{
           {0, 20}, {1, 20}, {3, 20}, {62, 1000}, {940, 1000}, {20, 20}, {5, 7}}) {
    INFO(hits << "/" << runs);
    const Interval ci = WilsonInterval(hits, runs);
    const double ph = static_cast<double>(hits) / runs, z = kZ95;
    for (const double p : {ci.lo, ci.hi}) {
      CHECK(std::abs((ph - p) * (ph - p) - z * z * p * (1 - p) / runs) < 1e-12);
    }
    CHECK(ci.lo <= ph + 1e-15);
    CHECK(ci.hi >= ph - 1e-15);
    // Brute force: the interval is the set of p whose score statistic |p̂ − p|/sqrt(p(1−p)/n) <= z.
    double lo = 1.0, hi = 0.0;
    for (int k = 1; k < 200000; ++k) {
      const double p = k / 200000.0;
      if (std::abs(ph - p) / std::sqrt(p * (1 - p) / runs) <= z) {
        lo = std::min(lo, p);
        hi = std::max(hi, p);
      }
    }
    CHECK(std::abs(lo - ci.lo) < 1e-5 + (hits == 0 ? 1e-5 : 0.0));
    CHECK(std::abs(hi - ci.hi) < 1e-5 + (hits == runs ? 1e-5 : 0.0));
  }
  CHECK(WilsonInterval(0, 20).lo == 0.0);
  CHECK(WilsonInterval(20, 20).hi == 1.0);
  CHECK_THROWS_AS(WilsonInterval(3, 2), std::invalid_argument);
  CHECK_THROWS_AS(WilsonInterval(0, 0), std::invalid_argument);
}

TEST_CASE("verdict rule: conservative below, met when the risk is inside, exceeded above") {
  CHECK(RiskVerdict({0.02, 0.08}, 0.10) == Verdict::kConservative);
  CHECK(RiskVerdict({0.02, 0.10}, 0.10) == Verdict::kMet);  // hi = risk is not below
  CHECK(RiskVerdict({0.10, 0.20}, 0.10) == Verdict::kMet);  // lo = risk is met
  CHECK(RiskVerdict({0.1001, 0.2}, 0.10) == Verdict::kExceeded);
  // The paper's Table I, 10 % row: 62/1000 is conservative; Table II's 10.8 % is met.
  CHECK(RiskVerdict(WilsonInterval(62, 1000), 0.10) == Verdict::kConservative);
  CHECK(RiskVerdict(WilsonInterval(108, 1000), 0.10) == Verdict::kMet);
  CHECK(RiskVerdict(WilsonInterval(897, 1000), 0.10) == Verdict::kExceeded);
  CHECK(VerdictName(Verdict::kMet) == "met");
}

TEST_CASE("the built-in paper tables hold Tables I, II and IV as published") {
  const auto p = internal::ParsePaperTables(internal::EmbeddedPaperTablesJson(), "tables.json");
  REQUIRE(p.tables.size() == 3);
  const auto& t1 = p.tables.at("table1");
  const auto& t2 = p.tables.at("table2");
  const auto& t4 = p.tables.at("table4");
  CHECK(t1.rows.size() == 5);
  CHECK(t2.rows.size() == 8);
  CHECK(t4.rows.size() == 2);
  CHECK(t1.rows[2].values.at("hit_rate").get<double>() == 6.2);
  CHECK(t1.rows[4].values.at("friction_bound").get<double>() == 1.04);
  CHECK(t2.rows[3].values.at("hit_rate").get<double>() == 90.2);
  CHECK(t4.rows[1].values.at("pre_braking_gap_m_mean").get<double>() == 36.0);
  // Every column a paper row gives is a summary.json field the report compares.
  for (const auto& [name, t] : p.tables) {
    for (const auto& r : t.rows) {
      for (const auto& [field, v] : r.values.items()) {
        (void)v;
        bool known = false;
        for (const auto& c : t.columns) known = known || c.field == field;
        CHECK(known);
      }
    }
  }
  CHECK_THROWS_AS(internal::ParsePaperTables("{\"tables\": {\"t\": {\"columns\": []}}}", "x.json"),
                  ReportError);
  CHECK_THROWS_WITH(internal::ParsePaperTables("{\"tables\": {\"t\": {\"columns\": []}}}", "x.json"),
                    "x.json: key 'tables.t.ref': missing");
}

TEST_CASE("paper rows match our rows by sweep values, parameters or summary fields") {
  TableRow row;
  row.values = {{"camera.confidence_at_view", 0.6}, {"acc.occlusion", true}};
  row.summary.parameters = {{"acc.lead_friction", "\"upper\""}, {"controller.risk", "0.1"}};
  row.summary.controller = fasp::results::ControllerKind::kMpc;
  row.summary.risk = 0.1;
  row.summary.mode = fasp::results::Mode::kAcc;
  CHECK(internal::LookupRowValue(row, "camera.confidence_at_view") == json(0.6));
  CHECK(internal::LookupRowValue(row, "acc.lead_friction") == json("upper"));  // JSON text decoded
  CHECK(internal::LookupRowValue(row, "controller") == json("mpc"));           // summary field
  CHECK(internal::LookupRowValue(row, "mode") == json("acc"));
  CHECK(internal::LookupRowValue(row, "occlusion") == json(true));  // last component
  CHECK(internal::LookupRowValue(row, "perception.occlusion") == json(true));
  CHECK_FALSE(internal::LookupRowValue(row, "nothing.here").has_value());
  CHECK(internal::MatchValue(json(0.6), json(0.6000000000001)));
  CHECK_FALSE(internal::MatchValue(json(0.6), json(0.61)));
  CHECK(internal::MatchValue(json(true), json("yes")));
  CHECK_FALSE(internal::MatchValue(json(false), json("yes")));
  CHECK(internal::MatchValue(json::array({"a", "b"}), json("b")));

  const auto p = internal::ParsePaperTables(internal::EmbeddedPaperTablesJson(), "tables.json");
  const auto m = internal::MatchingPaperRows(p.tables.at("table2"), row);
  REQUIRE(m.size() == 1);
  CHECK(p.tables.at("table2").rows[m[0]].label == "camera 60 % at S_view · occluded · lead upper");
  const auto m4 = internal::MatchingPaperRows(p.tables.at("table4"), row);
  REQUIRE(m4.size() == 1);
  CHECK(p.tables.at("table4").rows[m4[0]].label == "CC-MPC");
  // Table I matches on the summary's risk.
  const auto m1 = internal::MatchingPaperRows(p.tables.at("table1"), row);
  REQUIRE(m1.size() == 1);
  CHECK(p.tables.at("table1").rows[m1[0]].label == "α_T = 10 %");
}
