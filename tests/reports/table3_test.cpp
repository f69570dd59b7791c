// Table III computed from the rows (reports/table3_internal.h): pairs of rows that differ in
// one factor, the pooled difference, its z score, the paper's difference from tables.json,
// and the verdict against Table III's stated direction.
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "reports/paper_tables_internal.h"
#include "reports/table3_internal.h"

namespace rp = fasp::reports;
namespace ri = fasp::reports::internal;

namespace {

rp::TableRow Row(const std::string& label, nlohmann::json values, double hit_rate, std::int64_t runs = 1000) {
  rp::TableRow r;
  r.label = label;
  r.values = std::move(values);
  r.summary.runs = runs;
  r.summary.hits = static_cast<std::int64_t>(std::lround(hit_rate * runs));
  r.summary.hit_rate = hit_rate;
  return r;
}

// Our Table II: occlusion +2 pp everywhere, mean +70 pp, camera 60 % −6 pp; Table IV MPC.
rp::ReportInputs Inputs(double occlusion_effect) {
  rp::ReportInputs in;
  rp::TableInput t2;
  t2.folder = "table2";
  t2.name = "table2";
  t2.sweep_keys = {"camera.confidence_at_view", "acc.occlusion", "acc.lead_friction"};
  for (double cam : {1.0, 0.6}) {
    for (bool occ : {false, true}) {
      for (const char* lead : {"upper", "mean"}) {
        const double rate = 0.10 + (occ ? occlusion_effect : 0.0) +
                            (std::string(lead) == "mean" ? 0.70 : 0.0) - (cam < 1.0 ? 0.06 : 0.0);
        t2.rows.push_back(Row(
            std::string("c") + std::to_string(cam) + (occ ? " occ " : " open ") + lead,
            {{"camera.confidence_at_view", cam}, {"acc.occlusion", occ}, {"acc.lead_friction", lead}}, rate));
      }
    }
  }
  rp::TableInput t4;
  t4.folder = "table4";
  t4.name = "table4";
  t4.sweep_keys = {"controller.kind"};
  t4.rows.push_back(Row("CC-MPC", {{"controller.kind", "mpc"}}, 0.08));
  t4.rows.back().summary.controller = fasp::results::ControllerKind::kMpc;
  t4.rows.push_back(Row("baseline", {{"controller.kind", "rss_baseline"}}, 0.07));
  t4.rows.back().summary.controller = fasp::results::ControllerKind::kRssBaseline;
  in.tables = {t2, t4};
  return in;
}

}  // namespace

TEST_CASE("Table III: each factor from the row pairs that differ only in it, with verdicts") {
  const std::string paper = ri::EmbeddedPaperTablesJson();
  const auto f = ri::ComputeTable3(Inputs(0.02), paper, "built in");
  REQUIRE(f.size() == 4);
  // Occlusion: 4 pairs, +2 pp each, z = 4·0.02 / sqrt(Σ var) > 1.96, paper +0.6 pp.
  CHECK(f[0].factor == "Occlusion");
  REQUIRE(f[0].pairs.size() == 4);
  CHECK(f[0].delta == Approx(0.02).epsilon(1e-12));
  double var = 0.0;
  for (const auto& p : f[0].pairs)
    var += p.from_rate * (1 - p.from_rate) / 1000 + p.to_rate * (1 - p.to_rate) / 1000;
  CHECK(f[0].z == Approx(0.08 / std::sqrt(var)).epsilon(1e-9));
  CHECK(f[0].paper_delta == Approx((0.4 + 0.5 + 0.8 + 0.6) / 4 / 100).epsilon(1e-9));
  CHECK(f[0].verdict == "agrees");
  // Lead mean: +70 pp; camera 60 %: −6 pp; both as the paper says.
  CHECK(f[1].delta == Approx(0.70).epsilon(1e-12));
  CHECK(f[1].verdict == "agrees");
  CHECK(f[2].delta == Approx(-0.06).epsilon(1e-12));
  CHECK(f[2].verdict == "agrees");
  // Buffer: Table II row 3 (camera 100 %, occluded, upper: 12 %) → Table IV CC-MPC (8 %).
  REQUIRE(f[3].pairs.size() == 1);
  CHECK(f[3].pairs[0].from_rate == Approx(0.12));
  CHECK(f[3].pairs[0].to_rate == Approx(0.08));
  CHECK(f[3].paper_delta == Approx(-0.035).epsilon(1e-9));
  CHECK(f[3].verdict == "agrees");
}

TEST_CASE(
    "Table III: a significant effect against the paper's direction disagrees, a small one is unresolved") {
  const std::string paper = ri::EmbeddedPaperTablesJson();
  CHECK(ri::ComputeTable3(Inputs(-0.05), paper, "built in")[0].verdict == "disagrees");
  CHECK(ri::ComputeTable3(Inputs(0.002), paper, "built in")[0].verdict ==
        "agrees in direction, not significant");
  CHECK(ri::ComputeTable3(Inputs(-0.002), paper, "built in")[0].verdict ==
        "opposite direction, not significant");
  // No table2 / table4 in the inputs: every factor reports "no rows".
  rp::ReportInputs empty;
  for (const auto& f : ri::ComputeTable3(empty, paper, "built in")) CHECK(f.verdict == "no rows");
}
